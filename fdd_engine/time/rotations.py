"""Batched SO(3) operations for interpolating orientations without leaving the rotation group.

The thesis interpolates the nine matrix components, which shears and shrinks a basis half-way
between two orientations. We interpolate in the rotation-vector (axis times angle) chart around the
start orientation instead, so every interpolated basis is orthonormal with determinant +1. All
functions take leading batch dimensions: (..., 3) vectors and (..., 3, 3) matrices.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["axis_angle", "exp", "log", "matrix_to_quaternion", "right_jacobian_inv"]

_SMALL = 1e-8


def exp(w: Array) -> Array:
    """Rotation matrices of rotation vectors w (Rodrigues), exact near zero by series.

    R = cos(th) I + sinc(th) [w]x + (1 - cos th)/th^2 w w^T, written with few whole-array
    operations: this sits in the innermost loop of every interpolation and displacement.
    """
    w = np.asarray(w, dtype=np.float64)
    shape = w.shape[:-1]
    w = w.reshape(-1, 3)
    if w.shape[0] <= 2:  # a border sample or two: scalar arithmetic beats a dozen array passes
        return np.array([_exp_row(*row) for row in w.tolist()]).reshape(*shape, 3, 3)
    x, y, z = w[:, 0], w[:, 1], w[:, 2]
    th2 = x * x + y * y + z * z
    th = np.sqrt(th2)
    c = np.cos(th)
    if th.size and th.min() >= 1e-4:
        a = np.sin(th) / th
        b = (1.0 - c) / th2
    else:
        small = th < 1e-4
        safe = np.where(small, 1.0, th)
        a = np.where(small, 1.0 - th2 / 6.0 + th2 * th2 / 120.0, np.sin(safe) / safe)
        b = np.where(small, 0.5 - th2 / 24.0 + th2 * th2 / 720.0, (1.0 - np.cos(safe)) / (safe * safe))
    # entry by entry, each written once: fewer passes over the (n, 3, 3) result than an outer product
    out = np.empty((w.shape[0], 3, 3))
    bx, by, bz = b * x, b * y, b * z
    ax, ay, az = a * x, a * y, a * z
    bxy, bxz, byz = bx * y, bx * z, by * z
    np.add(c, bx * x, out=out[:, 0, 0])
    np.add(c, by * y, out=out[:, 1, 1])
    np.add(c, bz * z, out=out[:, 2, 2])
    np.subtract(bxy, az, out=out[:, 0, 1])
    np.add(bxy, az, out=out[:, 1, 0])
    np.add(bxz, ay, out=out[:, 0, 2])
    np.subtract(bxz, ay, out=out[:, 2, 0])
    np.subtract(byz, ax, out=out[:, 1, 2])
    np.add(byz, ax, out=out[:, 2, 1])
    return out.reshape(*shape, 3, 3)


def _exp_row(x: float, y: float, z: float) -> list[list[float]]:
    th2 = x * x + y * y + z * z
    th = math.sqrt(th2)
    if not math.isfinite(th):  # an angle that overflowed: NaN, as the array path gives, for the callers'
        return [[math.nan] * 3 for _ in range(3)]  # non-finite checks (math.cos(inf) would raise)
    c = math.cos(th)
    if th < 1e-4:
        a = 1.0 - th2 / 6.0 + th2 * th2 / 120.0
        b = 0.5 - th2 / 24.0 + th2 * th2 / 720.0
    else:
        a = math.sin(th) / th
        b = (1.0 - c) / th2
    return [[c + b * x * x, b * x * y - a * z, b * x * z + a * y],
            [b * x * y + a * z, c + b * y * y, b * y * z - a * x],
            [b * x * z - a * y, b * y * z + a * x, c + b * z * z]]


def axis_angle(axis: Array, angle: Array) -> Array:
    """Rotations (N, 3, 3) by angles (N,) about one unit axis (3,), right-hand rule."""
    return exp(np.asarray(angle, dtype=np.float64)[:, None] * np.asarray(axis, dtype=np.float64))


def matrix_to_quaternion(r: Array) -> Array:
    """Unit quaternions (w, x, y, z) with w >= 0 (Shepperd's method: divide by the largest term)."""
    r = np.asarray(r, dtype=np.float64)
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    tr = m00 + m11 + m22
    cand = np.stack([tr, m00, m11, m22], -1)
    k = np.argmax(cand, axis=-1)
    q = np.empty((*r.shape[:-2], 4))
    # case tr largest
    s0 = np.sqrt(np.maximum(1.0 + tr, 1e-300)) * 2.0
    q0 = np.stack([0.25 * s0, (r[..., 2, 1] - r[..., 1, 2]) / s0, (r[..., 0, 2] - r[..., 2, 0]) / s0,
                   (r[..., 1, 0] - r[..., 0, 1]) / s0], -1)
    s1 = np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 1e-300)) * 2.0
    q1 = np.stack([(r[..., 2, 1] - r[..., 1, 2]) / s1, 0.25 * s1, (r[..., 0, 1] + r[..., 1, 0]) / s1,
                   (r[..., 0, 2] + r[..., 2, 0]) / s1], -1)
    s2 = np.sqrt(np.maximum(1.0 + m11 - m00 - m22, 1e-300)) * 2.0
    q2 = np.stack([(r[..., 0, 2] - r[..., 2, 0]) / s2, (r[..., 0, 1] + r[..., 1, 0]) / s2, 0.25 * s2,
                   (r[..., 1, 2] + r[..., 2, 1]) / s2], -1)
    s3 = np.sqrt(np.maximum(1.0 + m22 - m00 - m11, 1e-300)) * 2.0
    q3 = np.stack([(r[..., 1, 0] - r[..., 0, 1]) / s3, (r[..., 0, 2] + r[..., 2, 0]) / s3,
                   (r[..., 1, 2] + r[..., 2, 1]) / s3, 0.25 * s3], -1)
    kk = k[..., None]
    q = np.where(kk == 0, q0, np.where(kk == 1, q1, np.where(kk == 2, q2, q3)))
    q = q * np.where(q[..., :1] < 0.0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def log(r: Array) -> Array:
    """Rotation vector of R with angle in [0, pi] (the shortest rotation; at exactly pi either sign).

    From the antisymmetric part v = sin(th) n and the trace cos(th) = (tr R - 1)/2, so
    th = atan2(|v|, cos th) and log R = th v / |v| (th/sin th by its series near 0). Near a half turn
    v vanishes and its direction is ill-conditioned: there the quaternion route is taken instead.
    A few whole-array operations, because it runs at every interpolation's ends, often for one R.
    """
    r = np.asarray(r, dtype=np.float64)
    c = np.clip((r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2] - 1.0) * 0.5, -1.0, 1.0)
    v = np.stack((r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]), -1)
    v *= 0.5
    s = np.sqrt(np.sum(v * v, axis=-1))
    th = np.arctan2(s, c)
    small = s < 1e-4
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(small, 1.0 + th * th / 6.0, th / np.where(small, 1.0, s))
    out = v * k[..., None]
    near = c < -0.9
    if np.any(near):
        out[near] = _log_by_quaternion(r[near])
    return out


