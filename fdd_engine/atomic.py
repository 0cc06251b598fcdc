"""Atomic file writes: readers (a film player, a test, a resumed render) never see half a file.

The data goes to a hidden temporary file in the target's own folder, is fsync'd, and is renamed over
the target with os.replace, which is atomic on one file system. A crash, a kill or a full disk
mid-write leaves at worst a stray `.NAME.*.tmp.EXT` file (see `temp_prefix`), never a partial file
under the final name. Every writer in FDD (images, frames, films, IR, Mitsuba scenes and resources,
arrays) goes through here.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_target", "temp_prefix", "write_bytes", "write_text"]

#: Mode of a new file; an existing file keeps its own (mkstemp alone would give 0o600).
NEW_FILE_MODE = 0o644


def temp_prefix(path: str | os.PathLike[str]) -> str:
    """The name prefix of `path`'s temporaries, so a later run can find a crashed run's strays."""
    return f".{Path(path).name}."


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike[str], *, suffix: str | None = None) -> Iterator[Path]:
    """A temporary path in the target's folder for a writer to fill and close.

    The name is hidden and keeps the target's extension (`.x.png.abc.tmp.png`) unless `suffix` is
    given, so writers that choose a format by extension (OpenImageIO, numpy.savez) still work. When the
    block ends without an exception the file is fsync'd and renamed over `path`, keeping an existing
    file's mode (else NEW_FILE_MODE); on any exception the temporary is removed. The folder must exist.
    """
    final = Path(path)
    folder = final.parent if str(final.parent) else Path(".")
    fd, name = tempfile.mkstemp(dir=folder, prefix=temp_prefix(final),
                                suffix=f".tmp{final.suffix}" if suffix is None else suffix)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _fsync(tmp)
        try:
            mode = os.stat(final).st_mode & 0o777
        except FileNotFoundError:
            mode = NEW_FILE_MODE
        os.chmod(tmp, mode)
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write `data` to `path` atomically; returns `path` as a Path."""
    final = Path(path)
    with atomic_target(final) as tmp:
        tmp.write_bytes(data)
    return final


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write `text` to `path` atomically as UTF-8 with "\\n" line ends on every platform."""
    final = Path(path)
    with atomic_target(final) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
    return final
