"""Files a Mitsuba scene refers to: baked textures (PFM), curve control points (text), meshes (PLY).

Names carry a hash of the content, so exporting the same frame twice writes the same names and
an unchanged file is not rewritten; each file is written to a temporary name and renamed into place.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import re
import shutil
import tempfile

import numpy as np
from numpy.typing import NDArray

from fdd_engine.atomic import write_bytes

_temp_dirs: list[str] = []


def _cleanup() -> None:
    for d in _temp_dirs:
        shutil.rmtree(d, ignore_errors=True)


atexit.register(_cleanup)


def safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "obj"


class Resources:
    """A folder receiving resource files; created lazily (a scene without resources writes none)."""

    def __init__(self, directory: str | None) -> None:
        self._dir = os.path.abspath(directory) if directory is not None else None
        self.written: list[str] = []

    @property
    def directory(self) -> str:
        if self._dir is None:
            self._dir = tempfile.mkdtemp(prefix="fdd-mitsuba-")
            _temp_dirs.append(self._dir)
        os.makedirs(self._dir, exist_ok=True)
        return self._dir

    def _put(self, stem: str, ext: str, data: bytes) -> str:
        digest = hashlib.sha1(data).hexdigest()[:12]
        path = os.path.join(self.directory, f"{safe_name(stem)}-{digest}{ext}")
        if not (os.path.exists(path) and os.path.getsize(path) == len(data)):
            write_bytes(path, data)
        self.written.append(path)
        return path

    def image(self, stem: str, rgb: NDArray[np.floating]) -> str:
        """A linear float RGB image (H, W, 3), row 0 at the top, as PFM (read raw by `bitmap`)."""
        return self._put(stem, ".pfm", pfm_bytes(rgb))

    def curve(self, stem: str, points: NDArray[np.floating], radius: float) -> str:
        """Control points for `linearcurve`/`bsplinecurve`: one 'x y z r' line per point."""
        pts = np.asarray(points, dtype=np.float64).tolist()
        lines = [f"{p[0]!r} {p[1]!r} {p[2]!r} {float(radius)!r}" for p in pts]
        return self._put(stem, ".txt", ("\n".join(lines) + "\n").encode())

    def mesh(self, stem: str, positions: NDArray[np.floating], normals: NDArray[np.floating],
             uvs: NDArray[np.floating], faces: NDArray[np.integer]) -> str:
        return self._put(stem, ".ply", ply_bytes(positions, normals, uvs, faces))


def pfm_bytes(rgb: NDArray[np.floating]) -> bytes:
    a = np.asarray(rgb, dtype=np.float32)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) image, got shape {a.shape}")
    h, w, _ = a.shape
    # PFM stores the bottom row first; negative scale = little endian.
    return f"PF\n{w} {h}\n-1.0\n".encode() + np.ascontiguousarray(a[::-1]).astype("<f4").tobytes()


def ply_bytes(positions: NDArray[np.floating], normals: NDArray[np.floating], uvs: NDArray[np.floating],
              faces: NDArray[np.integer]) -> bytes:
    """Binary little-endian PLY with per-vertex position, normal and uv, triangle faces."""
    p = np.asarray(positions, dtype="<f4").reshape(-1, 3)
    n = np.asarray(normals, dtype="<f4").reshape(-1, 3)
    t = np.asarray(uvs, dtype="<f4").reshape(-1, 2)
    f = np.asarray(faces, dtype="<i4").reshape(-1, 3)
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"element vertex {len(p)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\n"
              "property float u\nproperty float v\n"
              f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    verts = np.concatenate([p, n, t], axis=1).astype("<f4").tobytes()
    face_rec = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    face_rec["n"] = 3
    face_rec["i"] = f
    return header.encode() + verts + face_rec.tobytes()
