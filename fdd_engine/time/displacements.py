"""Displacement stacks (thesis §2.2.2, B.2.2): time-variate ATs overlaid on a state's absolute part.

Each displacement gets the state's times (ta, t, tb) and gives a rigid AT; a stack D_1..D_n (text
order) acts as abs · D_1 · ... · D_n, so the last-written displacement is applied to a point first -
the thesis inserts newly added displacements at the head of its list (1.20, D.1.5). Computed for all
members of an evaluation group at once (positioning.py).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fdd_engine.time import rotations as so3
from fdd_lang import ir

__all__ = ["stack", "state_fraction", "smoothstep"]

Array = NDArray[np.float64]


def state_fraction(state: ir.ATState, t: Array) -> Array:
    """(t - ta) / (tb - ta) clamped to [0, 1]; a zero-length state counts as completed (1)."""
    d = state.tb - state.ta
    if d == 0:
        return np.ones_like(t)
    return np.clip((t - state.ta) / d, 0.0, 1.0)


def smoothstep(u: Array) -> Array:
    """3u^2 - 2u^3: eases in and out with zero slope at both ends."""
    return u * u * (3.0 - 2.0 * u)


def _rotations(axes: Array, angle: Array) -> Array:
    """(G, k, 3, 3) rotations about per-member axes (G, 3) by angles (G, k), right-hand rule. A zero
    axis defines no rotation: it holds still."""
    norm = np.linalg.norm(axes, axis=-1, keepdims=True)
    unit = axes / np.where(norm == 0.0, 1.0, norm)
    g, k = angle.shape
    return so3.exp((angle[..., None] * unit[:, None, :]).reshape(-1, 3)).reshape(g, k, 3, 3)


def stack(states: list[ir.ATState], t: Array) -> tuple[Array | None, Array | None] | None:
    """D_1 · ... · D_n of one state of each of G group members (same displacement kinds, their own
    parameters) at times t (k,), as (rotation (G, k, 3, 3), translation (G, k, 3)), either None when it
    is the identity; None for an empty stack. Kept apart rather than as 4x4 products: a wheel and a
    salto compose as 3x3 rotations, a translation is only added: (R, p) · (Rd, pd) = (R Rd, R pd + p)."""
    st = states[0]
    if not st.displacements:
        return None
    g, k = len(states), t.shape[0]
    rot: Array | None = None
    move: Array | None = None
    for j, d in enumerate(st.displacements):
        p = np.array([s.displacements[j].params for s in states], dtype=np.float64)
        if d.kind == "translation":
            step = state_fraction(st, t)[None, :, None] * p[:, None, :3]
            step = step if rot is None else np.einsum("gkij,gkj->gki", rot, step)
            move = step if move is None else move + step
            continue
        if d.kind == "wheel":
            r = _rotations(p[:, :3], 2.0 * np.pi * p[:, 3:4] * (t - st.ta)[None, :])
        elif d.kind == "salto":
            r = _rotations(p[:, :3], 2.0 * np.pi * p[:, 3:4] * smoothstep(state_fraction(st, t))[None, :])
        elif d.kind == "rotate":  # constant per member
            r = np.broadcast_to(_rotations(p[:, :3], np.deg2rad(p[:, 3:4])), (g, k, 3, 3))
        else:
            raise ValueError(f"unknown displacement kind {d.kind!r}")
        rot = r if rot is None else rot @ r
    return rot, move
