"""Atomic file writes: readers (a film player, a test, a resumed render) never see half a file.

The data goes to a hidden temporary file in the target's own folder, is fsync'd, and is renamed over
the target with os.replace, which is atomic on one file system. A crash, a kill or a full disk
mid-write leaves at worst a stray `.NAME.*.tmp.EXT` file (see `temp_prefix`), never a partial file
under the final name. Every writer in FDD (images, frames, films, IR, Mitsuba scenes and resources,
arrays) goes through here.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_target", "rewrite_text", "temp_prefix", "write_bytes", "write_text", "writer_alive"]

#: Mode of a new file; an existing file keeps its own (mkstemp alone would give 0o600).
NEW_FILE_MODE = 0o644


def temp_prefix(path: str | os.PathLike[str]) -> str:
    """The name prefix of `path`'s temporaries, so a later run can find a crashed run's strays. The
    writer's process id follows (`.x.png.p1234.abc.tmp.png`), so a run removes only the strays of
    processes that are gone, never the temporary another render is writing right now."""
    return f".{Path(path).name}."


def writer_alive(temp_name: str, prefix: str) -> bool:
    """Whether the process that named the temporary `temp_name` (after `prefix`) still runs here."""
    rest = temp_name[len(prefix):]
    digits = rest[1:rest.find(".")] if rest.startswith("p") and "." in rest else ""
    if not digits.isdigit():
        return False  # a name from before process ids were in it: a stray
    pid = int(digits)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's live process
    except OSError:
        return False
    return True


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
    fd, name = tempfile.mkstemp(dir=folder, prefix=f"{temp_prefix(final)}p{os.getpid()}.",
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


def rewrite_text(path: str | os.PathLike[str], text: str) -> Path:
    """Replace the contents of the existing file `path` with `text` (UTF-8) and keep it the same
    file, as an editor would (`fddc fmt`): written through a symbolic link to its target, mode and
    owner kept, hard links kept. A read-only file is refused (PermissionError), not rewritten.

    The rename of `atomic_target` would make a new inode, splitting hard links and (for anyone but
    root) giving the file our owner; so a file with several links, or someone else's, is rewritten
    in place (truncated and written; not atomic, but it stays the file its links name). Returns the
    target's path."""
    real = Path(os.path.realpath(path))
    st = os.stat(real)
    if not st.st_mode & 0o222 or not os.access(real, os.W_OK):
        raise PermissionError(errno.EACCES, "the file is read-only (not rewritten)")
    data = text.encode("utf-8")
    euid = os.geteuid() if hasattr(os, "geteuid") else st.st_uid
    if st.st_nlink > 1 or (st.st_uid != euid and euid != 0):
        fd = os.open(real, os.O_WRONLY)
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.ftruncate(fd, len(data))
            os.fsync(fd)
        finally:
            os.close(fd)
        return real
    with atomic_target(real) as tmp:
        tmp.write_bytes(data)
    if hasattr(os, "chown") and (st.st_uid, st.st_gid) != (os.stat(real).st_uid, os.stat(real).st_gid):
        with contextlib.suppress(OSError):  # root keeps another user's file theirs
            os.chown(real, st.st_uid, st.st_gid)
    return real
