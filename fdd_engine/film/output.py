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
import struct
import tempfile
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

from fdd_engine import atomic
from fdd_engine.render.image import ImageError, file_data, image_spec, store_image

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
    """Delete temporary files a killed writer left beside these frames; returns how many. A
    temporary whose writer still runs (another render into the same folder) is left alone."""
    removed = 0
    by_folder: dict[Path, set[str]] = {}
    for p in paths:
        by_folder.setdefault(p.parent if str(p.parent) else Path("."), set()).add(atomic.temp_prefix(p))
    for folder, prefixes in by_folder.items():
        if not folder.is_dir():
            continue
        for entry in os.scandir(folder):
            name = entry.name
            prefix = next((pf for pf in prefixes if name.startswith(pf)), None)
            if (".tmp" in name and prefix is not None and entry.is_file()
                    and not atomic.writer_alive(name, prefix)):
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


#: OpenImageIO's format names for the extensions a memory file is written with.
_OIIO_FORMAT = {".png": "png", ".exr": "openexr"}


def encode_image(data: NDArray[np.uint8] | NDArray[np.float32], ext: str = ".png") -> bytes:
    """The file bytes of an (H, W, C) uint8 (stored as is) or float32 image, encoded by OpenImageIO.

    Its Python binding has no in-memory writer, so on Linux it writes into an anonymous memory file
    (memfd_create, reached as /proc/self/fd/N): nothing is left anywhere when a killed worker dies,
    where a temporary in the system temp folder used to stay behind (issue 14). The bytes are the
    ones `store_image` writes to a file (tested)."""
    ext = ext.lower()
    if hasattr(os, "memfd_create") and ext in _OIIO_FORMAT and os.path.isdir("/proc/self/fd"):
        return _encode_memfd(data, ext)
    fd, tmp = tempfile.mkstemp(prefix="fdd-frame-", suffix=ext)  # not Linux: a private temporary
    os.close(fd)
    try:
        store_image(tmp, data, name=f"a {ext} image")
        return Path(tmp).read_bytes()
    except ImageError as exc:
        raise OutputError(str(exc)) from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def _encode_memfd(data: NDArray[np.uint8] | NDArray[np.float32], ext: str) -> bytes:
    fd = os.memfd_create("fdd-frame", getattr(os, "MFD_CLOEXEC", 0))
    try:
        path = f"/proc/self/fd/{fd}"
        out = oiio.ImageOutput.create(_OIIO_FORMAT[ext])
        if out is None:
            raise OutputError(f"no {ext} writer in this OpenImageIO ({oiio.geterror()})")
        if not out.open(path, image_spec(data, ext)):
            raise OutputError(f"a {ext} image: cannot open for writing ({out.geterror()})")
        ok = out.write_image(np.ascontiguousarray(data))
        out.close()
        if not ok:
            raise OutputError(f"a {ext} image: write failed ({out.geterror()})")
        size = os.fstat(fd).st_size
        data = os.pread(fd, size, 0)
        # OpenImageIO reports success even when the file could not grow (a full disk, a file size
        # limit): the bytes are checked to decode completely before anyone writes them out
        complete = _png_bytes_complete(data, None) if ext == ".png" else _decodes(path)
        if not complete:
            raise OutputError(f"a {ext} image could not be encoded completely (no space left for it?)")
        return data
    finally:
        os.close(fd)


def _decodes(path: str) -> bool:
    inp = oiio.ImageInput.open(path)
    if inp is None:
        oiio.geterror()
        return False
    try:
        spec = inp.spec()
        ok = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT) is not None
        if not ok:
            inp.geterror()
        return ok
    finally:
        inp.close()


def frame_is_complete(path: str | os.PathLike[str], size: tuple[int, int] | None = None) -> bool:
    """True when `path` is an image that decodes to the end, of `size` (width, height) when given.
    A truncated or foreign file is not complete, so a resumed render redoes it.

    A PNG is checked here, chunk by chunk (every CRC, the IDAT stream inflated to exactly the rows
    IHDR promises, IEND last), without libpng, which prints its complaints about a damaged file
    straight onto stderr. Other formats are decoded by OpenImageIO."""
    p = Path(path)
    try:
        if not p.is_file() or p.stat().st_size == 0:
            return False
    except OSError:
        return False
    if p.suffix.lower() == ".png":
        return _png_complete(p, size)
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


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Channels of each PNG colour type (0 grey, 2 RGB, 3 palette, 4 grey+alpha, 6 RGBA).
_PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def _png_complete(path: Path, size: tuple[int, int] | None) -> bool:
    try:
        data = path.read_bytes()
    except OSError:
        return False
    return _png_bytes_complete(data, size)


def _png_bytes_complete(data: bytes, size: tuple[int, int] | None) -> bool:
    if not data.startswith(_PNG_SIGNATURE):
        return False
    pos, width, height, row_bytes, ended = len(_PNG_SIGNATURE), 0, 0, 0, False
    inflate = zlib.decompressobj()
    got = 0
    try:
        while pos + 12 <= len(data):
            length, kind = struct.unpack(">I4s", data[pos:pos + 8])
            body = data[pos + 8:pos + 8 + length]
            if len(body) != length or pos + 12 + length > len(data):
                return False
            (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
            if zlib.crc32(kind + body) != crc:
                return False
            pos += 12 + length
            if kind == b"IHDR":
                width, height, depth, colour, _c, _f, interlace = struct.unpack(">IIBBBBB", body)
                if colour not in _PNG_CHANNELS or interlace != 0:
                    return False
                row_bytes = 1 + (width * _PNG_CHANNELS[colour] * depth + 7) // 8
            elif kind == b"IDAT":
                if got > row_bytes * height:  # more pixel data than IHDR promises
                    return False
                got += len(inflate.decompress(body, row_bytes * height + 1 - got))
            elif kind == b"IEND":
                ended = True
                break
    except (struct.error, zlib.error):
        return False
    if not ended or not width or got != row_bytes * height or not inflate.eof:
        return False
    return size is None or (width, height) == tuple(size)
