"""The `.fddfilm` film store: lossless frames as run-length pictures or delta "adjustments" (B.3.2).

The thesis kept a film either as a list of run-length coded pictures or as FrameAdjustments (the
pixels that changed since the previous frame); its Table B.4 compares the two and formula (B.1)
notes that the delta film would gain by coding its first frame as a run-length picture. Here each
frame is a record of one of two kinds, so a file can mix them:

  R  run-length picture: the frame's pixels in row-major order as runs of one colour.
  D  adjustments against the previous frame: the changed pixels as spans (gap, length), the new
     colours of those pixels run-length coded as well (the improvement B.3.2 proposes).

Methods: `runlength` writes only R records; `delta` writes R for frame 0 (B.1) and D for the rest;
`auto` writes, per frame, whichever of R and D is smaller. Pixel coordinates are varints, so there
is no limit on the frame size (the thesis's single-integer coordinates limited it to small films).

Layout (little-endian; docs/film.md has the table):

  header  magic b"FDDFILM\\x1a", version u16, channels u8, method u8, width u32, height u32, frames u32
  times   frames × f64
  index   frames × (kind u8, offset u64, length u32, crc32 u32)
  crc32   u32 of header, times and index
  records the frame payloads at their offsets

Payloads are built from unsigned LEB128 varints and raw colour bytes (channels per pixel):
  R = varint runs, varint run_length × runs, colours × runs
  D = varint spans, varint gap × spans, varint length × spans, then an R payload over the changed pixels
"""

from __future__ import annotations

import os
import struct
import zlib
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from fdd_engine.atomic import atomic_target

__all__ = [
    "KIND_DELTA",
    "KIND_RUNLENGTH",
    "METHODS",
    "FilmFormatError",
    "FilmInfo",
    "count_adjustments",
    "decode_delta",
    "decode_runlength",
    "encode_delta",
    "encode_runlength",
    "iter_frames",
    "read_info",
    "verify",
    "write_film",
]

MAGIC = b"FDDFILM\x1a"
VERSION = 1
KIND_RUNLENGTH = ord("R")
KIND_DELTA = ord("D")
METHODS = ("runlength", "delta", "auto")
_METHOD_CODE = {name: i for i, name in enumerate(METHODS)}
_HEADER = struct.Struct("<8sHBBIII")
_ENTRY = struct.Struct("<BQII")
_CRC = struct.Struct("<I")
_MAX_SIDE = 1 << 16
_MAX_FRAMES = 1 << 24
#: Largest frame a film may hold, in bytes of pixels (a 8192 x 8192 RGBA frame). A run-length
#: record can describe any number of pixels in a few bytes, so without this bound a 63-byte file
#: could make a reader allocate 16 GiB (a decompression bomb).
MAX_FRAME_BYTES = 1 << 28

Frame = NDArray[np.uint8]


class FilmFormatError(ValueError):
    """A film file is not a valid .fddfilm (truncated, corrupt, other version); the message names the
    file and the byte offset where reading failed."""


# --------------------------------------------------------------------------- varints


def _varint_encode(values: NDArray[np.integer]) -> bytes:
    """Unsigned LEB128, vectorised: 7 bits per byte, high bit set on all but the last byte."""
    v = np.asarray(values, dtype=np.uint64).ravel()
    if v.size == 0:
        return b""
    nbytes = np.ones(v.shape, dtype=np.int64)
    for k in range(1, 10):
        nbytes += v >= np.uint64(1 << (7 * k))
    owner = np.repeat(np.arange(v.size), nbytes)
    first = np.cumsum(nbytes) - nbytes
    pos = np.arange(owner.size) - first[owner]
    out = (v[owner] >> (np.uint64(7) * pos.astype(np.uint64))) & np.uint64(0x7F)
    out |= np.where(pos < nbytes[owner] - 1, np.uint64(0x80), np.uint64(0))
    return out.astype(np.uint8).tobytes()


