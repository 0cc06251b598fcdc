"""3D parametric line clipping against the view frustum, by the frustum-to-block transform (3.13-3.14).

Why in 3D: projecting first gives screen coordinates that explode for lines near the eye or nearly
parallel to the view plane. The thesis's recipe (listing Clip3D, B.1.4.1), vectorised over segments:

1. clip each segment in camera x to [near, far], near = -9/10·d, so that the eye plane x = -d
   (where T is not invertible) is never reached and the depth w = x + d stays >= d/10;
2. transform both ends by T(c) = (c.x, σ·c.y, σ·c.z), σ = (1 + c.x/d)^-1: this turns the frustum into
   the block |y| <= s1, |z| <= s2 (σ·c.y is exactly the point's projection on the view plane);
3. clip the (y, z) part against the block (2D Liang-Barsky);
4. transform back.

Step 4 differs from the listing on purpose: the listing interpolates x linearly in the block, which
puts the clipped end off the original 3D line (its projection is still right). Here the block
parameter s is mapped back to the 3D parameter t perspective-correctly,
t = s·w0 / ((1-s)·w1 + s·w0), so the clipped ends lie on the original segment and project exactly
to the clipped screen segment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["NEAR_FACTOR", "Clipped", "clip_segments", "liang_barsky_2d"]

#: Near limit as a fraction of d in front of the eye: x >= -NEAR_FACTOR·d (the listing's 9/10).
NEAR_FACTOR = 0.9
#: Far limit in camera x (the listing's HORIZON); far enough to never matter in a scene.
FAR = 1.0e6


@dataclass(frozen=True)
class Clipped:
    """Clipped segments: `visible` (N,) and, where visible, the new ends in the camera CS (N, 3).

    Ends of invisible segments are zeros (always finite)."""

    visible: NDArray[np.bool_]
    p0: Array
    p1: Array


def _interval(lo: Array, hi: Array, start: Array, delta: Array, tin: Array, tout: Array,
              ok: NDArray[np.bool_]) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Narrow [tin, tout] so that start + t·delta stays in [lo, hi] (one axis of Liang-Barsky)."""
    with np.errstate(all="ignore"):
        a = (lo - start) / delta
        b = (hi - start) / delta
    pos = delta > 0
    neg = delta < 0
    zero = ~(pos | neg)
    enter = np.where(pos, a, np.where(neg, b, -np.inf))
    leave = np.where(pos, b, np.where(neg, a, np.inf))
    tin = np.maximum(tin, enter)
    tout = np.minimum(tout, leave)
    ok = ok & ~(zero & ((start < lo) | (start > hi)))
    return tin, tout, ok


def liang_barsky_2d(a: Array, b: Array, s1: float, s2: float) -> tuple[NDArray[np.bool_], Array, Array]:
    """Clip 2D segments a->b (N, 2) to |u| <= s1, |v| <= s2: (visible, s_in, s_out) in segment parameter."""
    n = a.shape[0]
    tin = np.zeros(n)
    tout = np.ones(n)
    ok = np.ones(n, dtype=bool)
    d = b - a
    tin, tout, ok = _interval(-s1, s1, a[:, 0], d[:, 0], tin, tout, ok)
    tin, tout, ok = _interval(-s2, s2, a[:, 1], d[:, 1], tin, tout, ok)
    return ok & (tin <= tout), tin, tout


def clip_segments(p0: Array, p1: Array, distance: float, s1: float, s2: float,
                  near_factor: float = NEAR_FACTOR, far: float = FAR) -> Clipped:
    """Clip camera-CS segments p0->p1 (N, 3) to the frustum of an eye at (-distance, 0, 0) whose
    window on x = 0 is |y| <= s1, |z| <= s2. Non-finite input segments are invisible."""
    p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 3)
    p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 3)
    n = p0.shape[0]
    d = float(distance)
    finite = np.all(np.isfinite(p0), axis=1) & np.all(np.isfinite(p1), axis=1)
    a = np.where(finite[:, None], p0, 0.0)
    b = np.where(finite[:, None], p1, 0.0)
    v = b - a

    # 1. clip in x (keeps T invertible and the depth positive)
    near = -near_factor * d
    tin, tout, ok = _interval(near, far, a[:, 0], v[:, 0], np.zeros(n), np.ones(n), finite)
    ok &= tin <= tout
    tin = np.where(ok, tin, 0.0)
    tout = np.where(ok, tout, 1.0)
    q0 = a + tin[:, None] * v
    q1 = a + tout[:, None] * v
    # guard against round-off just past the near plane
    q0[:, 0] = np.maximum(q0[:, 0], near)
    q1[:, 0] = np.maximum(q1[:, 0], near)

    # 2. frustum -> block
    w0 = q0[:, 0] + d
    w1 = q1[:, 0] + d
    b0 = q0[:, 1:] * (d / w0)[:, None]
    b1 = q1[:, 1:] * (d / w1)[:, None]

    # 3. clip y, z against the block
    vis2, s_in, s_out = liang_barsky_2d(b0, b1, s1, s2)
    ok &= vis2

    # 4. back to the frustum, perspective-correctly (module docstring)
    def back(s: Array) -> Array:
        den = (1.0 - s) * w1 + s * w0
        t = np.where(den > 0, s * w0 / np.where(den > 0, den, 1.0), s)
        return q0 + np.clip(t, 0.0, 1.0)[:, None] * (q1 - q0)

    s_in = np.where(ok, s_in, 0.0)
    s_out = np.where(ok, s_out, 1.0)
    c0 = np.where(ok[:, None], back(s_in), 0.0)
    c1 = np.where(ok[:, None], back(s_out), 0.0)
    return Clipped(ok, c0, c1)
