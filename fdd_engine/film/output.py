"""Where a film's frames go, how they are written, and which ones a resumed render may keep.

OUT is either a printf pattern with one integer field (`out/%04d.png`, frame i -> `out/0007.png`)
or a folder (then `OUT/frame_%04d.png`). Frame numbers are the 0-based sample indices i of (D.1)/(D.2).

Every file is written atomically (fdd_engine.atomic): the bytes go to a hidden temporary file in the
target's own folder and are renamed over the target with os.replace, which is atomic on one file
system. So a crash, a kill or a full disk mid-write leaves at worst a stray `.NAME.*.tmp` file, never a
partial frame under its final name; the next run removes such strays for the frames it renders.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

from fdd_engine import atomic
from fdd_engine.render.image import ImageError, file_data, store_image

__all__ = [
    "DEFAULT_FOLDER_PATTERN",
    "FRAME_EXTS",
    "OutputError",
    "atomic_write_bytes",
    "encode_frame",
    "encode_image",
    "frame_is_complete",
    "frame_paths",
    "remove_stale_temps",
    "resolve_pattern",
]

#: Frame file pattern inside a folder given as OUT.
DEFAULT_FOLDER_PATTERN = "frame_%04d.png"
#: Extensions a frame may have: sRGB 8-bit PNG, or linear float EXR.
FRAME_EXTS = (".png", ".exr")

# One integer conversion: %d, %4d, %04d (a literal percent sign is written %%).
_FIELD = re.compile(r"%(0?\d*)d")
_ANY_CONVERSION = re.compile(r"%(?!%)")


class OutputError(ValueError):
    """OUT cannot name a film's frames, or a frame cannot be written; the message says which."""


def resolve_pattern(out: str | os.PathLike[str], *, exts: tuple[str, ...] = FRAME_EXTS,
                    folder_pattern: str = DEFAULT_FOLDER_PATTERN) -> str:
    """The printf pattern for OUT: OUT itself when it holds one integer field, else OUT/`folder_pattern`
    when OUT is a folder (existing, ending in a separator, or without a file extension). `exts` are the
    file types a pattern may name (frames: .png/.exr; the Mitsuba film export: .xml)."""
    text = os.fspath(out)
    example = f"out/%04d{exts[0]}"
    if not text:
        raise OutputError(f"the output must be a frame pattern such as {example} or a folder")
    stripped = text.replace("%%", "")
    fields = _FIELD.findall(stripped)
    if fields:
        if len(fields) != 1 or len(_ANY_CONVERSION.findall(stripped)) != 1:
            raise OutputError(f"'{text}': a frame pattern must hold exactly one integer field like %04d")
        if "%" in os.path.dirname(stripped):
            raise OutputError(f"'{text}': the frame number field must be in the file name, not the folder")
        ext = Path(text).suffix.lower()
        if ext not in exts:
            raise OutputError(f"'{text}': frames must be {' or '.join(exts)} files, "
                              f"not '{ext or 'none'}'")
        return text
    if "%" in stripped:
        raise OutputError(f"'{text}': unsupported % field (use one integer field like %04d)")
    if text.endswith(("/", os.sep)) or Path(text).is_dir() or not Path(text).suffix:
        return os.path.join(text, folder_pattern)
    raise OutputError(f"'{text}': a film needs a frame pattern such as {example} or a folder, "
                      "not a single file name")


def frame_paths(out: str | os.PathLike[str], n: int, *, create: bool = False) -> list[Path]:
    """The n frame files of OUT (frame i from the pattern filled with i). With `create` the folder is
    made when missing."""
    if n < 1:
        raise OutputError(f"a film needs at least one frame, got {n}")
    pattern = resolve_pattern(out)
    paths = [Path(pattern % i) for i in range(n)]
    if create:
        try:
            paths[0].parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{paths[0].parent}: cannot create the frame folder: {exc.strerror or exc}"
                              ) from None
    return paths


def atomic_write_bytes(target: str | os.PathLike[str], data: bytes,
                       write: Callable[[Path, bytes], None] | None = None) -> Path:
    """Write `data` to `target` atomically (fdd_engine.atomic). `write` (for tests: a writer killed
    mid-file) replaces the plain file write."""
    if write is None:
        return atomic.write_bytes(target, data)
    final = Path(target)
    with atomic.atomic_target(final) as tmp:
        write(tmp, data)
    return final


def remove_stale_temps(paths: list[Path]) -> int:
    """Delete temporary files a killed writer left beside these frames; returns how many."""
    removed = 0
    by_folder: dict[Path, set[str]] = {}
    for p in paths:
        by_folder.setdefault(p.parent if str(p.parent) else Path("."), set()).add(atomic.temp_prefix(p))
    for folder, prefixes in by_folder.items():
        if not folder.is_dir():
            continue
        for entry in os.scandir(folder):
            name = entry.name
            if ".tmp" in name and entry.is_file() and any(name.startswith(pf) for pf in prefixes):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)
                    removed += 1
    return removed


def encode_frame(pixels: NDArray[np.floating], ext: str = ".png") -> bytes:
    """The file bytes of one frame: linear RGB -> sRGB 8-bit PNG (as `fddc render` writes), or linear
    float EXR. A pure function of the pixels, so every worker produces the same bytes."""
    ext = ext.lower()
    if ext not in FRAME_EXTS:
        raise OutputError(f"frames must be {' or '.join(FRAME_EXTS)} files, not '{ext}'")
    try:
        data = file_data(pixels, ext)
    except ValueError as exc:
        raise OutputError(f"a rendered frame: {exc}") from None
    return encode_image(data, ext)


def encode_image(data: NDArray[np.uint8] | NDArray[np.float32], ext: str = ".png") -> bytes:
    """The file bytes of an (H, W, C) uint8 (stored as is) or float32 image, encoded by OpenImageIO
    through a private temporary file (its Python binding has no in-memory writer)."""
    fd, tmp = tempfile.mkstemp(prefix="fdd-frame-", suffix=ext)
    os.close(fd)
    try:
        store_image(tmp, data, name=f"a {ext} image")
        return Path(tmp).read_bytes()
    except ImageError as exc:
        raise OutputError(str(exc)) from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def frame_is_complete(path: str | os.PathLike[str], size: tuple[int, int] | None = None) -> bool:
    """True when `path` is an image OpenImageIO opens and decodes to the end, of `size` (width,
    height) when given. A truncated or foreign file is not complete, so a resumed render redoes it."""
    p = Path(path)
    try:
        if not p.is_file() or p.stat().st_size == 0:
            return False
    except OSError:
        return False
    inp = oiio.ImageInput.open(str(p))
    if inp is None:
        oiio.geterror()  # clear the thread's error so it is not reported later
        return False
    try:
        spec = inp.spec()
        if size is not None and (spec.width, spec.height) != tuple(size):
            return False
        data = inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8)
        if data is None:
            inp.geterror()
            return False
        return True
    finally:
        inp.close()
