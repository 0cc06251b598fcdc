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


def test_warm_up_renders_with_the_c_kernel_on_one_thread(monkeypatch: pytest.MonkeyPatch) -> None:
    from fdd_engine.render import phong, threads

    seen: list[int] = []
    render = phong.ext.render
    monkeypatch.setattr(phong.ext, "render", lambda *a: (seen.append(a[-1]), render(*a))[1])
    with threads.render_threads(3):
        warm_up()
        assert threads.threads() == 3  # the setting is restored
    assert seen == [1]  # the kernel ran, on the thread count a film task uses


def test_a_dask_task_renders_on_one_renderer_thread_and_restores_the_count() -> None:
    from fdd_engine.render import threads

    seen: list[int] = []

    def render_one(scene, t):
        import numpy as np

        seen.append(threads.threads())
        return np.zeros((2, 3, 3), dtype=np.float32)

    before = threads.threads()
    results = render_film_module.render_jobs(None, [0.0, 1.0], render_one, ".png")
    assert seen == [1, 1]
    assert [(w, h) for w, h, _ in results] == [(3, 2), (3, 2)]
    assert threads.threads() == before


@pytest.mark.parametrize(("n", "workers"), [(1, 2), (7, 2), (100, 2), (100, 1), (1000, 4), (30, 16)])
def test_dask_chunks_keep_every_job_once_in_order(n: int, workers: int) -> None:
    jobs = [(i, 0.1 * i) for i in range(n)]
    chunks = render_film_module._chunks(jobs, workers)
    assert [j for c in chunks for j in c] == jobs
    assert all(1 <= len(c) <= render_film_module.DASK_CHUNK for c in chunks)
    # enough tasks that every worker gets several, unless there are fewer frames than that
    assert len(chunks) >= min(n, workers * render_film_module.DASK_TASKS_PER_WORKER)
    # shrinking towards the end, to single frames, so that the workers finish together
    sizes = [len(c) for c in chunks]
    assert sizes == sorted(sizes, reverse=True) and sizes[-1] == 1
