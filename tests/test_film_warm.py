"""Worker warm-up (fdd_engine.film.warm) and how Dask films are cut into tasks."""

from __future__ import annotations

import importlib

import pytest

from fdd_engine.film.warm import WARM_SCENE, warm_up
from fdd_lang import compile_text

render_film_module = importlib.import_module("fdd_engine.film.render_film")


def test_warm_scene_compiles() -> None:
    result = compile_text(WARM_SCENE, "<warm-up>")
    assert result.ok, [d.message for d in result.diagnostics]


def test_warm_up_loads_the_jit_phong_kernel() -> None:
    kernels = importlib.import_module("fdd_engine.render.jit_kernels")
    warm_up()
    # compiled or loaded from the cache, both of them: the first film frame is not
    assert kernels.render_kernel.signatures
    assert kernels.render_kernel_serial.signatures


def test_a_dask_task_renders_on_one_numba_thread_and_restores_the_count() -> None:
    import numba

    seen: list[int] = []

    def render_one(scene, t):
        import numpy as np

        seen.append(numba.get_num_threads())
        return np.zeros((2, 3, 3), dtype=np.float32)

    before = numba.get_num_threads()
    results = render_film_module.render_jobs(None, [0.0, 1.0], render_one, ".png")
    assert seen == [1, 1]
    assert [(w, h) for w, h, _ in results] == [(3, 2), (3, 2)]
    assert numba.get_num_threads() == before


@pytest.mark.parametrize(("n", "workers"), [(1, 2), (7, 2), (100, 2), (100, 1), (1000, 4), (30, 16)])
def test_dask_chunks_keep_every_job_once_in_order(n: int, workers: int) -> None:
    jobs = [(i, 0.1 * i) for i in range(n)]
    chunks = render_film_module._chunks(jobs, workers)
    assert [j for c in chunks for j in c] == jobs
    assert all(1 <= len(c) <= render_film_module.DASK_CHUNK for c in chunks)
    # enough tasks that every worker gets several, unless there are fewer frames than that
    assert len(chunks) >= min(n, workers * render_film_module.DASK_TASKS_PER_WORKER)