def _varint_decode(buf: NDArray[np.uint8], pos: int, count: int, what: str) -> tuple[NDArray[np.int64], int]:
    """`count` varints from buf[pos:]; returns them and the position after the last."""
    if count == 0:
        return np.zeros(0, dtype=np.int64), pos
    tail = buf[pos:pos + 10 * count]
    ends = np.flatnonzero(tail < 0x80)
    if ends.size < count:
        raise _Corrupt(f"{what}: data ends inside a number")
    ends = ends[:count]
    starts = np.concatenate(([0], ends[:-1] + 1))
    if np.any(ends - starts >= 5):
        raise _Corrupt(f"{what}: number out of range")
    span = tail[: ends[-1] + 1].astype(np.uint64)
    owner = np.repeat(np.arange(count), ends - starts + 1)
    shift = (np.arange(span.size) - starts[owner]).astype(np.uint64) * np.uint64(7)
    vals = np.add.reduceat((span & np.uint64(0x7F)) << shift, starts)
    return vals.astype(np.int64), pos + int(ends[-1]) + 1


def _one_varint(buf: NDArray[np.uint8], pos: int, what: str) -> tuple[int, int]:
    vals, pos = _varint_decode(buf, pos, 1, what)
    return int(vals[0]), pos


class _Corrupt(Exception):
    """Internal: a payload is malformed; turned into FilmFormatError with the file and frame."""


# --------------------------------------------------------------------------- frame codecs


def _pixels(frame: Frame) -> NDArray[np.uint8]:
    return frame.reshape(-1, frame.shape[2])


def _rle(flat: NDArray[np.uint8]) -> bytes:
    n = flat.shape[0]
    if n == 0:
        return _varint_encode(np.array([0]))
    change = np.any(flat[1:] != flat[:-1], axis=1)
    starts = np.concatenate(([0], np.flatnonzero(change) + 1))
    lengths = np.diff(np.concatenate((starts, [n])))
    return _varint_encode(np.array([starts.size])) + _varint_encode(lengths) + flat[starts].tobytes()


def _unrle(buf: NDArray[np.uint8], pos: int, n_pixels: int, channels: int) -> tuple[NDArray[np.uint8], int]:
    runs, pos = _one_varint(buf, pos, "run count")
    if runs > n_pixels:
        raise _Corrupt(f"{runs} runs for {n_pixels} pixels")
    lengths, pos = _varint_decode(buf, pos, runs, "run lengths")
    if int(lengths.sum()) != n_pixels or (runs and int(lengths.min()) < 1):
        raise _Corrupt(f"runs cover {int(lengths.sum())} pixels, the frame has {n_pixels}")
    end = pos + runs * channels
    if end > buf.size:
        raise _Corrupt("colours end early")
    colours = buf[pos:end].reshape(runs, channels)
    return np.repeat(colours, lengths, axis=0), end


def encode_runlength(frame: Frame) -> bytes:
    """A run-length picture (record kind R) of an (H, W, C) uint8 frame."""
    return _rle(_pixels(frame))


def _changed(prev: Frame, frame: Frame) -> NDArray[np.bool_]:
    return np.any(_pixels(prev) != _pixels(frame), axis=1)


def count_adjustments(prev: Frame | None, frame: Frame) -> int:
    """Pixels that differ from `prev` (from an all-zero frame when None): the thesis's adjustment
    count (Table B.4 rows iii and iv)."""
    base = np.zeros_like(frame) if prev is None else prev
    return int(np.count_nonzero(_changed(base, frame)))


def encode_delta(prev: Frame, frame: Frame) -> bytes:
    """The adjustments (record kind D) that turn `prev` into `frame`."""
    if prev.shape != frame.shape:
        raise ValueError(f"frames differ in shape: {prev.shape} and {frame.shape}")
    mask = _changed(prev, frame)
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    gaps = starts - np.concatenate(([0], ends[:-1]))
    head = _varint_encode(np.array([starts.size])) + _varint_encode(gaps) + _varint_encode(ends - starts)
    return head + _rle(_pixels(frame)[mask])


