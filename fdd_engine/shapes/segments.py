"""Wireframe outlines as segment lists: (starts (N, 3), ends (N, 3)) in an object's CS."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Segments = tuple[Array, Array]

__all__ = ["Segments", "closed", "concat", "polyline"]


def polyline(pts: Array) -> Segments:
    return pts[:-1], pts[1:]


def closed(pts: Array) -> Segments:
    return pts, np.roll(pts, -1, axis=0)


def concat(parts: Sequence[Segments]) -> Segments:
    if not parts:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
