"""Affine transformations as float64 arrays of shape (..., 4, 4).

Layout (shared convention, /work/shared/DESIGN.md): columns 0-2 are the basis vectors B[0..2] of a
coordinate system expressed in its parent, column 3 is its origin, the last row is (0, 0, 0, 1).
A point p given in the CS maps to the parent as ``AT @ (p, 1)``; a direction as ``AT @ (d, 0)``.
Every function accepts leading batch dimensions so that whole frames of objects are handled by one
numpy call instead of a Python loop.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

__all__ = [
    "apply_directions",
    "apply_points",
    "base_transform",
    "compose",
    "from_basis",
    "identity",
    "invert",
    "invert_general",
    "is_rigid",
    "rotation",
    "translation",
]


def _vec3(v: ArrayLike, name: str) -> Array:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim < 1 or a.shape[-1] != 3:
        raise ValueError(f"{name} must have a last dimension of 3, got shape {a.shape}")
    return a


def _at(at: ArrayLike) -> Array:
    a = np.asarray(at, dtype=np.float64)
    if a.ndim < 2 or a.shape[-2:] != (4, 4):
        raise ValueError(f"an affine transform must have shape (..., 4, 4), got {a.shape}")
    return a


def identity(n: int | None = None) -> Array:
    """The identity AT, or a stack of ``n`` of them."""
    if n is None:
        return np.eye(4)
    if n < 0:
        raise ValueError(f"identity: n must be >= 0, got {n}")
    return np.broadcast_to(np.eye(4), (n, 4, 4)).copy()


def translation(v: ArrayLike) -> Array:
    """Pure translation by ``v`` (..., 3)."""
    t = _vec3(v, "translation vector")
    out = np.broadcast_to(np.eye(4), (*t.shape[:-1], 4, 4)).copy()
    out[..., :3, 3] = t
    return out


def rotation(axis: ArrayLike, angle: ArrayLike) -> Array:
    """Rotation by ``angle`` radians about ``axis`` through the origin (right-hand rule, Rodrigues).

    ``axis`` (3,) or (..., 3) need not be normalised; ``angle`` scalar or (...,); they broadcast.
    """
    ax = _vec3(axis, "rotation axis")
    ang = np.asarray(angle, dtype=np.float64)
    norm = np.linalg.norm(ax, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise ValueError("rotation axis must not be the zero vector")
    k = ax / norm
    shape = np.broadcast_shapes(k.shape[:-1], ang.shape)
    k = np.broadcast_to(k, (*shape, 3))
    ang = np.broadcast_to(ang, shape)
    c = np.cos(ang)[..., None, None]
    s = np.sin(ang)[..., None, None]
    x, y, z = k[..., 0], k[..., 1], k[..., 2]
    zero = np.zeros_like(x)
    kx = np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2
    )
    kk = k[..., :, None] * k[..., None, :]
    r = c * np.eye(3) + s * kx + (1.0 - c) * kk
    out = np.broadcast_to(np.eye(4), (*shape, 4, 4)).copy()
    out[..., :3, :3] = r
    return out


def compose(*ats: ArrayLike) -> Array:
    """``ats[0] @ ats[1] @ ...``: the rightmost is applied first (child-to-parent chains read left = root)."""
    if not ats:
        return identity()
    out = _at(ats[0])
    for a in ats[1:]:
        out = out @ _at(a)
    return out


def invert(at: ArrayLike) -> Array:
    """Inverse of a rigid AT via the transpose (thesis 1.17): R^T and -R^T t. Cheap and exact for
    the orthonormal frames objects use; use `invert_general` for scaled or sheared frames."""
    a = _at(at)
    rt = np.swapaxes(a[..., :3, :3], -1, -2)
    out = np.zeros_like(a)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -(rt @ a[..., :3, 3:4])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def invert_general(at: ArrayLike) -> Array:
    """Inverse of any non-singular affine transform (a linear solve, not the transpose)."""
    a = _at(at)
    det = np.linalg.det(a[..., :3, :3])
    if np.any(np.abs(det) < 1e-300):
        raise ValueError("affine transform is singular (its basis vectors are linearly dependent)")
    return np.linalg.inv(a)


def apply_points(at: ArrayLike, pts: ArrayLike) -> Array:
    """Map points (..., N, 3) given in the AT's CS to its parent (rotation/scale plus translation)."""
    a = _at(at)
    p = _vec3(pts, "points")
    return p @ np.swapaxes(a[..., :3, :3], -1, -2) + a[..., None, :3, 3]


def apply_directions(at: ArrayLike, dirs: ArrayLike) -> Array:
    """Map directions (..., N, 3): the translation does not act on them (thesis 1.27)."""
    a = _at(at)
    d = _vec3(dirs, "directions")
    return d @ np.swapaxes(a[..., :3, :3], -1, -2)


def is_rigid(at: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_]:
    """True where the basis is orthonormal with determinant +1 and the last row is (0,0,0,1)."""
    a = _at(at)
    r = a[..., :3, :3]
    ortho = np.all(np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3)) <= tol, axis=(-1, -2))
    det_ok = np.abs(np.linalg.det(r) - 1.0) <= tol
    row_ok = np.all(np.abs(a[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])) <= tol, axis=-1)
    return np.asarray(ortho & det_ok & row_ok)


def from_basis(b0: ArrayLike, b1: ArrayLike, b2: ArrayLike, origin: ArrayLike) -> Array:
    """AT whose columns are the basis vectors and origin given in the parent (the thesis's
    ``Define`` order: each column kept together)."""
    cols = [_vec3(c, n) for c, n in ((b0, "b0"), (b1, "b1"), (b2, "b2"), (origin, "origin"))]
    shape = np.broadcast_shapes(*(c.shape[:-1] for c in cols))
    out = np.broadcast_to(np.eye(4), (*shape, 4, 4)).copy()
    for j, c in enumerate(cols):
        out[..., :3, j] = c
    return out


def base_transform(basis_cols: Sequence[ArrayLike] | ArrayLike, p: ArrayLike) -> Array:
    """Coordinates of ``p`` (..., 3), given in base B, in a new base B' (thesis §1.2).

    ``basis_cols[j]`` is the vector B'[j] expressed in B (the j-th column of B'_B). B' need not be
    orthonormal, so this solves the linear system B'_B x = p instead of transposing.
    """
    vecs = np.asarray(basis_cols, dtype=np.float64)
    if vecs.shape != (3, 3):
        raise ValueError(f"basis_cols must be three 3-vectors, got shape {vecs.shape}")
    m = vecs.T
    pv = _vec3(p, "p")
    if abs(np.linalg.det(m)) < 1e-12:
        raise ValueError("base_transform: the new basis vectors are linearly dependent")
    return np.linalg.solve(m, pv.reshape(-1, 3).T).T.reshape(pv.shape)
