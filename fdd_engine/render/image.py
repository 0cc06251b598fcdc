"""Image files: linear float buffers in, sRGB 8-bit PNG or linear float EXR out (OpenImageIO).

Renderers work in linear RGB. Writes are atomic (fdd_engine.atomic): the image goes to a temporary
file in the target's folder and is renamed over the target, so a reader (a film player, a test, a
crashed render) never sees a half-written image.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

from fdd_engine.atomic import atomic_target
from fdd_engine.render import kernel

Image = NDArray[np.float32]

__all__ = ["ImageError", "file_data", "image_spec", "linear_to_srgb", "read_image", "srgb8",
           "srgb8_thresholds", "srgb_to_linear", "store_image", "write_image"]

_FLOAT_EXTS = {".exr", ".hdr", ".tif", ".tiff"}
#: libpng's PNG_FILTER_NONE (OIIO's "png:filter" attribute takes libpng's filter flags).
PNG_FILTER_NONE = 0x08


class ImageError(OSError):
    """An image could not be written or read; the message names the file."""


def linear_to_srgb(x: NDArray[np.floating]) -> NDArray[np.float64]:
    """The sRGB transfer curve (IEC 61966-2-1), input clamped to [0, 1]."""
    c = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def srgb_to_linear(x: NDArray[np.floating]) -> NDArray[np.float64]:
    c = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))


def _as_hwc(pixels: NDArray[np.floating]) -> NDArray[np.float32]:
    a = np.asarray(pixels)
    if a.dtype != np.float32:
        a = a.astype(np.float32)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4) or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"an image must have shape (H, W, 1|3|4), got {a.shape}")
    return a


def _srgb8_of(bits: NDArray[np.int32]) -> NDArray[np.int64]:
    """round(255·sRGB(x)) for the non-negative float32 values with these bit patterns (float64 math)."""
    return np.round(linear_to_srgb(bits.view(np.float32).astype(np.float64)) * 255.0).astype(np.int64)


@functools.cache
def srgb8_thresholds() -> NDArray[np.float32]:
    """T (255,) float32: T[v-1] is the smallest float32 x whose 8-bit sRGB code round(255·sRGB(x)) is
    at least v, found by bisection over the bit patterns of [0, 1] (non-negative float32 values are
    ordered as their bits, and the code is monotone in x). So the code of any float32 x is the number
    of thresholds <= x, exactly what the float64 formula gives, at a fraction of its time and memory."""
    lo = np.zeros(255, dtype=np.int64)  # code(lo) < v
    hi = np.full(255, np.float32(1.0).view(np.int32), dtype=np.int64)  # code(hi) >= v
    v = np.arange(1, 256)
    while np.any(hi - lo > 1):
        mid = (lo + hi) // 2
        ok = _srgb8_of(mid.astype(np.int32)) >= v
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
    return hi.astype(np.int32).view(np.float32)


_ONE_BITS = int(np.float32(1.0).view(np.int32))
_SHIFT = int(kernel.ext.SRGB_SHIFT)
"""Buckets of 2^16 consecutive float32 bit patterns (the C loop's SRGB_SHIFT); no bucket holds two
thresholds (checked)."""


@functools.cache
def _bucket_table() -> tuple[NDArray[np.uint8], NDArray[np.float32]]:
    """(code at the start of each bucket of [0, 1], thresholds padded at index 255 with NaN, which no
    value reaches: code 255 stays 255, for +inf too)."""
    t = srgb8_thresholds()
    starts = (np.arange((_ONE_BITS >> _SHIFT) + 1, dtype=np.int64) << _SHIFT).astype(np.int32)
    base = np.searchsorted(t, starts.view(np.float32), side="right")
    ends = np.append(starts[1:], np.int32(_ONE_BITS + 1)).view(np.float32)
    inside = np.searchsorted(t, ends, side="left") - base
    if inside.max() > 1:  # pragma: no cover - a property of the sRGB curve and _SHIFT
        raise RuntimeError("an sRGB bucket holds two thresholds: lower _SHIFT")
    return base.astype(np.uint8), np.append(t, np.float32(np.nan))


def srgb8(a: NDArray[np.float32]) -> NDArray[np.uint8]:
    """8-bit sRGB codes of linear float32 values, clamped to [0, 1] (NaN gives 0): the bucket of a
    value's bit pattern gives its code up to one threshold, one comparison the rest. The loop is the
    render kernel's (image.c: ~10x numpy's gathers at 4K, where they took 0.5 s); the table is this
    module's."""
    a = np.ascontiguousarray(a, dtype=np.float32)
    base, thresholds = _bucket_table()
    codes = np.empty(a.shape, dtype=np.uint8)
    kernel.ext.srgb8(a.reshape(-1), base, thresholds, codes.reshape(-1))
    return codes


def file_data(pixels: NDArray[np.floating], ext: str) -> NDArray:
    """What a file with extension `ext` stores for linear RGB `pixels` (H, W, C), taken as float32:
    linear float32 for the float formats (NaN as 0), sRGB 8-bit otherwise (srgb8). Shared by
    write_image and the film encoder, so a frame of a film and a single `fddc render` image hold the
    same pixels."""
    a = _as_hwc(pixels)
    if ext.lower() in _FLOAT_EXTS:
        return np.ascontiguousarray(np.nan_to_num(a, nan=0.0, posinf=np.inf, neginf=-np.inf))
    return np.ascontiguousarray(srgb8(a))


def image_spec(data: NDArray, ext: str) -> oiio.ImageSpec:
    """How an (H, W, C) uint8 or float32 array is written to a file of extension `ext`: the one
    spec of store_image and the film encoder (film/output.py), so both write the same bytes."""
    spec = oiio.ImageSpec(data.shape[1], data.shape[0], data.shape[2],
                          oiio.UINT8 if data.dtype == np.uint8 else oiio.FLOAT)
    # no creation date (OpenEXR's capDate): the file is then a function of the pixels alone, and a
    # film's frames come out byte-identical however and whenever they were rendered
    spec.attribute("DateTime", "")
    if ext.lower() == ".png":
        # no row filter: libpng's adaptive choice costs ~2.7x the encoding time (0.49 s against
        # 0.18 s for a 3840x2160 render, the file 7 % larger); the pixels are the same either way
        spec.attribute("png:filter", PNG_FILTER_NONE)
    return spec


def store_image(path: str | os.PathLike[str], data: NDArray, name: str | None = None) -> None:
    """Write an (H, W, C) uint8 or float32 array as it is; the format follows `path`'s extension.

    Not atomic by itself (callers write to a temporary). ImageError names `name` (default: path)."""
    file = os.fspath(path)
    label = name if name is not None else file
    out = oiio.ImageOutput.create(file)
    if out is None:
        raise ImageError(f"{label}: no image writer for '{Path(file).suffix}' ({oiio.geterror()})")
    spec = image_spec(data, Path(file).suffix)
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
