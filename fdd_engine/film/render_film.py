"""Rendering a film: one job per frame, run in-process, on a local process pool, or on a Dask cluster.

Every way of running produces the same bytes: a job renders the frame and *encodes* it
(output.encode_frame, a pure function of the pixels) where it runs, and the parent writes the
returned bytes atomically under the frame's name. Workers therefore need no shared file system, and
the PNG compression is spread over the workers with the rendering.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
import uuid
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_EXCEPTION, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fdd_engine.film.output import (
    atomic_write_bytes,
    encode_frame,
    frame_is_complete,
    frame_paths,
    remove_stale_temps,
)
from fdd_engine.film.progress import Progress

__all__ = ["FilmError", "RenderOne", "default_workers", "render_film", "render_job"]

RenderOne = Callable[[Any, float], NDArray[np.floating]]
#: (width, height, encoded file bytes) of one frame.
JobResult = tuple[int, int, bytes]

#: Seconds to wait for a Dask scheduler to answer before giving up.
DASK_CONNECT_TIMEOUT = 15.0


class FilmError(RuntimeError):
    """The film cannot be rendered as asked (unreachable scheduler, frames of different sizes)."""


def default_workers() -> int:
    """All cores, as the film renderer's default parallelism."""
    return max(1, os.cpu_count() or 1)


def render_job(scene: Any, t: float, render_one: RenderOne, ext: str) -> JobResult:
    """One frame, rendered and encoded: what every kind of worker runs."""
    pixels = np.asarray(render_one(scene, float(t)))
    data = encode_frame(pixels, ext)
    return int(pixels.shape[1]), int(pixels.shape[0]), data


# Per-process state of a pool worker, set once by the initializer so the scene is pickled once per
# worker rather than once per frame.
_WORKER: dict[str, Any] = {}


def _init_worker(scene: Any, render_one: RenderOne, ext: str) -> None:
    _WORKER.update(scene=scene, render_one=render_one, ext=ext)


def _pool_job(t: float) -> JobResult:
    return render_job(_WORKER["scene"], t, _WORKER["render_one"], _WORKER["ext"])


#: Thread pools of numerical libraries: one thread per worker process, as Dask's nanny does, or a
#: pool of N processes would run N x cores threads.
_SINGLE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


#: Modules every pool worker needs, imported once in the forkserver so forked workers start warm.
_BASE_PRELOAD = ("numpy", "OpenImageIO", "fdd_engine.film.render_film")


def _preload_for(render_one: RenderOne) -> list[str]:
    """The forkserver's preload list: ours, render_one's module, and that module's WORKER_PRELOAD
    (modules its function imports lazily). A module that fails to import is skipped by the server."""
    func = getattr(render_one, "func", render_one)
    name = getattr(func, "__module__", None)
    mods = ["__main__", *_BASE_PRELOAD]
    if name and name != "__main__":
        mods.append(name)
        mods.extend(getattr(sys.modules.get(name), "WORKER_PRELOAD", ()))
    return list(dict.fromkeys(mods))


