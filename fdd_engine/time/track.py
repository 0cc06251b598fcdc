"""A track's static structure: sorted states, absolute bounds, and which restores an interpolation needs.

A track-controlled value at time t (thesis 2.5-2.7) is decided by the last state whose start is at
or before t: inside it the state is restored, after its end the value is interpolated towards the
next state. Everything here depends only on the IR, never on t, so the positioning code can group
a whole array of frame times by (state, case) and work on each group with numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_lang import ir
from fdd_lang.tracks import F  # the f of (2.14)-(2.15), shared with parameter tracks and the checks

#: Relative step of the finite-difference derivatives (2.12)-(2.13), a fraction of the state's length.
EPSILON = 1.0 / 1000.0

__all__ = ["EPSILON", "F", "EvalError", "Pair", "TrackPlan", "locate"]

#: How many parameters each displacement kind takes (docs/engine.md).
DISPLACEMENT_PARAMS = {"wheel": 4, "salto": 4, "translation": 3, "rotate": 4}


class EvalError(ValueError):
    """The scene cannot be evaluated (an unresolved name, a cycle, a malformed state): check it first."""


@dataclass(frozen=True)
class Pair:
    """An interpolation from state `a` (at its end) to state `b` (at its start); `b` None = hold."""

    a: int
    b: int | None


@dataclass(frozen=True)
class TrackPlan:
    states: tuple[ir.ATState, ...]
    ta: NDArray[np.float64]
    tb: NDArray[np.float64]
    positioned: tuple[bool, ...]
    abs_left: tuple[int, ...]
    """Per state: the nearest earlier state with a position (aL), or -1."""
    abs_right: tuple[int, ...]
    """Per state: the nearest later state with a position (aR), or -1."""

    @staticmethod
    def of(track: tuple[ir.ATState, ...], owner: str = "") -> TrackPlan:
        states = tuple(sorted(track, key=lambda s: (s.ta, s.tb)))  # stable: equal keys keep text order
        for s in states:
            for d in s.displacements:
                want = DISPLACEMENT_PARAMS.get(d.kind)
                if want is None or len(d.params) != want:
                    raise EvalError(f"object {owner!r}: displacement {d.kind!r} with {len(d.params)} "
                                    "parameters (wheel, salto and rotate take 4, translation 3)")
        pos = tuple(s.position is not None for s in states)
        left, right = [], []
        last = -1
        for i, p in enumerate(pos):
            left.append(last)
            if p:
                last = i
        nxt = -1
        for i in range(len(pos) - 1, -1, -1):
            right.append(nxt)
            if pos[i]:
                nxt = i
        right.reverse()
        return TrackPlan(states, np.array([s.ta for s in states], dtype=np.float64),
                         np.array([s.tb for s in states], dtype=np.float64), pos, tuple(left), tuple(right))

    def __len__(self) -> int:
        return len(self.states)

    def abs_pair(self, j: int) -> Pair | None:
        """How a state without a position gets its absolute part: interpolation between its absolute
        bounds (Pair(aL, aR)), a hold of aL (Pair(aL, None)), or identity (None)."""
        al, ar = self.abs_left[j], self.abs_right[j]
        if al < 0:
            return None
        return Pair(al, ar if ar >= 0 else None)

    def pair_restores(self, p: Pair) -> list[tuple[int, float]]:
        """The (state, time) restores an interpolation between p.a and p.b reads: both ends and
        the finite-difference samples of (2.12)-(2.15)."""
        s = self.states
        a = p.a
        out = [(a, float(self.tb[a]))]
        if p.b is None:
            return out
        b = p.b
        out.append((b, float(self.ta[b])))
        dta = s[a].tb - s[a].ta
        if dta != 0:
            out.append((a, self.sample_before_end(a)))
        dtb = s[b].tb - s[b].ta
        if dtb != 0:
            out.append((b, self.sample_after_start(b)))
        elif b + 1 < len(s):
            out.append((b + 1, float(self.ta[b + 1])))
        return out

    def sample_before_end(self, i: int) -> float:
        s = self.states[i]
        return float(s.tb - EPSILON * (s.tb - s.ta))

    def sample_after_start(self, i: int) -> float:
        s = self.states[i]
        return float(s.ta + EPSILON * (s.tb - s.ta))


def locate(plan: TrackPlan, t: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.bool_]]:
    """(state index, inside) per time: index -1 before the first state (the object does not exist);
    inside means ta_i <= t <= tb_i (restore), otherwise t lies after state i (interpolate)."""
    if len(plan) == 0:
        return np.full(t.shape, -1, dtype=np.intp), np.zeros(t.shape, dtype=bool)
    idx = np.searchsorted(plan.ta, t, side="right") - 1
    inside = (idx >= 0) & (t <= plan.tb[np.maximum(idx, 0)])
    return idx, inside
