"""Interpolating rigid transforms between two states (thesis §2.2.4, 2.12-2.16, 2.22, B.2.3.4).

`PairEnds` holds the two end poses and their time derivatives for G objects at once (a leading
member axis, one for a single object); `interpolate` evaluates the motion at an array of times.
Translation is interpolated componentwise (linear for C0, cubic Hermite for C1). Orientation stays on
SO(3): C0 is the geodesic (slerp) R0 exp(s r); C1 is R0 exp(H(s)) with H a cubic Hermite curve in the
rotation-vector chart at R0 whose end slopes reproduce the body angular velocities at both ends
exactly (the far end through the inverse right Jacobian). Hermite tangents are the time derivatives
times the gap length, so the motion is C1 in time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.time import rotations as so3
from fdd_lang.tracks import hermite  # (2.22), written once for the engine and the checks

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

__all__ = ["PairEnds", "hermite", "interpolate", "time_warp"]


def time_warp(s: Array, vb: float, va: float) -> Array:
    """Hermite from 0 to 1 with slopes vb (leaving state a) and va (approaching state b) - B.2.3.2's
    velocities. vb = va = 1 is the identity."""
    if vb == 1.0 and va == 1.0:
        return s
    _, h10, h01, h11 = hermite(s)
    return h01 + vb * h10 + va * h11


@dataclass(frozen=True)
class PairEnds:
    """Both ends of an interpolation for G members: poses p (G, 3), R (G, 3, 3), linear velocities v
    (G, 3) and body angular velocities w (G, 3) (R' = R [w]x), all per second; `ok` (G,) whether
    both end restores exist. The times, the manner and the velocities are shared by the group."""

    t0: float
    t1: float
    p0: Array
    r0: Array
    p1: Array
    r1: Array
    v0: Array
    w0: Array
    v1: Array
    w1: Array
    manner: str
    vb: float = 1.0
    va: float = 1.0
    ok: Mask | None = None
    chord: Array | None = None
    """log(R0ᵀ R1) (G, 3) when the caller has it already; computed otherwise."""

    @property
    def gap(self) -> float:
        return self.t1 - self.t0


def interpolate(e: PairEnds, t: Array, out: Array | None = None) -> Array:
    """The interpolated local ATs (G, k, 4, 4) at times t (k,) in (t0, t1), written into `out` when
    given (its last rows must already be (0, 0, 0, 1))."""
    g, k = e.p0.shape[0], t.shape[0]
    if out is None:
        out = np.zeros((g, k, 4, 4))
        out[..., 3, 3] = 1.0
    gap = e.gap
    if gap <= 0:  # touching states: no time lies strictly between them; take the far end
        out[..., :3, :3] = e.r1[:, None]
        out[..., :3, 3] = e.p1[:, None]
        return out
    s = time_warp(np.clip((t - e.t0) / gap, 0.0, 1.0), e.vb, e.va)
    r = e.chord if e.chord is not None else so3.log(np.swapaxes(e.r0, -1, -2) @ e.r1)
    if e.manner == "C0":
        p = e.p0[:, None] + s[None, :, None] * (e.p1 - e.p0)[:, None]
        phi = s[None, :, None] * r[:, None, :]
    elif e.manner == "C1":
        h = np.stack(hermite(s), axis=1)  # (k, 4): one small product per component family
        p = h @ np.stack((e.p0, e.v0 * gap, e.p1, e.v1 * gap), axis=1)  # (k, 4) @ (G, 4, 3): matmul
        # beats einsum here by 2x (one time) to 10x (a thousand)
        k1 = so3.right_jacobian_inv(r, e.w1 * gap)
        phi = h[:, 1:] @ np.stack((e.w0 * gap, r, k1), axis=1)
    else:
        raise ValueError(f"unknown interpolation manner {e.manner!r}")
    if not (r.any() or (e.manner != "C0" and (e.w0.any() or e.w1.any()))):
        out[..., :3, :3] = e.r0[:, None]  # the orientation does not change: skip the exponential
    else:
        turn = so3.exp(phi.reshape(-1, 3)).reshape(g, k, 3, 3)
        out[..., :3, :3] = turn if _identities(e.r0) else e.r0[:, None] @ turn
    out[..., :3, 3] = p
    return out


_I3 = np.eye(3)


def _identities(r: Array) -> bool:
    """Whether every rotation of (G, 3, 3) is exactly the identity (then R0 · exp is exp)."""
    return bool(np.all(r == _I3))
