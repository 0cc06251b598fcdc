"""MP4 films and previews: H.264 in yuv420p through the ffmpeg that the `imageio-ffmpeg` wheel carries.

Why a dependency: an MP4 needs an H.264 encoder, which is far beyond what we should write, and
OpenImageIO reads movies but does not write them. `imageio-ffmpeg` is a small wheel that ships a
static ffmpeg binary for the platform (nothing to install by hand, no system ffmpeg needed) and
pipes raw frames to it. yuv420p is what every player decodes; it halves the chroma resolution,
so frames come back close to, not equal to, the PNGs (the lossless film is the .fddfilm).
yuv420p wants even sides: an odd-sized frame is padded by repeating its last row or column.
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fdd_engine.atomic import atomic_target
from fdd_engine.film.preview import PreviewError, _rgb

__all__ = ["MAX_FPS", "read_mp4", "write_mp4"]

Frame = NDArray[np.uint8]
#: Highest frame rate an MP4 may have here.
MAX_FPS = 240.0
#: x264 constant rate factor: 18 is visually lossless for renders.
CRF = 18


def _even(frame: Frame) -> Frame:
    h, w = frame.shape[:2]
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge") if (h % 2 or w % 2) else frame


def write_mp4(path: str | os.PathLike[str], frames: Sequence[Frame], fps: float = 25.0) -> Path:
    """An H.264 MP4 (yuv420p, even sides) of `frames` (uint8, one size) at `fps`, written atomically."""
    import imageio_ffmpeg

    if not frames:
        raise PreviewError("a video needs at least one frame")
    if not (0 < fps <= MAX_FPS):
        raise PreviewError(f"the video rate must be in (0, {MAX_FPS:g}] frames per second, got {fps}")
    target = Path(path)
    if target.suffix.lower() != ".mp4":
        raise PreviewError(f"{target}: a video is an .mp4 file")
    rgb = [_even(_rgb(np.asarray(f, dtype=np.uint8))) for f in frames]
    h, w = rgb[0].shape[:2]
    for i, f in enumerate(rgb):
        if f.shape[:2] != (h, w):
            raise PreviewError(f"frame {i} is {f.shape[1]}x{f.shape[0]}, the first is {w}x{h}")
    with atomic_target(target) as tmp:
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (w, h), fps=float(fps), codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
            quality=None, macro_block_size=1, ffmpeg_log_level="error",
            output_params=["-crf", str(CRF), "-preset", "medium", "-movflags", "+faststart", "-f", "mp4"])
        try:
            writer.send(None)  # start ffmpeg
            for f in rgb:
                writer.send(np.ascontiguousarray(f))
            writer.close()
        except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
            writer.close()
            raise PreviewError(f"{target}: ffmpeg could not encode the video: {exc}") from None
    return target


def read_mp4(path: str | os.PathLike[str]) -> list[Frame]:
    """Every frame of a video as uint8 RGB (H, W, 3), decoded by the same ffmpeg."""
    import imageio_ffmpeg

    gen = imageio_ffmpeg.read_frames(str(path), pix_fmt="rgb24")
    try:
        meta = next(gen)
        w, h = meta["size"]
        return [np.frombuffer(b, dtype=np.uint8).reshape(h, w, 3).copy() for b in gen]
    except (OSError, RuntimeError, StopIteration) as exc:
        raise PreviewError(f"{path}: cannot decode the video: {exc}") from None
    finally:
        gen.close()
