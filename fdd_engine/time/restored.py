"""The restores of one track state, looked up by time: shared by the one-object evaluator
(positioning.py) and the batched one (batch.py), which differ only by a leading member axis."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

__all__ = ["Restored"]


class Restored:
    """Restore times (k,, sorted), local ATs (..., k, 4, 4) and existence (..., k), where `lead` is
    the number of leading axes before k: 0 for one object, 1 for a batch of group members."""

    __slots__ = ("times", "m", "ex", "_lead")

    def __init__(self, times: Array, m: Array, ex: Mask, lead: int = 0) -> None:
        self.times, self.m, self.ex = times, m, ex
        self._lead = (slice(None),) * lead

    def at(self, t: Array) -> tuple[Array, Mask]:
        """The restores at times t, each of which was requested."""
        j = np.searchsorted(self.times, t)
        k: slice | NDArray[np.intp] = j
        if j.size and j[-1] - j[0] == j.size - 1:  # a run of the restore times (the usual case): a view
            k = slice(int(j[0]), int(j[-1]) + 1)
        return self.m[(*self._lead, k)], self.ex[(*self._lead, k)]

    def one(self, t: float) -> tuple[Array, Mask | bool]:
        """The restore at the one time t (existence as a bool for one object)."""
        j = int(np.searchsorted(self.times, t))
        if j >= self.times.shape[0] or self.times[j] != t:  # pragma: no cover - an internal invariant
            raise RuntimeError(f"internal: restore at {t} was not requested")
        ex = self.ex[(*self._lead, j)]
        return self.m[(*self._lead, j)], (ex if self._lead else bool(ex))