def _pool_context(render_one: RenderOne) -> multiprocessing.context.BaseContext:
    """forkserver where the platform has it: workers fork from a clean server process (no inherited
    threads or locks, unlike plain fork) that has imported numpy, OpenImageIO and the renderer once,
    so workers do not each re-import them as under spawn (measured once, on a busy 2-core machine:
    2.9 s instead of 4.4 s to start two workers and render a frame in each). Elsewhere spawn."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(_preload_for(render_one))  # no effect once the server runs
    return ctx


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """While worker processes (and the forkserver, which starts with the first of them) start, ask
    their numerical libraries for one thread each unless the user set these variables; the parent's
    environment is restored afterwards."""
    added = [k for k in _SINGLE_THREAD_ENV if k not in os.environ]
    for k in added:
        os.environ[k] = "1"
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


class _Sink:
    """Writes finished frames and checks that they all have one size."""

    def __init__(self, paths: Sequence[Path], size: tuple[int, int] | None, bar: Progress) -> None:
        self.paths = paths
        self.size = size
        self.bar = bar

    def __call__(self, index: int, result: JobResult) -> None:
        w, h, data = result
        if self.size is None:
            self.size = (w, h)
        elif (w, h) != self.size:
            raise FilmError(f"frame {index} is {w}x{h}, but the film is {self.size[0]}x{self.size[1]}")
        atomic_write_bytes(self.paths[index], data)
        self.bar.update()


def _run_serial(scene: Any, jobs: list[tuple[int, float]], render_one: RenderOne, ext: str,
                sink: _Sink) -> None:
    for i, t in jobs:
        sink(i, render_job(scene, t, render_one, ext))


def _run_pool(scene: Any, jobs: list[tuple[int, float]], render_one: RenderOne, ext: str, sink: _Sink,
              workers: int) -> None:
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context(render_one),
                               initializer=_init_worker, initargs=(scene, render_one, ext))
    try:
        with _single_threaded_children():  # the pool starts its processes inside submit()
            futures: dict[Future[JobResult], int] = {pool.submit(_pool_job, t): i for i, t in jobs}
        pending: set[Future[JobResult]] = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_EXCEPTION)
            for fut in sorted(done, key=lambda f: futures[f]):
                sink(futures[fut], fut.result())  # re-raises a worker's exception here
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_dask(address: str, scene: Any, jobs: list[tuple[int, float]], render_one: RenderOne, ext: str,
              sink: _Sink) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise FilmError("--scheduler needs Dask: pip install 'dask[distributed]'") from None
    try:
        client = Client(address, timeout=DASK_CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise FilmError(f"cannot connect to the Dask scheduler at {address}: {exc}") from None
    try:
        if not client.scheduler_info().get("workers"):
            client.wait_for_workers(1, timeout=DASK_CONNECT_TIMEOUT)
        scene_ref = client.scatter(scene, broadcast=True, hash=False)
        token = uuid.uuid4().hex[:12]
        index: dict[str, int] = {}
        futures = []
        for i, t in jobs:
            fut = client.submit(render_job, scene_ref, t, render_one, ext, key=f"fdd-frame-{token}-{i}",
                                pure=False)
            index[fut.key] = i
            futures.append(fut)
        try:
            for fut in as_completed(futures, loop=client.loop):
                sink(index[fut.key], fut.result())
        except BaseException:
            client.cancel(futures)
            raise
    except TimeoutError as exc:
        raise FilmError(f"the Dask scheduler at {address} has no workers: {exc}") from None
    finally:
        client.close()


def render_film(scene: Any, times: Iterable[float], out: str | os.PathLike[str], render_one: RenderOne, *,
                workers: int | None = None, scheduler: str | None = None, resume: bool = False,
                progress: bool = True, size: tuple[int, int] | None = None) -> list[Path]:
    """Render frame i at times[i] to OUT's i-th file; returns every frame's path.

    workers: processes (None = all cores; 1 = in this process). scheduler: a Dask scheduler address;
    the frames are sent there instead. resume: keep frames whose file exists and decodes completely
    (at `size` = (width, height) when given). progress: a bar on stderr when it is a terminal.
    """
    ts = [float(t) for t in np.asarray(list(times), dtype=np.float64).ravel()]
    paths = frame_paths(out, len(ts), create=True)
    if len(set(paths)) != len(paths):
        raise FilmError(f"'{out}' gives several frames the same file name")
    ext = paths[0].suffix.lower()
    remove_stale_temps(paths)
    jobs = [(i, t) for i, t in enumerate(ts) if not (resume and frame_is_complete(paths[i], size))]
    if workers is None:
        workers = default_workers()
    if workers < 1:
        raise FilmError(f"--workers must be at least 1, got {workers}")
    bar = Progress(len(jobs), enabled=None if progress else False, skipped=len(ts) - len(jobs))
    if not jobs:
        return paths
    sink = _Sink(paths, size, bar)
    with bar:
        if scheduler:
            _run_dask(scheduler, scene, jobs, render_one, ext, sink)
        elif min(workers, len(jobs)) == 1:
            _run_serial(scene, jobs, render_one, ext, sink)
        else:
            _run_pool(scene, jobs, render_one, ext, sink, min(workers, len(jobs)))
    return paths
