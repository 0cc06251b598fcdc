"""PNG bytes in memory for hover images (`data:` URIs).

OpenImageIO writes PNG to memory only through a C++ IOProxy, which its Python bindings do not
expose (checked against OIIO 3.2: no `set_write_ioproxy`, no ioproxy argument); a temporary file
per hover would cost a file-system round trip on the request path. An 8-bit RGB PNG is a zlib
stream of filtered scanlines in three chunks, so it is written here. The tests decode every image
with OpenImageIO.
"""

from __future__ import annotations

import base64
import struct
import zlib

import numpy as np
from numpy.typing import NDArray

__all__ = ["encode_png", "data_uri", "to_rgb8"]


def _chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def to_rgb8(image: NDArray[np.floating]) -> NDArray[np.uint8]:
    """Display-space floats (H, W, 3) in [0, 1] to bytes (no transfer curve: hover images are drawn
    in display space)."""
    a = np.asarray(image, dtype=np.float64)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) image, got shape {a.shape}")
    return np.round(np.clip(a, 0.0, 1.0) * 255.0).astype(np.uint8)


def encode_png(rgb: NDArray[np.uint8]) -> bytes:
    """An 8-bit RGB PNG of `rgb` (H, W, 3), rows unfiltered, zlib level 6.

    Measured on the hover images (flat background, thin lines): unfiltered rows compress better
    than the Up filter (10.8 vs 15.9 KB for a 320 x 200 path view), and level 9 costs ~50x the time
    of level 6 for 1 % less."""
    a = np.ascontiguousarray(rgb, dtype=np.uint8)
    if a.ndim != 3 or a.shape[2] != 3 or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"expected a non-empty (H, W, 3) uint8 image, got shape {a.shape}")
    h, w, _ = a.shape
    rows = np.zeros((h, 1 + 3 * w), dtype=np.uint8)  # filter byte 0 (None) before each row
    rows[:, 1:] = a.reshape(h, -1)
    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header)
            + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + _chunk(b"IEND", b""))


def data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")