def _log_by_quaternion(r: Array) -> Array:
    q = matrix_to_quaternion(r)
    w = q[..., 0]
    v = q[..., 1:]
    n = np.linalg.norm(v, axis=-1)
    small = n < _SMALL
    angle = 2.0 * np.arctan2(n, w)
    # np.where evaluates both branches; the small-angle one (w near 1 there) may overflow elsewhere.
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        scale = np.where(small, 2.0 / np.where(w == 0.0, 1.0, w), angle / np.where(small, 1.0, n))
    return v * scale[..., None]


def right_jacobian_inv(phi: Array, w: Array) -> Array:
    """J_r(phi)^-1 w: maps a body angular velocity w at exp(phi) back to d(phi)/ds (both (..., 3)).

    d/ds exp(phi(s)) = exp(phi) [J_r(phi) phi']x, so a prescribed body velocity w at the far end
    of an interpolation needs phi' = J_r^-1(phi) w = w + phi x w / 2 + c phi x (phi x w). Singular at
    |phi| = 2 pi; |phi| <= pi here, and c is capped close to pi where it grows without bound.
    """
    phi = np.asarray(phi, dtype=np.float64)
    w = np.asarray(w, dtype=np.float64)
    th2 = np.sum(phi * phi, axis=-1)
    th = np.sqrt(th2)
    small = th < 1e-4
    ths = np.where(small, 1.0, np.minimum(th, np.pi - 1e-6))
    c = np.where(small, 1.0 / 12.0 + th2 / 720.0,
                 1.0 / (ths * ths) - (1.0 + np.cos(ths)) / (2.0 * ths * np.sin(ths)))
    pw = _cross(phi, w)
    return w + 0.5 * pw + c[..., None] * _cross(phi, pw)


def _cross(a: Array, b: Array) -> Array:
    """a x b over the last axis (np.cross costs several times more on small batches)."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx), -1)
