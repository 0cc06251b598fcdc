"""The C sources of the render kernel and their digest (standard library only: setup.py runs it
before the package can be imported).

setup.py compiles the digest into the extension (`_kernel.SOURCES_SHA256`); `fdd_engine.render.kernel`
compares it with the sources in the tree at import, so an extension built from other sources than
these is refused with the command that rebuilds it, instead of silently running stale machine code.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["PACKAGE", "SOURCE_GLOBS", "digest", "sources"]

#: The fdd_engine package folder.
PACKAGE = Path(__file__).resolve().parent.parent
#: Every file the kernel's translation unit (render/kernel.c) includes, as globs under PACKAGE:
#: a new shape's C file (shapes/<kind>.c) is found without a list.
SOURCE_GLOBS = ("render/*.c", "render/*.h", "shapes/*.c")


def sources(root: Path = PACKAGE) -> list[Path]:
    """The kernel's C sources under root, in a fixed order."""
    return sorted({p for pattern in SOURCE_GLOBS for p in root.glob(pattern)})


def digest(root: Path = PACKAGE) -> str:
    """sha256 over each source's path (relative to root) and bytes."""
    h = hashlib.sha256()
    for p in sources(root):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()
