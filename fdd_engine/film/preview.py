"""Looking at a film without a player: an animated GIF, and a contact sheet (one PNG, frames in a grid).

The GIF is written by OpenImageIO, which the project already depends on: its GIF writer takes a
list of subimages (one per frame, "AppendSubimage") with a FramesPerSecond rate and a loop count,
so no new library and no run-time download is needed. GIF has 256 colours per frame, which is fine
for a preview; the frames themselves stay lossless PNGs (or an .fddfilm). MP4 previews are in
video.py (through the ffmpeg of the imageio-ffmpeg wheel).

The contact sheet tiles frames as the thesis's FDDContainer does in player mode (B.3.5, NXNY):
the grid grows a column or a row at a time, whichever gives larger tiles of the frames' aspect
ratio, until every frame has a tile.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

from fdd_engine.atomic import atomic_target, write_bytes
from fdd_engine.film.output import OutputError, encode_image

__all__ = ["PreviewError", "contact_sheet", "nxny", "read_frame8", "resize_area", "write_contact_sheet",
           "write_gif"]

Frame = NDArray[np.uint8]


class PreviewError(OutputError):
    """A preview or contact sheet cannot be made; the message says why."""


def read_frame8(path: str | os.PathLike[str]) -> Frame:
    """An 8-bit image file as uint8 (H, W, C); PreviewError when unreadable or not 8-bit."""
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise PreviewError(f"{path}: cannot read image ({oiio.geterror()})")
    try:
        spec = inp.spec()
        if spec.format != oiio.UINT8:
            raise PreviewError(f"{path}: expected an 8-bit image, got {spec.format}")
        data = inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8)
        if data is None:
            raise PreviewError(f"{path}: cannot decode image ({inp.geterror()})")
        return np.asarray(data, dtype=np.uint8).reshape(spec.height, spec.width, spec.nchannels)
    finally:
        inp.close()


def _rgb(frame: Frame) -> Frame:
    """1–4 channels to RGB (grey repeated, alpha dropped): GIF and the sheet are RGB."""
    c = frame.shape[2]
    if c == 3:
        return frame
    if c in (1, 2):
        return np.repeat(frame[:, :, :1], 3, axis=2)
    return frame[:, :, :3]


def write_gif(path: str | os.PathLike[str], frames: Sequence[Frame], fps: float = 10.0,
              loop: int = 0) -> Path:
    """An animated GIF of `frames` (uint8, one size) at `fps`, looping `loop` times (0 = forever)."""
    if not frames:
        raise PreviewError("a preview needs at least one frame")
    if not (0 < fps <= 100):
        raise PreviewError(f"the preview rate must be in (0, 100] frames per second, got {fps}")
    target = Path(path)
    if target.suffix.lower() != ".gif":
        raise PreviewError(f"{target}: the animated preview is a .gif file")
    rgb = [_rgb(np.asarray(f, dtype=np.uint8)) for f in frames]
    h, w = rgb[0].shape[:2]
    for i, f in enumerate(rgb):
        if f.shape[:2] != (h, w):
            raise PreviewError(f"frame {i} is {f.shape[1]}x{f.shape[0]}, the first is {w}x{h}")
    rate = Fraction(fps).limit_denominator(1000)
    specs = []
    for _ in rgb:
        spec = oiio.ImageSpec(w, h, 3, oiio.UINT8)
        spec.attribute("FramesPerSecond", oiio.TypeDesc("rational"), (rate.numerator, rate.denominator))
        spec.attribute("oiio:Movie", 1)
        spec.attribute("oiio:LoopCount", int(loop))
        specs.append(spec)
    with atomic_target(target) as tmp:
        out = oiio.ImageOutput.create(str(tmp))
        if out is None:
            raise PreviewError(f"{target}: no GIF writer in this OpenImageIO ({oiio.geterror()})")
        if not out.open(str(tmp), specs):
            raise PreviewError(f"{target}: cannot write ({out.geterror()})")
        try:
            for i, f in enumerate(rgb):
                if i and not out.open(str(tmp), specs[i], "AppendSubimage"):
                    raise PreviewError(f"{target}: cannot add frame {i} ({out.geterror()})")
                if not out.write_image(np.ascontiguousarray(f)):
                    raise PreviewError(f"{target}: cannot write frame {i} ({out.geterror()})")
        finally:
            out.close()
    return target


def nxny(n: int, width: int, height: int, frame_w: int, frame_h: int) -> tuple[int, int, int, int]:
    """(nx, ny, tile_w, tile_h): n tiles of the frames' aspect ratio in a width × height area.

    The thesis's subframe positioning (B.3.5): start with no grid; while nx·ny < n, add a column when
    the tiles a column more would allow are wider than those a row more would allow, else add a row;
    each step sizes the tiles to the limiting direction and fits as many as possible in the other.
    """
    if n < 1 or width < 1 or height < 1 or frame_w < 1 or frame_h < 1:
        raise PreviewError(f"cannot tile {n} frames of {frame_w}x{frame_h} into {width}x{height}")
    aspect = frame_w / frame_h
    nx = ny = 0
    tw = th = 0
    while nx * ny < n:
        if width // (nx + 1) > math.floor((height // (ny + 1)) * aspect):
            nx += 1
            tw = width // nx
            th = max(1, math.floor(tw / aspect))
            ny = height // th
        else:
            ny += 1
            th = height // ny
            tw = max(1, math.floor(th * aspect))
            nx = width // tw
        if tw < 1 or th < 1 or (nx * ny < n and (nx > width or ny > height)):
            raise PreviewError(f"{n} frames do not fit into {width}x{height}")
    return nx, ny, tw, th


def resize_area(frame: Frame, width: int, height: int) -> Frame:
    """Box-filter resampling: each output pixel averages the input pixels its footprint touches
    (at least one, so enlarging repeats pixels); an exact copy when the size is unchanged."""
    h, w = frame.shape[:2]
    if (w, h) == (width, height):
        return frame.copy()
    i, j = np.arange(height), np.arange(width)
    y0 = (i * h) // height
    y1 = np.maximum(y0 + 1, -((-(i + 1) * h) // height))
    x0 = (j * w) // width
    x1 = np.maximum(x0 + 1, -((-(j + 1) * w) // width))
    f = frame.astype(np.float64)
    csum = np.zeros((h + 1, w + 1, frame.shape[2]))
    csum[1:, 1:] = f.cumsum(0).cumsum(1)
    total = (csum[y1][:, x1] - csum[y0][:, x1] - csum[y1][:, x0] + csum[y0][:, x0])
    area = ((y1 - y0)[:, None] * (x1 - x0)[None, :])[:, :, None]
    return np.clip(np.round(total / area), 0, 255).astype(np.uint8)


def contact_sheet(frames: Sequence[Frame], width: int = 1024, height: int | None = None,
                  background: int = 0) -> Frame:
    """All frames in one image, in reading order, tiled by `nxny` into `width` × `height` (default:
    the frames' aspect ratio, as the film's container keeps it); rows left empty are cut off."""
    if not frames:
        raise PreviewError("a contact sheet needs at least one frame")
    rgb = [_rgb(np.asarray(f, dtype=np.uint8)) for f in frames]
    fh, fw = rgb[0].shape[:2]
    if height is None:
        height = max(1, round(width * fh / fw))
    nx, _ny, tw, th = nxny(len(rgb), width, height, fw, fh)
    rows = math.ceil(len(rgb) / nx)
    sheet = np.full((rows * th, nx * tw, 3), background, dtype=np.uint8)
    for k, f in enumerate(rgb):
        r, c = divmod(k, nx)
        sheet[r * th:(r + 1) * th, c * tw:(c + 1) * tw] = resize_area(f, tw, th)
    return sheet


def write_contact_sheet(path: str | os.PathLike[str], frames: Sequence[Frame], width: int = 1024,
                        height: int | None = None) -> Path:
    """`contact_sheet` as a PNG (atomic)."""
    target = Path(path)
    if target.suffix.lower() != ".png":
        raise PreviewError(f"{target}: the contact sheet is a .png file")
    return write_bytes(target, encode_image(contact_sheet(frames, width, height), ".png"))
