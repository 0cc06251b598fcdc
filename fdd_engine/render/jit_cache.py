"""Keeping Numba's on-disk cache of the render kernels consistent with their sources.

Numba invalidates a cached function only when *its own* source file changes. The kernels inline code
and constants from the other JIT modules (a ray test from a shape module, a texture from
jit_textures, a column index from shapes/layout, the compile options), so an edit to one of those
would leave the others' cached machine code stale: it happened while the compile options changed.
`ensure_fresh` hashes the sources of all of them together and, when the hash is not the one recorded
beside the cache, removes every cached JIT function so that they all compile anew.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from pathlib import Path

__all__ = ["JIT_MODULES", "ensure_fresh", "sources_digest"]

_ROOT = Path(__file__).resolve().parent.parent
#: The modules whose compiled code depends on one another, as paths under the fdd_engine package:
#: render/jit_*.py and every module of fdd_engine.shapes (a new shape module is found without a list).
JIT_MODULES = tuple(sorted(p.relative_to(_ROOT).with_suffix("").as_posix()
                           for pattern in ("render/jit_*.py", "shapes/*.py") for p in _ROOT.glob(pattern)))
_STAMP = "fdd-jit-sources.sha256"


def sources_digest(root: Path = _ROOT) -> str:
    h = hashlib.sha256()
    for name in JIT_MODULES:
        h.update(name.encode())
        h.update((root / f"{name}.py").read_bytes())
    return h.hexdigest()


def ensure_fresh(root: Path = _ROOT) -> bool:
    """Drop the JIT modules' cached functions when the sources changed since they were cached;
    True when it did. A folder we cannot write (a read-only install) is left as it is: Numba then
    does not cache there either."""
    digest = sources_digest(root)
    stamp = root / "render" / "__pycache__" / _STAMP
    try:
        if stamp.read_text().strip() == digest:
            return False
    except OSError:
        pass
    try:
        by_folder: dict[Path, set[str]] = {}
        for name in JIT_MODULES:
            folder, module = name.rsplit("/", 1)
            by_folder.setdefault(root / folder / "__pycache__", set()).add(module)
        for cache, modules in by_folder.items():
            cache.mkdir(exist_ok=True)
            for entry in cache.iterdir():
                if entry.name.split(".", 1)[0] in modules and entry.suffix in (".nbi", ".nbc"):
                    with contextlib.suppress(OSError):  # another process may have removed it first
                        entry.unlink()
        tmp = stamp.parent / f".{_STAMP}.{os.getpid()}.tmp"
        tmp.write_text(digest + "\n")
        os.replace(tmp, stamp)
    except OSError:
        return False
    return True
