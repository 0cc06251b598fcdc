"""Image files: linear float buffers in, sRGB 8-bit PNG or linear float EXR out (OpenImageIO).

Renderers work in linear RGB. Writes are atomic (fdd_engine.atomic): the image goes to a temporary
file in the target's folder and is renamed over the target, so a reader (a film player, a test, a
crashed render) never sees a half-written image.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

from fdd_engine.atomic import atomic_target

Image = NDArray[np.float32]

__all__ = ["ImageError", "file_data", "linear_to_srgb", "read_image", "srgb_to_linear", "store_image",
           "write_image"]

_FLOAT_EXTS = {".exr", ".hdr", ".tif", ".tiff"}


class ImageError(OSError):
    """An image could not be written or read; the message names the file."""


def linear_to_srgb(x: NDArray[np.floating]) -> NDArray[np.float64]:
    """The sRGB transfer curve (IEC 61966-2-1), input clamped to [0, 1]."""
    c = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def srgb_to_linear(x: NDArray[np.floating]) -> NDArray[np.float64]:
    c = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))


def _as_hwc(pixels: NDArray[np.floating]) -> NDArray[np.float64]:
    a = np.asarray(pixels, dtype=np.float64)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4) or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"an image must have shape (H, W, 1|3|4), got {a.shape}")
    return a


def file_data(pixels: NDArray[np.floating], ext: str) -> NDArray:
    """What a file with extension `ext` stores for linear RGB `pixels` (H, W, C): linear float32 for
    the float formats (NaN as 0), sRGB 8-bit otherwise. Shared by write_image and the film encoder,
    so a frame of a film and a single `fddc render` image hold the same pixels."""
    a = _as_hwc(pixels)
    if ext.lower() in _FLOAT_EXTS:
        return np.ascontiguousarray(np.nan_to_num(a, nan=0.0), dtype=np.float32)
    return np.ascontiguousarray(np.round(linear_to_srgb(a) * 255.0).astype(np.uint8))


def store_image(path: str | os.PathLike[str], data: NDArray, name: str | None = None) -> None:
    """Write an (H, W, C) uint8 or float32 array as it is; the format follows `path`'s extension.

    Not atomic by itself (callers write to a temporary). ImageError names `name` (default: path)."""
    file = os.fspath(path)
    label = name if name is not None else file
    fmt = oiio.UINT8 if data.dtype == np.uint8 else oiio.FLOAT
    out = oiio.ImageOutput.create(file)
    if out is None:
        raise ImageError(f"{label}: no image writer for '{Path(file).suffix}' ({oiio.geterror()})")
    spec = oiio.ImageSpec(data.shape[1], data.shape[0], data.shape[2], fmt)
    # no creation date (OpenEXR's capDate): the file is then a function of the pixels alone, and a
    # film's frames come out byte-identical however and whenever they were rendered
    spec.attribute("DateTime", "")
    if not out.open(file, spec):
        raise ImageError(f"{label}: cannot open for writing ({out.geterror()})")
    ok = out.write_image(np.ascontiguousarray(data))
    out.close()
    if not ok:
        raise ImageError(f"{label}: write failed ({out.geterror()})")


def write_image(path: str | os.PathLike[str], pixels: NDArray[np.floating]) -> Path:
    """Write linear RGB `pixels` (H, W, C): `.png`/`.jpg` as sRGB 8-bit, `.exr` as linear float.

    The format follows the extension. Raises ImageError (never leaves a partial file behind).
    """
    target = Path(path)
    data = file_data(pixels, target.suffix)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ImageError(f"{target}: folder {folder} does not exist")
    with atomic_target(target) as tmp:
        store_image(tmp, data, name=str(target))
    return target


def read_image(path: str | os.PathLike[str], linear: bool = True) -> Image:
    """Read an image as float32 (H, W, C). Integer formats are taken as sRGB and, with `linear`,
    decoded to linear values; float formats are returned as stored."""
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise ImageError(f"{path}: cannot read image ({oiio.geterror()})")
    try:
        spec = inp.spec()
        data = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    finally:
        inp.close()
    if data is None:
        raise ImageError(f"{path}: cannot decode image")
    a = np.asarray(data, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
    is_float = spec.format.basetype in (oiio.FLOAT, oiio.HALF, oiio.DOUBLE)
    if linear and not is_float:
        a = srgb_to_linear(a).astype(np.float32)
    return a
