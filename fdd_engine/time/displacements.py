"""Displacement stacks (thesis §2.2.2, B.2.2): time-variate ATs overlaid on a state's absolute part.

Each displacement gets the state's times (ta, t, tb) and returns a rigid AT; a stack D_1..D_n
(text order) acts as abs · D_1 · ... · D_n, so the last-written displacement is applied to a point
first - the thesis inserts newly added displacements at the head of its list (1.20, D.1.5).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fdd_engine.space import at
from fdd_engine.time import rotations as so3
from fdd_lang import ir

__all__ = ["displacement", "stack", "state_fraction", "smoothstep"]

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


def _rotation(axis: tuple[float, ...], angle: Array) -> Array:
    out = np.zeros((angle.shape[0], 4, 4))
    out[:, 3, 3] = 1.0
    ax = np.asarray(axis[:3], dtype=np.float64)
    norm = float(np.linalg.norm(ax))
    if norm == 0.0:  # a zero axis defines no rotation: hold still
        out[:, 0, 0] = out[:, 1, 1] = out[:, 2, 2] = 1.0
    else:
        out[:, :3, :3] = so3.axis_angle(ax / norm, angle)
    return out


def displacement(d: ir.Displacement, state: ir.ATState, t: Array) -> Array:
    """The AT (N, 4, 4) of one displacement at times t (N,)."""
    p = d.params
    if d.kind == "wheel":
        return _rotation(p, 2.0 * np.pi * p[3] * (t - state.ta))
    if d.kind == "salto":
        return _rotation(p, 2.0 * np.pi * p[3] * smoothstep(state_fraction(state, t)))
    if d.kind == "translation":
        u = state_fraction(state, t)
        return at.translation(u[:, None] * np.asarray(p[:3], dtype=np.float64))
    if d.kind == "rotate":  # constant: one matrix, repeated
        return np.broadcast_to(_rotation(p, np.array([np.deg2rad(p[3])]))[0], (t.shape[0], 4, 4))
    raise ValueError(f"unknown displacement kind {d.kind!r}")


def stack(state: ir.ATState, t: Array) -> Array | None:
    """D_1 · ... · D_n at times t, or None for an empty stack (saves a multiply)."""
    if not state.displacements:
        return None
    out = displacement(state.displacements[0], state, t)
    for d in state.displacements[1:]:
        out = at.compose(out, displacement(d, state, t))
    return out
