"""Axis-aligned extents (bounding boxes) and their 8-corner transport between CS (thesis B.1.4.3).

An extent is given in one CS by its two defining corners lo <= hi. Moving it into another CS maps
all eight corners and bounds them again, which stays conservative (never loses a point) at the cost
of growing under rotation; this is the thesis's algorithm for compound extents. ``None`` stands for
the empty extent (a CS without point coordinates), so unions need no special sentinel values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fdd_engine.space import at as _at

Array = NDArray[np.float64]

__all__ = ["Extent", "corners", "extent_of", "transform_extent", "union"]

# corner k takes hi in axis a when bit a of k is set
_BITS = ((np.arange(8)[:, None] >> np.arange(3)[None, :]) & 1).astype(bool)


@dataclass(frozen=True, eq=False)
class Extent:
    """Box [lo, hi] in some CS; lo and hi are (3,) float64, read-only."""

    lo: Array
    hi: Array

    def __post_init__(self) -> None:
        lo = np.array(self.lo, dtype=np.float64).reshape(3)
        hi = np.array(self.hi, dtype=np.float64).reshape(3)
        if np.any(lo > hi):
            raise ValueError(f"extent corners must satisfy lo <= hi, got lo={lo}, hi={hi}")
        lo.flags.writeable = False
        hi.flags.writeable = False
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Extent) and bool(np.all(self.lo == other.lo) and np.all(self.hi == other.hi))

    def __hash__(self) -> int:
        return hash((self.lo.tobytes(), self.hi.tobytes()))

    def __repr__(self) -> str:
        return f"Extent(lo={self.lo.tolist()}, hi={self.hi.tolist()})"

    @property
    def size(self) -> Array:
        return self.hi - self.lo

    @property
    def center(self) -> Array:
        return 0.5 * (self.lo + self.hi)

    def contains(self, pts: ArrayLike, tol: float = 0.0) -> NDArray[np.bool_]:
        """Which of the points (N, 3) lie inside (borders included, widened by tol)."""
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
        return np.all((p >= self.lo - tol) & (p <= self.hi + tol), axis=1)

    def allclose(self, other: Extent | None, atol: float = 1e-9) -> bool:
        if other is None:
            return False
        return bool(np.allclose(self.lo, other.lo, atol=atol) and np.allclose(self.hi, other.hi, atol=atol))


def extent_of(points: ArrayLike) -> Extent | None:
    """Tight box around points (N, 3); None when there are none."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if p.shape[0] == 0:
        return None
    return Extent(p.min(axis=0), p.max(axis=0))


def corners(extent: Extent) -> Array:
    """The eight corners (8, 3) of the box (the thesis's ``Box``)."""
    return np.where(_BITS, extent.hi, extent.lo)


def union(*extents: Extent | None) -> Extent | None:
    """Smallest box holding all given boxes; empties are ignored."""
    present = [e for e in extents if e is not None]
    if not present:
        return None
    return Extent(np.min([e.lo for e in present], axis=0), np.max([e.hi for e in present], axis=0))


def transform_extent(extent: Extent | None, transform: ArrayLike) -> Extent | None:
    """The box, given in a CS, expressed in the CS that ``transform`` maps into (8 corners, re-bound)."""
    if extent is None:
        return None
    return extent_of(_at.apply_points(transform, corners(extent)))