def decode_runlength(payload: bytes, width: int, height: int, channels: int) -> Frame:
    buf = np.frombuffer(payload, dtype=np.uint8)
    flat, end = _unrle(buf, 0, width * height, channels)
    if end != buf.size:
        raise _Corrupt(f"{buf.size - end} stray bytes after the picture")
    return flat.reshape(height, width, channels)


def decode_delta(payload: bytes, prev: Frame) -> Frame:
    buf = np.frombuffer(payload, dtype=np.uint8)
    height, width, channels = prev.shape
    n = width * height
    spans, pos = _one_varint(buf, 0, "span count")
    if spans > n:
        raise _Corrupt(f"{spans} spans for {n} pixels")
    gaps, pos = _varint_decode(buf, pos, spans, "span gaps")
    lengths, pos = _varint_decode(buf, pos, spans, "span lengths")
    if spans and (int(lengths.min()) < 1 or (spans > 1 and int(gaps[1:].min()) < 1)):
        raise _Corrupt("empty or touching spans")
    ends = np.cumsum(gaps + lengths)
    if spans and int(ends[-1]) > n:
        raise _Corrupt(f"adjustments reach pixel {int(ends[-1])}, the frame has {n}")
    total = int(lengths.sum())
    colours, end = _unrle(buf, pos, total, channels)
    if end != buf.size:
        raise _Corrupt(f"{buf.size - end} stray bytes after the adjustments")
    starts = ends - lengths
    index = np.repeat(starts - (np.cumsum(lengths) - lengths), lengths) + np.arange(total)
    out = _pixels(prev).copy()
    out[index] = colours
    return out.reshape(prev.shape)


# --------------------------------------------------------------------------- files


@dataclass(frozen=True)
class FilmInfo:
    """What a film file's header and index say (no pixels decoded)."""

    path: Path
    version: int
    width: int
    height: int
    channels: int
    method: str
    times: tuple[float, ...]
    kinds: tuple[str, ...]
    """'R' or 'D' per frame."""
    record_sizes: tuple[int, ...]
    file_size: int

    @property
    def frames(self) -> int:
        return len(self.times)


@dataclass(frozen=True)
class _Entry:
    kind: int
    offset: int
    length: int
    crc: int


def _check_frame(frame: NDArray, index: int, shape: tuple[int, ...] | None) -> Frame:
    a = np.asarray(frame)
    if a.dtype != np.uint8:
        raise ValueError(f"frame {index}: the film store holds 8-bit frames, got {a.dtype}")
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 2, 3, 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"frame {index}: expected an (H, W, C) image, got shape {a.shape}")
    if a.shape[0] > _MAX_SIDE or a.shape[1] > _MAX_SIDE:
        raise ValueError(f"frame {index}: {a.shape[1]}x{a.shape[0]} is larger than {_MAX_SIDE} per side")
    if shape is not None and a.shape != shape:
        raise ValueError(f"frame {index} is {a.shape[1]}x{a.shape[0]}x{a.shape[2]}, the film is "
                         f"{shape[1]}x{shape[0]}x{shape[2]}")
    return np.ascontiguousarray(a)


