"""Moving frames between image files and a `.fddfilm`: collect, pack, unpack."""

from __future__ import annotations

import os
import re
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from fdd_engine.atomic import write_bytes
from fdd_engine.film.output import (
    OutputError,
    encode_image,
    frame_paths,
    resolve_pattern,
)
from fdd_engine.film.preview import read_frame8
from fdd_engine.film.store import FilmInfo, iter_frames, verify, write_film

__all__ = ["collect_frames", "pack", "unpack"]

_FIELD = re.compile(r"%0?\d*d")
_IMAGE_EXTS = (".png",)


def _natural(p: Path) -> list[object]:
    """frame_2 before frame_10."""
    return [int(s) if s.isdigit() else s for s in re.split(r"(\d+)", p.name)]


def collect_frames(sources: Sequence[str | os.PathLike[str]]) -> list[Path]:
    """The frame files named by `sources`, in film order: a folder gives its .png files (natural
    order), a printf pattern its files from number 0 (or 1) while they exist, a file itself."""
    found: list[Path] = []
    for src in sources:
        text = os.fspath(src)
        if _FIELD.search(text.replace("%%", "")):
            pattern = resolve_pattern(text)
            first = 0 if Path(pattern % 0).is_file() else 1
            i = first
            while Path(pattern % i).is_file():
                found.append(Path(pattern % i))
                i += 1
            if i == first:
                raise OutputError(f"'{text}': no frame files match this pattern")
        elif Path(text).is_dir():
            files = sorted((p for p in Path(text).iterdir()
                            if p.suffix.lower() in _IMAGE_EXTS and not p.name.startswith(".")), key=_natural)
            if not files:
                raise OutputError(f"{text}: the folder holds no .png frames")
            found.extend(files)
        elif Path(text).is_file():
            found.append(Path(text))
        elif Path(text).exists():
            raise OutputError(f"{text}: not a regular file or folder (a device, FIFO or socket)")
        else:
            raise OutputError(f"{text}: no such file or folder")
    if not found:
        raise OutputError("no frames given")
    return found


def pack(sources: Sequence[str | os.PathLike[str]], out: str | os.PathLike[str], method: str = "auto",
         times: Sequence[float] | None = None, fps: float = 25.0) -> FilmInfo:
    """Store the 8-bit frames named by `sources` in the film file `out`. Frame i's time is times[i],
    else i / fps."""
    files = collect_frames(sources)
    if times is None:
        if not fps > 0:
            raise ValueError(f"the frame rate must be positive, got {fps}")
        times = [i / fps for i in range(len(files))]
    if len(times) != len(files):
        raise ValueError(f"{len(times)} frame times for {len(files)} frames")

    def frames() -> Iterator[np.ndarray]:
        first: tuple[int, ...] | None = None
        for f in files:
            a = read_frame8(f)
            if first is None:
                first = a.shape
            elif a.shape != first:
                raise OutputError(f"{f}: {a.shape[1]}x{a.shape[0]} with {a.shape[2]} channel(s), but "
                                  f"{files[0]} is {first[1]}x{first[0]} with {first[2]}")
            yield a

    return write_film(out, frames(), times, method)


def unpack(film: str | os.PathLike[str], out: str | os.PathLike[str]) -> list[Path]:
    """Write every frame of `film` as an 8-bit PNG: OUT is a folder (OUT/frame_%04d.png) or a pattern.
    The pixels are the stored ones, bit for bit. A damaged film is refused before any frame is written."""
    info = verify(film)
    paths = frame_paths(out, info.frames, create=True)
    if paths[0].suffix.lower() != ".png":
        raise OutputError(f"'{out}': unpacked frames are .png files")
    for path, (_t, frame) in zip(paths, iter_frames(film), strict=True):
        write_bytes(path, encode_image(frame, ".png"))
    return paths
