"""How many threads this thread's render kernels use (Numba's setting is per thread)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["numba_threads"]


@contextlib.contextmanager
def numba_threads(n: int) -> Iterator[None]:
    """This thread's Numba kernels use n threads inside the block, and what they used before
    afterwards. With one, render_phong runs the serial kernel, which never enters OpenMP (what a
    forked film worker needs)."""
    import numba

    previous = numba.get_num_threads()
    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        numba.set_num_threads(previous)