def write_film(path: str | os.PathLike[str], frames: Iterable[NDArray[np.uint8]], times: Sequence[float],
               method: str = "auto") -> FilmInfo:
    """Store `frames` (uint8 (H, W, C), all one shape) with their times; atomic like every output."""
    if method not in METHODS:
        raise ValueError(f"unknown film method '{method}' (known: {', '.join(METHODS)})")
    ts = [float(t) for t in times]
    n = len(ts)
    if n < 1:
        raise ValueError("a film needs at least one frame")
    if n > _MAX_FRAMES:
        raise ValueError(f"a film holds at most {_MAX_FRAMES} frames")
    if not all(np.isfinite(ts)):
        raise ValueError("frame times must be finite numbers")
    target = Path(path)
    entries: list[_Entry] = []
    shape: tuple[int, ...] | None = None
    index_size = n * _ENTRY.size
    data_start = _HEADER.size + 8 * n + index_size + _CRC.size
    with atomic_target(target) as tmp, open(tmp, "wb") as fh:
        fh.write(b"\0" * data_start)
        offset = data_start
        prev: Frame | None = None
        count = 0
        for i, raw in enumerate(frames):
            if i >= n:
                raise ValueError(f"more frames than times ({n})")
            frame = _check_frame(raw, i, shape)
            shape = frame.shape
            kind, payload = _choose(prev, frame, method)
            fh.write(payload)
            entries.append(_Entry(kind, offset, len(payload), zlib.crc32(payload)))
            offset += len(payload)
            prev = frame
            count += 1
        if count != n:
            raise ValueError(f"{count} frames for {n} times")
        assert shape is not None
        head = _HEADER.pack(MAGIC, VERSION, shape[2], _METHOD_CODE[method], shape[1], shape[0], n)
        meta = head + struct.pack(f"<{n}d", *ts) + b"".join(
            _ENTRY.pack(e.kind, e.offset, e.length, e.crc) for e in entries)
        fh.seek(0)
        fh.write(meta + _CRC.pack(zlib.crc32(meta)))
    return read_info(target)


def _choose(prev: Frame | None, frame: Frame, method: str) -> tuple[int, bytes]:
    if prev is None or method == "runlength":
        return KIND_RUNLENGTH, encode_runlength(frame)
    delta = encode_delta(prev, frame)
    if method == "delta":
        return KIND_DELTA, delta
    rle = encode_runlength(frame)
    return (KIND_DELTA, delta) if len(delta) < len(rle) else (KIND_RUNLENGTH, rle)


def _read_meta(path: Path, fh: BinaryIO) -> tuple[FilmInfo, list[_Entry]]:
    size = os.fstat(fh.fileno()).st_size

    def fail(msg: str, at: int) -> FilmFormatError:
        return FilmFormatError(f"{path}: {msg} (at byte {at})")

    head = fh.read(_HEADER.size)
    if len(head) < 8 or head[:8] != MAGIC:
        raise fail("not an .fddfilm file (bad magic number)", 0)
    if len(head) < _HEADER.size:
        raise fail(f"truncated header ({len(head)} of {_HEADER.size} bytes)", len(head))
    _, version, channels, method_code, width, height, n = _HEADER.unpack(head)
    if version != VERSION:
        raise fail(f"film format version {version} is not supported (this build reads {VERSION})", 8)
    if not (1 <= channels <= 4) or not (1 <= width <= _MAX_SIDE) or not (1 <= height <= _MAX_SIDE):
        raise fail(f"impossible frame format {width}x{height}x{channels}", 10)
    if not (1 <= n <= _MAX_FRAMES) or method_code >= len(METHODS):
        raise fail(f"impossible header (frames {n}, method {method_code})", 10)
    if width * height * channels > MAX_FRAME_BYTES:
        raise fail(f"frames of {width}x{height}x{channels} are larger than the "
                   f"{MAX_FRAME_BYTES >> 20} MiB a frame may have", 10)
    rest_size = 8 * n + n * _ENTRY.size
    if _HEADER.size + rest_size + _CRC.size > size:  # before reading: the count is the file's claim
        raise fail(f"truncated: the header announces {n} frames but the file ends", size)
    rest = fh.read(rest_size + _CRC.size)
    if len(rest) < rest_size + _CRC.size:
        raise fail(f"truncated: the header announces {n} frames but the file ends", _HEADER.size + len(rest))
    meta = head + rest[:rest_size]
    (crc,) = _CRC.unpack(rest[rest_size:])
    if zlib.crc32(meta) != crc:
        raise fail("corrupt header or frame index (checksum mismatch)", _HEADER.size)
    times = struct.unpack(f"<{n}d", rest[: 8 * n])
    entries = [_Entry(*_ENTRY.unpack_from(rest, 8 * n + k * _ENTRY.size)) for k in range(n)]
    data_start = _HEADER.size + rest_size + _CRC.size
    expected = data_start  # records follow one another with nothing between or after them
    for k, e in enumerate(entries):
        at = _HEADER.size + 8 * n + k * _ENTRY.size
        if e.kind not in (KIND_RUNLENGTH, KIND_DELTA):
            raise fail(f"frame {k}: unknown record kind {e.kind}", at)
        if k == 0 and e.kind == KIND_DELTA:
            raise fail("frame 0 is a delta record, but it has no previous frame", at)
        if e.offset < data_start or e.offset + e.length > size:
            raise fail(f"truncated: frame {k} lies at bytes {e.offset}..{e.offset + e.length}, "
                       f"the file has {size}", min(size, e.offset))
        if e.offset != expected:
            raise fail(f"frame {k} starts at byte {e.offset}, not right after the previous record "
                       f"({expected})", at)
        expected = e.offset + e.length
    if expected != size:  # every byte is covered by a checksum: nothing may trail the last record
        raise fail(f"{size - expected} stray bytes after the last frame", expected)
    info = FilmInfo(path, version, width, height, channels, METHODS[method_code], tuple(times),
                    tuple(chr(e.kind) for e in entries), tuple(e.length for e in entries), size)
    return info, entries


