"""Textures as arrays: the procedural textures and bilinear picture lookup of the C kernel
(render/textures.c, the only implementation) over many points at once, and the pictures a render reads.

The render kernel evaluates textures one hit at a time; the Mitsuba export bakes textures into
bitmaps through `evaluate_texture` and `sample_bilinear`, which run the same compiled functions over
arrays, so both see the same colours. The seven patterns are defined in docs/render.md; a texture's
id in the kernel is its index in TEXTURE_NAMES. Coordinates (N, 2) (u, v) or (N, 3) object points ->
linear RGB (N, 3). A texture's colour is the surface's diffuse colour there; specular, emission and exponent
come from the surface state.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fdd_engine.render.image import ImageError, read_image
from fdd_engine.render.kernel import ext

Array = NDArray[np.float64]

__all__ = ["DARK", "LIGHT", "TEXTURE_DIMS", "TEXTURE_NAMES", "PictureCache", "TextureError",
           "evaluate_texture", "sample_bilinear"]

#: The procedural textures by kernel id, and the coordinates each reads (2: (u, v); 3: object point).
TEXTURE_NAMES: tuple[str, ...] = tuple(ext.TEXTURE_NAMES)
TEXTURE_DIMS: dict[str, int] = dict(zip(ext.TEXTURE_NAMES, ext.TEXTURE_DIMS, strict=True))
#: The two colours of the two-colour textures (chessboards, yin-yang).
LIGHT = np.array([ext.LIGHT_V] * 3)
DARK = np.array([ext.DARK_V] * 3)


class TextureError(ValueError):
    """An unknown texture name or an unreadable picture."""


def _points(a: Array, cols: int) -> Array:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, cols))


def evaluate_texture(name: str, uv: Array, local: Array, scale: float = 1.0) -> Array:
    """Colour (N, 3) of the named texture at hits with coordinates uv (N, 2) and object points local
    (N, 3)."""
    key = name.lower()
    if key not in TEXTURE_DIMS:
        raise TextureError(f"unknown texture '{name}' (known: {', '.join(TEXTURE_NAMES)})")
    uv, local = _points(uv, 2), _points(local, 3)
    if uv.shape[0] != local.shape[0]:
        raise ValueError(f"uv has {uv.shape[0]} points, local {local.shape[0]}")
    out = np.empty((uv.shape[0], 3))
    ext.procedural_many(TEXTURE_NAMES.index(key), uv, local, float(scale), out)
    return out


def sample_bilinear(img: Array, uv: Array, scale: float = 1.0) -> Array:
    """Bilinear lookup in an (H, W, 3) image, repeating; u to the right, v up (v = 0 is the bottom row).

    Texel centres sit at ((i + 1/2)/W, (j + 1/2)/H)."""
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"sample_bilinear needs an (H, W, 3) image, got shape {img.shape}")
    h, w = img.shape[:2]
    pixels = np.ascontiguousarray(np.asarray(img, dtype=np.float64).reshape(-1, 3))
    meta = np.array([[0, h, w]], dtype=np.int64)
    uv = _points(uv, 2)
    out = np.empty((uv.shape[0], 3))
    ext.picture_many(pixels, meta, uv, float(scale), out)
    return out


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
