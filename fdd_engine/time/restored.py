"""The restores of one track state for the members of an evaluation group, looked up by time."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

__all__ = ["Restored"]


class Restored:
    """Restore times (k,, sorted), local ATs (G, k, 4, 4) and existence (G, k) of G group members."""

    __slots__ = ("times", "m", "ex")

    def __init__(self, times: Array, m: Array, ex: Mask) -> None:
        self.times, self.m, self.ex = times, m, ex

    def at(self, t: Array) -> tuple[Array, Mask]:
        """The restores at times t, each of which was requested."""
        j = np.searchsorted(self.times, t)
        k: slice | NDArray[np.intp] = j
        if j.size and j[-1] - j[0] == j.size - 1:  # a run of the restore times (the usual case): a view
            k = slice(int(j[0]), int(j[-1]) + 1)
        return self.m[:, k], self.ex[:, k]

    def one(self, t: float) -> tuple[Array, Mask]:
        """The restores (G, 4, 4) and existence (G,) at the one time t."""
        j = int(np.searchsorted(self.times, t))
        if j >= self.times.shape[0] or self.times[j] != t:  # pragma: no cover - an internal invariant
            raise RuntimeError(f"internal: restore at {t} was not requested")
        return self.m[:, j], self.ex[:, j]
