"""Tiny numpy-only films for tests and benchmarks: fast, deterministic, independent of the renderers.

They live in the package (not in a test module) because pool and Dask workers import a job's
function by module name, and fdd_engine is importable in every worker while tests/ need not be.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["fails_at", "moving_square", "rotating_bars", "static_with_ball", "textured_disc"]


def moving_square(scene: Any, t: float, *, width: int = 32, height: int = 24,
                  side: int = 6) -> NDArray[np.float64]:
    """A grey background with a red square whose left edge moves right by 2 px per time unit
    (wrapping), and a gradient so that no two frames are alike. `scene` is ignored."""
    img = np.empty((height, width, 3), dtype=np.float64)
    img[:] = 0.1
    img[:, :, 2] = np.linspace(0.0, 0.5, width)[None, :]
    x0 = int(round(2 * t)) % max(1, width - side)
    y0 = (height - side) // 2
    img[y0:y0 + side, x0:x0 + side] = (0.9, 0.1, 0.1)
    return img


def rotating_bars(scene: Any, t: float, *, width: int = 216, height: int = 146,
                  bars: int = 12) -> NDArray[np.float64]:
    """Film A's stand-in: the silhouette lines of a wireframe cylinder turning about its vertical
    axis (rings at top and bottom, `bars` vertical lines projected as x = cx + r sin(θ + ω t))."""
    img = np.zeros((height, width, 3))
    cx, r = width / 2, width * 0.3
    top, bottom = int(height * 0.2), int(height * 0.8)
    xs = np.arange(width)
    ring = np.abs(xs - cx) <= r
    img[top, ring] = img[bottom, ring] = 1.0
    for k in range(bars):
        th = 2 * np.pi * k / bars + 0.35 * t
        if np.cos(th) < -0.2:  # hidden lines at the back are dimmer
            val = 0.35
        else:
            val = 1.0
        x = int(round(cx + r * np.sin(th)))
        img[top:bottom + 1, x] = np.maximum(img[top:bottom + 1, x], val)
    return img


def textured_disc(scene: Any, t: float, *, width: int = 214, height: int = 144,
                  bg: float = 0.25) -> NDArray[np.float64]:
    """Film B's stand-in: a sphere with a checker texture turning about its vertical axis, on a
    uniform background (the texture's longitude shifts with t; shading darkens towards the rim)."""
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    cx, cy, r = width / 2, height / 2, min(width, height) * 0.45
    u, v = (xx - cx) / r, (yy - cy) / r
    inside = u * u + v * v <= 1.0
    z = np.sqrt(np.clip(1.0 - u * u - v * v, 0.0, 1.0))
    lon = np.arctan2(u, z) + 0.3 * t
    lat = np.arcsin(np.clip(v, -1.0, 1.0))
    check = ((np.floor(lon / (np.pi / 6)) + np.floor(lat / (np.pi / 6))) % 2).astype(bool)
    shade = 0.3 + 0.7 * z
    img = np.full((height, width, 3), bg)
    col = np.where(check[..., None], (0.9, 0.8, 0.2), (0.2, 0.3, 0.8)) * shade[..., None]
    img[inside] = col[inside]
    return img


def static_with_ball(scene: Any, t: float, *, width: int = 210, height: int = 141) -> NDArray[np.float64]:
    """Film C's stand-in: a busy static scene (a textured floor and walls that run-length coding
    handles badly) with one shaded ball moving across it."""
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    rng = np.random.default_rng(1999)
    noise = rng.random((height, width))  # fixed texture: the same in every frame
    img = np.empty((height, width, 3))
    img[..., 0] = 0.3 + 0.4 * noise
    img[..., 1] = 0.3 + 0.2 * ((xx // 7 + yy // 7) % 2)
    img[..., 2] = 0.2 + 0.3 * (yy / height)
    bx = width * (0.2 + 0.06 * t)
    by = height * 0.55
    r = height * 0.12
    d2 = ((xx - bx) ** 2 + (yy - by) ** 2) / (r * r)
    ball = d2 <= 1.0
    shade = np.sqrt(np.clip(1.0 - d2, 0.0, 1.0))
    img[ball] = (np.array([0.9, 0.2, 0.1]) * (0.3 + 0.7 * shade[..., None]))[ball]
    return img


def fails_at(scene: Any, t: float, *, bad_time: float, width: int = 16,
             height: int = 12) -> NDArray[np.float64]:
    """`moving_square`, except that the frame at `bad_time` raises ValueError (error propagation)."""
    if t == bad_time:
        raise ValueError(f"cannot render the frame at t={t}")
    return moving_square(scene, t, width=width, height=height, side=3)


def dies_at(scene: Any, t: float, *, bad_time: float) -> NDArray[np.float64]:
    """`moving_square`, except that the process rendering the frame at `bad_time` dies on the spot
    (os._exit), as a worker killed mid-film does (fault tests)."""
    if t == bad_time:
        os._exit(3)
    return moving_square(scene, t, width=16, height=12, side=3)
