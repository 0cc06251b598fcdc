"""Reading scene sources safely, and keeping includes and pictures inside the project.

Scene files come from other people, so nothing a scene names may make FDD read outside the
project, block, or run out of memory (docs/robustness.md):

- `read_source` opens without blocking (a FIFO would wait for a writer forever), refuses anything
  that is not a regular file (directories, devices such as /dev/zero, FIFOs, sockets) and files
  above `MAX_SOURCE_BYTES`, reads at most that many bytes, drops a UTF-8 byte order mark and
  reports undecodable bytes by line and column. Its errors never quote the file's contents.
- `Project` is the set of folders a scene may reach: the folder of the file being compiled and
  everything below it, plus the roots a user allows (`--allow-root DIR`, or `allow_roots=` from the
  language server). An include or a picture is resolved (symbolic links too) and must land inside
  one of them; `..` may walk around inside the project but not out of it.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["MAX_INCLUDE_DEPTH", "MAX_PICTURE_BYTES", "MAX_SOURCE_BYTES", "Project", "SourceError",
           "check_regular",
           "read_source"]

#: Largest scene or include file read (8 MiB: the thesis's scenes are a few kilobytes, and this
#: bounds the front end's memory and time on hostile input).
MAX_SOURCE_BYTES = 8 * 1024 * 1024
#: Largest picture file a scene may name (256 MiB).
MAX_PICTURE_BYTES = 256 * 1024 * 1024
#: Deepest chain of includes (a.fdd includes b.fdd includes ...).
MAX_INCLUDE_DEPTH = 128

_BOM = b"\xef\xbb\xbf"


class SourceError(OSError):
    """A source or picture FDD will not read. `reason` never holds any of the file's bytes.

    An OSError, so callers that turn I/O problems into exit status 2 (or E401) keep doing so;
    `line`/`column` (1-based) locate an undecodable byte."""

    def __init__(self, path: str, reason: str, *, line: int | None = None, column: int | None = None,
                 refused: bool = False) -> None:
        super().__init__(errno.EINVAL, reason)
        self.path = path
        self.reason = reason
        self.line = line
        self.column = column
        #: True when the project rule refused the file (outside every root, not a regular file,
        #: too large), as opposed to a file that is simply missing or unreadable
        self.refused = refused

    def __str__(self) -> str:
        where = f"{self.path}:{self.line}:{self.column}" if self.line is not None else self.path
        return f"{where}: {self.reason}"


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_regular(path: str, limit: int, what: str = "file") -> os.stat_result:
    """stat `path` (following links) and refuse what is not a regular file of at most `limit` bytes."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise SourceError(path, "no such file") from None
    except (OSError, ValueError) as exc:  # ValueError: an embedded NUL
        raise SourceError(path, getattr(exc, "strerror", None) or "cannot be read") from None
    if not stat.S_ISREG(st.st_mode):
        raise SourceError(path, f"is {_kind(st.st_mode)}, not a {what}", refused=True)
    if st.st_size > limit:
        raise SourceError(path, f"is {_mib(st.st_size)}, larger than the {_mib(limit)} limit for a {what}",
                          refused=True)
    return st


def _mib(n: int) -> str:
    return f"{n / (1024 * 1024):.1f} MiB" if n >= 1024 * 1024 else f"{n} bytes"


def read_source(path: str | os.PathLike[str], *, limit: int = MAX_SOURCE_BYTES) -> str:
    """The text of the scene file `path`, decoded as UTF-8 (a leading BOM dropped).

    Raises SourceError (an OSError) for a missing file, a non-regular file, a file above `limit`
    bytes, or bytes that are not UTF-8 (with the line and column of the first bad byte)."""
    p = os.fspath(path)
    check_regular(p, limit, "scene file")
    try:
        # O_NONBLOCK: if the file was swapped for a FIFO after the stat, open must not wait for a writer
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise SourceError(p, exc.strerror or "cannot be read") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise SourceError(p, f"is {_kind(st.st_mode)}, not a scene file", refused=True)
        chunks: list[bytes] = []
        got = 0
        while got <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - got))
            if not chunk:
                break
            chunks.append(chunk)
            got += len(chunk)
    except OSError as exc:
        if isinstance(exc, SourceError):
            raise
        raise SourceError(p, exc.strerror or "cannot be read") from None
    finally:
        os.close(fd)
    if got > limit:
        raise SourceError(p, f"is larger than the {_mib(limit)} limit for a scene file", refused=True)
    return decode_source(b"".join(chunks), p)


def decode_source(data: bytes, path: str = "<text>") -> str:
    """UTF-8 text of `data` without a leading BOM; SourceError at the line:column of a bad byte."""
    if data.startswith(_BOM):
        data = data[len(_BOM):]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line_start = data.rfind(b"\n", 0, exc.start) + 1
        line = data.count(b"\n", 0, exc.start) + 1
        column = len(data[line_start:exc.start].decode("utf-8", errors="replace")) + 1
        raise SourceError(path, f"not UTF-8 text (byte 0x{data[exc.start]:02x}: {exc.reason})",
                          line=line, column=column) from None


def _inside(path: str, root: str) -> bool:
    return path == root or path.startswith(root.rstrip(os.sep) + os.sep)


@dataclass(frozen=True)
class Project:
    """The folders a scene's includes and pictures must stay in (absolute, symbolic links resolved)."""

    roots: tuple[str, ...]

    @classmethod
    def around(cls, main_dir: str | os.PathLike[str], allow_roots: Iterable[str | os.PathLike[str]] = ()
               ) -> Project:
        """The project of a scene whose file is in `main_dir`, plus the allowed `allow_roots`."""
        roots = [os.path.realpath(os.fspath(main_dir))]
        roots.extend(os.path.realpath(os.fspath(r)) for r in allow_roots)
        return cls(tuple(dict.fromkeys(roots)))

    def contain(self, path: str, what: str = "include") -> str:
        """`path` (absolute) with links resolved, when it lies inside a root; else SourceError."""
        real = os.path.realpath(path)
        if any(_inside(real, r) for r in self.roots):
            return real
        folders = " or ".join(self.roots)
        raise SourceError(path, f"is outside the project (the {what} must be inside {folders}; "
                                "allow another folder with --allow-root DIR)", refused=True)

    def read(self, path: str) -> str:
        """The text of the include file `path`: contained, regular, bounded, UTF-8."""
        return read_source(self.contain(path, "include"))

    def picture(self, path: str) -> str:
        """Check the picture file `path` (absolute): contained and, where it exists, a regular file no
        larger than MAX_PICTURE_BYTES. A missing picture is left to the checks (E403)."""
        real = self.contain(path, "picture")
        if os.path.lexists(real):
            check_regular(real, MAX_PICTURE_BYTES, "picture")
        return real
