"""The C allocator of a Dask worker during a film task (docs/film.md, "Parallel speed").

Dask's nanny starts its workers with `MALLOC_TRIM_THRESHOLD_=65536` (distributed.yaml,
`nanny.pre-spawn-environ`), so that glibc hands freed memory back to the system at once. Setting a
threshold also freezes glibc's mmap threshold at 128 KiB, which it otherwise raises to the size of
the largest block freed. Every frame then maps its image, its 8-bit copy and the encoder's buffers
afresh and takes a page fault for each page: ~400 faults a frame at 320×240, 12 % of its time here.

`keep_freed_memory` lets glibc keep and reuse freed memory for the length of one task (a few
frames), then puts the worker's own settings back and trims, so the worker holds nothing more
between tasks than Dask meant it to. Anywhere else (no such variable: glibc's thresholds are
dynamic; not glibc: no mallopt) it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
from collections.abc import Iterator

__all__ = ["keep_freed_memory"]

#: mallopt parameters (glibc's malloc.h)
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: glibc's default mmap threshold (which a fixed trim threshold leaves in force) and trim threshold
DEFAULT_MMAP_THRESHOLD = 128 * 1024
DEFAULT_TRIM_THRESHOLD = 128 * 1024
#: during a task: blocks below this come from the heap and are reused ...
TASK_MMAP_THRESHOLD = 64 * 1024 * 1024
#: ... and the heap is not shrunk while less than this is free at its top
TASK_TRIM_THRESHOLD = 256 * 1024 * 1024


@functools.cache
def _glibc() -> ctypes.CDLL | None:
    """The C library where it is glibc (looked up once a process, not once a task)."""
    try:
        os.confstr("CS_GNU_LIBC_VERSION")
    except (ValueError, OSError):  # not glibc
        return None
    return ctypes.CDLL(None)


def _setting(name: str, default: int) -> int:
    value = os.environ.get(name, "")
    return int(value) if value.strip().isdigit() else default


@contextlib.contextmanager
def keep_freed_memory() -> Iterator[None]:
    """Within: freed memory stays with the process for reuse, where MALLOC_TRIM_THRESHOLD_ had fixed
    glibc's thresholds; afterwards: those settings again, and the free memory trimmed."""
    libc = _glibc() if "MALLOC_TRIM_THRESHOLD_" in os.environ else None
    if libc is None:
        yield
        return
    libc.mallopt(M_MMAP_THRESHOLD, TASK_MMAP_THRESHOLD)
    libc.mallopt(M_TRIM_THRESHOLD, TASK_TRIM_THRESHOLD)
    try:
        yield
    finally:
        libc.mallopt(M_TRIM_THRESHOLD, _setting("MALLOC_TRIM_THRESHOLD_", DEFAULT_TRIM_THRESHOLD))
        libc.mallopt(M_MMAP_THRESHOLD, _setting("MALLOC_MMAP_THRESHOLD_", DEFAULT_MMAP_THRESHOLD))
        libc.malloc_trim(0)
