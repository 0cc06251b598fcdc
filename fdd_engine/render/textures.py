"""The seven procedural textures of the thesis (B.3.6, Table D.2) and picture textures.

The thesis names the textures but its Table D.2 (pictures of them) is lost, so each pattern is
designed here and defined exactly in docs/render.md. 2D textures read the primitive's normalised
parametrisation (u, v) in [0, 1]^2 (shapes.py); 3D textures read the hit point in the object's CS,
in metres. A surface's `scale` repeats a 2D pattern `scale` times over [0, 1] and shrinks a 3D
pattern by `scale`. All functions are vectorised: coordinates (N, 2) or (N, 3) -> linear RGB (N, 3).
A texture's colour is the surface's diffuse colour there; specular, emission and exponent come
from the surface state.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fdd_engine.render.image import ImageError, read_image

Array = NDArray[np.float64]

__all__ = ["TEXTURES", "TEXTURE_NAMES", "PictureCache", "Texture", "TextureError", "evaluate_texture",
           "sample_bilinear"]

LIGHT = np.array([0.9, 0.9, 0.9])
DARK = np.array([0.05, 0.05, 0.05])


class TextureError(ValueError):
    """An unknown texture name or an unreadable picture."""


def _two(mask: NDArray[np.bool_], a: Array = LIGHT, b: Array = DARK) -> Array:
    return np.where(mask[:, None], a[None, :], b[None, :])


def _frac(x: Array) -> Array:
    return x - np.floor(x)


# --------------------------------------------------------------------------- 2D


def chessboard(uv: Array, scale: float) -> Array:
    """8 x 8 squares per repeat; the square containing (0, 0) is light."""
    c = np.floor(uv * (8.0 * scale)).astype(np.int64)
    return _two((c[:, 0] + c[:, 1]) % 2 == 0)


def mandelbrot(uv: Array, scale: float) -> Array:
    """The Mandelbrot set over c in [-2.25, 0.75] x [-1.5, 1.5]; the set black, outside coloured
    by the smoothed escape count through a cosine palette."""
    q = _frac(uv * scale)
    c = (-2.25 + 3.0 * q[:, 0]) + 1j * (-1.5 + 3.0 * q[:, 1])
    z = np.zeros_like(c)
    count = np.full(c.shape, -1.0)
    iters = 48
    for i in range(iters):
        live = count < 0
        z = np.where(live, z * z + c, z)
        esc = live & (np.abs(z) > 4.0)
        if np.any(esc):
            mag = np.abs(z[esc])
            count[esc] = i + 1 - np.log2(np.log2(mag))
    inside = count < 0
    s = np.clip(count, 0.0, None) / iters
    rgb = 0.5 + 0.5 * np.cos(2 * np.pi * (3.0 * s[:, None] + np.array([0.0, 0.33, 0.67])[None, :]))
    return np.where(inside[:, None], 0.0, rgb)


def _hsv(h: Array) -> Array:
    """Fully saturated, full-value hue h in [0, 1) -> RGB."""
    k = np.mod(np.array([5.0, 3.0, 1.0])[None, :] + 6.0 * h[:, None], 6.0)
    return 1.0 - np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)


def rainbow(uv: Array, scale: float) -> Array:
    """The hue circle along u (red at u = 0, through yellow, green, cyan, blue, magenta)."""
    return _hsv(_frac(uv[:, 0] * scale))


RUBIK_COLOURS = np.array([
    [0.95, 0.95, 0.95],  # white
    [0.95, 0.80, 0.00],  # yellow
    [0.75, 0.02, 0.02],  # red
    [0.95, 0.35, 0.00],  # orange
    [0.00, 0.20, 0.75],  # blue
    [0.00, 0.55, 0.15],  # green
])
RUBIK_BORDER = 0.06


def rubik(uv: Array, scale: float) -> Array:
    """3 x 3 stickers per repeat with black borders; each sticker one of the six cube colours, picked
    by a fixed hash of its cell so the pattern is stable."""
    g = uv * (3.0 * scale)
    cell = np.floor(g).astype(np.int64)
    f = g - cell
    h = (cell[:, 0] * 73856093) ^ (cell[:, 1] * 19349663)
    idx = np.mod(h, 6)
    border = (f[:, 0] < RUBIK_BORDER) | (f[:, 0] > 1 - RUBIK_BORDER) | (f[:, 1] < RUBIK_BORDER) | (
        f[:, 1] > 1 - RUBIK_BORDER)
    return np.where(border[:, None], 0.02, RUBIK_COLOURS[idx])


def yinyang(uv: Array, scale: float) -> Array:
    """The taijitu inscribed in each repeat: light half on +u, dark half on -u, the two dots of
    radius 0.15 (of the disc's radius) at v = ±1/2; mid grey outside the disc."""
    q = 2.0 * _frac(uv * scale) - 1.0
    x, y = q[:, 0], q[:, 1]
    r2 = x * x + y * y
    up2 = x * x + (y - 0.5) ** 2
    dn2 = x * x + (y + 0.5) ** 2
    light = np.where(up2 < 0.15**2, False,
                     np.where(dn2 < 0.15**2, True,
                              np.where(up2 < 0.25, True, np.where(dn2 < 0.25, False, x > 0))))
    out = _two(light)
    return np.where((r2 > 1.0)[:, None], 0.5, out)


# --------------------------------------------------------------------------- 3D


def chessboard3d(p: Array, scale: float) -> Array:
    """Solid cubes of edge 0.25 m / scale in the object's CS, light where the cell sum is even.

    Cells are centred on the origin, so the CS planes (a plane's own z = 0, say) run through cell
    middles rather than along cell faces, where round-off would speckle the pattern."""
    c = np.floor(p * (4.0 * scale) + 0.5).astype(np.int64)
    return _two((c[:, 0] + c[:, 1] + c[:, 2]) % 2 == 0)


WATER_DEEP = np.array([0.02, 0.10, 0.30])
WATER_CREST = np.array([0.45, 0.75, 0.95])


def waves(p: Array, scale: float) -> Array:
    """Two crossing plane waves in the object's CS, wavelength 0.25 m / scale, mixing deep blue and
    light cyan by s = 1/2 + 1/4 sin(2π·k·(x + z)) + 1/4 sin(2π·k·(y - z/2)), k = 4·scale."""
    k = 2 * np.pi * 4.0 * scale
    s = 0.5 + 0.25 * np.sin(k * (p[:, 0] + p[:, 2])) + 0.25 * np.sin(k * (p[:, 1] - 0.5 * p[:, 2]))
    return WATER_DEEP[None, :] * (1 - s[:, None]) + WATER_CREST[None, :] * s[:, None]


@dataclass(frozen=True)
class Texture:
    name: str
    dims: int
    """2: reads (u, v); 3: reads the object-space point."""
    fn: Callable[[Array, float], Array]


TEXTURES: dict[str, Texture] = {t.name: t for t in (
    Texture("chessboard", 2, chessboard),
    Texture("chessboard3d", 3, chessboard3d),
    Texture("mandelbrot", 2, mandelbrot),
    Texture("rainbow", 2, rainbow),
    Texture("rubik", 2, rubik),
    Texture("waves", 3, waves),
    Texture("yinyang", 2, yinyang),
)}
TEXTURE_NAMES = tuple(TEXTURES)


def evaluate_texture(name: str, uv: Array, local: Array, scale: float = 1.0) -> Array:
    """Colour of the named texture at the given hit coordinates."""
    tex = TEXTURES.get(name.lower())
    if tex is None:
        raise TextureError(f"unknown texture '{name}' (known: {', '.join(TEXTURE_NAMES)})")
    return tex.fn(uv if tex.dims == 2 else local, float(scale))


# --------------------------------------------------------------------------- pictures


def sample_bilinear(img: Array, uv: Array, scale: float = 1.0) -> Array:
    """Bilinear lookup in an (H, W, C) image, repeating; u to the right, v up (v = 0 is the bottom row).

    Texel centres sit at ((i + 1/2)/W, (j + 1/2)/H)."""
    h, w = img.shape[:2]
    x = _frac(uv[:, 0] * scale) * w - 0.5
    y = (1.0 - _frac(uv[:, 1] * scale)) * h - 0.5
    x0 = np.floor(x).astype(np.int64)
    y0 = np.floor(y).astype(np.int64)
    fx = (x - x0)[:, None]
    fy = (y - y0)[:, None]
    xa, xb = np.mod(x0, w), np.mod(x0 + 1, w)
    ya, yb = np.mod(y0, h), np.mod(y0 + 1, h)
    top = img[ya, xa] * (1 - fx) + img[ya, xb] * fx
    bot = img[yb, xa] * (1 - fx) + img[yb, xb] * fx
    return top * (1 - fy) + bot * fy


@dataclass
class PictureCache:
    """Pictures read once per render (keyed by resolved path), as linear RGB."""

    base_dir: Path | None = None
    _images: dict[str, Array] = field(default_factory=dict)

    def resolve(self, name: str) -> Path:
        p = Path(name)
        if not p.is_absolute() and self.base_dir is not None:
            p = self.base_dir / p
        return p

    def get(self, name: str) -> Array:
        key = os.fspath(self.resolve(name))
        img = self._images.get(key)
        if img is None:
            try:
                raw = read_image(key, linear=True).astype(np.float64)
            except ImageError as exc:
                raise TextureError(f"picture '{name}' cannot be read: {exc}") from None
            if raw.shape[2] == 1:
                raw = np.repeat(raw, 3, axis=2)
            img = np.ascontiguousarray(raw[:, :, :3])
            self._images[key] = img
        return img

    def sample(self, name: str, uv: Array, scale: float = 1.0) -> Array:
        return sample_bilinear(self.get(name), uv, scale)
