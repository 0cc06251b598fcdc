"""Antialiased line rasterisation, vectorised over segments (Wu's algorithm without a Python loop).

Each segment is stepped one pixel at a time along its major axis; at every step the two pixels
straddling the exact line share the coverage by their distance to it. All steps of all segments
are expanded into flat arrays (np.repeat) and written with one unbuffered maximum, so overlapping
lines never add up beyond full coverage.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["composite", "line_coverage"]


def line_coverage(p0: Array, p1: Array, width: int, height: int) -> NDArray[np.float32]:
    """Coverage (height, width) in [0, 1] of segments p0 -> p1 (N, 2) given in continuous pixel
    coordinates (camera.py: pixel (i, j) has its centre at (i + 1/2, j + 1/2)).

    Coordinates are expected clipped to about the image (clip.py); anything else is clamped to a
    small band around it so that no input can make the step count explode."""
    cov = np.zeros((height, width), dtype=np.float32)
    p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
    p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
    good = np.all(np.isfinite(p0), axis=1) & np.all(np.isfinite(p1), axis=1)
    if not np.any(good):
        return cov
    lim = np.array([width + 2.0, height + 2.0])
    a = np.clip(p0[good], -2.0, lim) - 0.5  # pixel-centre index space
    b = np.clip(p1[good], -2.0, lim) - 0.5
    d = b - a
    steep = np.abs(d[:, 1]) > np.abs(d[:, 0])
    # major (m) and minor (n) coordinates
    m0 = np.where(steep, a[:, 1], a[:, 0])
    n0 = np.where(steep, a[:, 0], a[:, 1])
    m1 = np.where(steep, b[:, 1], b[:, 0])
    n1 = np.where(steep, b[:, 0], b[:, 1])
    swap = m1 < m0
    m0, m1 = np.where(swap, m1, m0), np.where(swap, m0, m1)
    n0, n1 = np.where(swap, n1, n0), np.where(swap, n0, n1)
    dm = m1 - m0
    slope = np.where(dm > 0, (n1 - n0) / np.where(dm > 0, dm, 1.0), 0.0)
    first = np.ceil(m0)
    count = (np.floor(m1) - first + 1).astype(np.int64)
    count = np.maximum(count, 0)

    rows: list[NDArray[np.int64]] = []
    cols: list[NDArray[np.int64]] = []
    vals: list[Array] = []

    def emit(major: Array, minor: Array, weight: Array, is_steep: NDArray[np.bool_]) -> None:
        lo = np.floor(minor)
        f = minor - lo
        for off, w in ((0, 1.0 - f), (1, f)):
            mn = (lo + off).astype(np.int64)
            mj = np.round(major).astype(np.int64)
            x = np.where(is_steep, mn, mj)
            y = np.where(is_steep, mj, mn)
            keep = (x >= 0) & (x < width) & (y >= 0) & (y < height) & (w * weight > 0)
            cols.append(x[keep])
            rows.append(y[keep])
            vals.append((w * weight)[keep])

    total = int(count.sum())
    if total:
        seg = np.repeat(np.arange(len(count)), count)
        start = np.cumsum(count) - count
        step = np.arange(total) - np.repeat(start, count)
        major = first[seg] + step
        minor = n0[seg] + (major - m0[seg]) * slope[seg]
        emit(major, minor, np.ones(total), steep[seg])
    short = count == 0  # shorter than a pixel and crossing no pixel centre: one dot of partial weight
    if np.any(short):
        mid_m = 0.5 * (m0[short] + m1[short])
        mid_n = 0.5 * (n0[short] + n1[short])
        length = np.hypot(dm[short], (n1 - n0)[short])
        emit(mid_m, mid_n, np.clip(length, 0.25, 1.0), steep[short])

    if rows:
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        v = np.concatenate(vals).astype(np.float32)
        np.maximum.at(cov, (r, c), np.minimum(v, 1.0))
    return cov


def composite(image: NDArray[np.float32], coverage: NDArray[np.float32], colour: tuple[float, float, float]
              ) -> None:
    """Paint `colour` over `image` (H, W, 3) in place with the given per-pixel coverage."""
    c = coverage[:, :, None]
    image *= 1.0 - c
    image += c * np.asarray(colour, dtype=np.float32)[None, None, :]
