"""Keeping Numba's on-disk cache of the JIT kernels consistent with their sources.

Numba invalidates a cached function only when *its own* source file changes. The kernels inline code
and constants from the other JIT modules (a ray test from jit_shapes, a texture from jit_textures, a
column index from jit_scene, the compile options), so an edit to one of those would leave the
others' cached machine code stale: it happened while the compile options changed. `ensure_fresh`
hashes the sources of all of them together and, when the hash is not the one recorded beside the
cache, removes every cached JIT function so that they all compile anew.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from pathlib import Path

__all__ = ["JIT_MODULES", "ensure_fresh", "sources_digest"]

#: The modules whose compiled code depends on one another (their files sit in this folder).
JIT_MODULES = ("jit_cache", "jit_kernels", "jit_scene", "jit_shapes", "jit_textures")
_HERE = Path(__file__).resolve().parent
_STAMP = "fdd-jit-sources.sha256"


def sources_digest(folder: Path = _HERE) -> str:
    h = hashlib.sha256()
    for name in JIT_MODULES:
        h.update(name.encode())
        h.update((folder / f"{name}.py").read_bytes())
    return h.hexdigest()


def ensure_fresh(folder: Path = _HERE) -> bool:
    """Drop the JIT modules' cached functions when the sources changed since they were cached;
    True when it did. A folder we cannot write (a read-only install) is left as it is: Numba then
    does not cache there either."""
    cache = folder / "__pycache__"
    digest = sources_digest(folder)
    stamp = cache / _STAMP
    try:
        if stamp.read_text().strip() == digest:
            return False
    except OSError:
        pass
    try:
        cache.mkdir(exist_ok=True)
        for entry in cache.iterdir():
            if entry.name.split(".", 1)[0] in JIT_MODULES and entry.suffix in (".nbi", ".nbc"):
                with contextlib.suppress(OSError):  # another process may have removed it first
                    entry.unlink()
        tmp = cache / f".{_STAMP}.{os.getpid()}.tmp"
        tmp.write_text(digest + "\n")
        os.replace(tmp, stamp)
    except OSError:
        return False
    return True
