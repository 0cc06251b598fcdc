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
    pytest.importorskip("numba")
    kernels = importlib.import_module("fdd_engine.render.jit_kernels")
    warm_up()
    assert kernels.render_kernel.signatures  # compiled or loaded from the cache: the first film frame is not


@pytest.mark.parametrize(("n", "workers"), [(1, 2), (7, 2), (100, 2), (100, 1), (1000, 4), (30, 16)])
def test_dask_chunks_keep_every_job_once_in_order(n: int, workers: int) -> None:
    jobs = [(i, 0.1 * i) for i in range(n)]
    chunks = render_film_module._chunks(jobs, workers)
    assert [j for c in chunks for j in c] == jobs
    assert all(1 <= len(c) <= render_film_module.DASK_CHUNK for c in chunks)
    # enough tasks that every worker gets several, unless there are fewer frames than that
    assert len(chunks) >= min(n, workers * render_film_module.DASK_TASKS_PER_WORKER)
