"""keep_freed_memory (film/allocator.py): under Dask's fixed glibc thresholds a freed large block is
unmapped and the next one faults in fresh pages; within the context it is reused, and afterwards the
worker's settings are back. Measured as page faults in a child started with Dask's variable."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

PROBE = """
import resource
import numpy as np
from fdd_engine.film.allocator import keep_freed_memory

def faults(n=40):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(n):
        np.ones(1 << 18)  # 2 MiB, freed at once
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before

outside = faults()
with keep_freed_memory():
    inside = faults()
after = faults()
print(outside, inside, after)
"""

glibc_only = pytest.mark.skipif(not hasattr(os, "confstr") or "CS_GNU_LIBC_VERSION" not in os.confstr_names,
                                reason="glibc's mallopt")


def _faults(env_extra: dict[str, str]) -> tuple[int, int, int]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    outside, inside, after = (int(x) for x in out.stdout.split())
    return outside, inside, after


@glibc_only
def test_a_task_reuses_freed_memory_where_dask_fixed_the_thresholds_and_restores_them() -> None:
    outside, inside, after = _faults({"MALLOC_TRIM_THRESHOLD_": "65536"})
    pages = 40 * (2 << 20) // 4096
    assert outside > pages // 2, (outside, inside, after)  # every block faulted in afresh
    assert inside < outside // 10, (outside, inside, after)  # reused within the task
    assert after > pages // 2, (outside, inside, after)  # Dask's setting back afterwards


@glibc_only
def test_without_the_variable_the_allocator_is_left_alone() -> None:
    outside, inside, after = _faults({})
    assert max(outside, inside, after) < 40 * (2 << 20) // 4096 // 10
