"""How many threads this thread's renders use: the C kernel starts that many (the calling one
included) for one image and joins them before it returns, so no thread outlives a render and a
forked film worker inherits none. The setting is per thread; the default is the CPUs this process
may run on, or FDD_RENDER_THREADS where set (benchmarks' one-thread baselines)."""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Iterator

__all__ = ["render_threads", "set_default_threads", "threads"]

_local = threading.local()
_default: list[int] = []


def _cpus() -> int:
    env = os.environ.get("FDD_RENDER_THREADS", "")
    if env.strip():
        return max(1, int(env))
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def threads() -> int:
    """The thread count of this thread's next render."""
    n = getattr(_local, "n", None)
    if n is not None:
        return int(n)
    if not _default:
        _default.append(_cpus())
    return _default[0]


def set_default_threads(n: int) -> None:
    """Every thread of this process that has no setting of its own renders on n threads (a pool
    worker: one, as its siblings use the other cores)."""
    _default[:] = [max(1, int(n))]


@contextlib.contextmanager
def render_threads(n: int) -> Iterator[None]:
    """This thread's renders use n threads inside the block, and what they used before afterwards."""
    previous = getattr(_local, "n", None)
    _local.n = max(1, int(n))
    try:
        yield
    finally:
        _local.n = previous