def _open(path: str | os.PathLike[str]) -> tuple[Path, BinaryIO]:
    p = Path(path)
    try:
        return p, open(p, "rb")
    except OSError as exc:
        raise OSError(f"{p}: cannot read: {exc.strerror or exc}") from None


def read_info(path: str | os.PathLike[str]) -> FilmInfo:
    """Header and index of a film; FilmFormatError when they are damaged."""
    p, fh = _open(path)
    with fh:
        return _read_meta(p, fh)[0]


def verify(path: str | os.PathLike[str]) -> FilmInfo:
    """Check the header and every record's checksum without decoding pixels (so `unpack` can refuse
    a damaged film before it writes anything)."""
    p, fh = _open(path)
    with fh:
        info, entries = _read_meta(p, fh)
        for k, e in enumerate(entries):
            fh.seek(e.offset)
            payload = fh.read(e.length)
            if len(payload) != e.length or zlib.crc32(payload) != e.crc:
                raise FilmFormatError(f"{p}: frame {k} is corrupt (checksum mismatch) (at byte {e.offset})")
    return info


def iter_frames(path: str | os.PathLike[str]) -> Iterator[tuple[float, Frame]]:
    """(time, uint8 (H, W, C) frame) for each frame, decoded in order; checks every record's CRC."""
    p, fh = _open(path)
    with fh:
        info, entries = _read_meta(p, fh)
        prev: Frame | None = None
        for k, e in enumerate(entries):
            fh.seek(e.offset)
            payload = fh.read(e.length)
            if len(payload) != e.length:
                raise FilmFormatError(f"{p}: truncated: frame {k} ends early "
                                      f"(at byte {e.offset + len(payload)})")
            if zlib.crc32(payload) != e.crc:
                raise FilmFormatError(f"{p}: frame {k} is corrupt (checksum mismatch) (at byte {e.offset})")
            try:
                if e.kind == KIND_RUNLENGTH:
                    frame = decode_runlength(payload, info.width, info.height, info.channels)
                else:
                    assert prev is not None
                    frame = decode_delta(payload, prev)
            except _Corrupt as exc:
                raise FilmFormatError(f"{p}: frame {k} is corrupt: {exc} (at byte {e.offset})") from None
            prev = frame
            yield info.times[k], frame
