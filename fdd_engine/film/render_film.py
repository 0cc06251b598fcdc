"""Rendering a film: one job per frame, run in-process, by this process and a local process pool
together, or on a Dask cluster (a few consecutive frames per task).

Every way of running produces the same bytes: a job renders the frame and *encodes* it
(output.encode_frame, a pure function of the pixels) where it runs, and the parent writes the
returned bytes atomically under the frame's name. Workers therefore need no shared file system, and
the PNG compression is spread over the workers with the rendering.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import re
import sys
import uuid
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fdd_engine.film.allocator import keep_freed_memory
from fdd_engine.film.output import (
    atomic_write_bytes,
    encode_frame,
    frame_is_complete,
    frame_paths,
    remove_stale_temps,
)
from fdd_engine.film.progress import Progress
from fdd_engine.render.threads import render_threads, set_default_threads

__all__ = ["FilmError", "RenderOne", "default_workers", "render_film", "render_job", "render_jobs"]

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


def render_jobs(scene: Any, times: Sequence[float], render_one: RenderOne, ext: str) -> list[JobResult]:
    """Several frames, each rendered and encoded as by render_job: one Dask task for a few frames
    costs the scheduler, the client and the worker's event loop one round trip instead of several.
    The frames render on this thread alone (one renderer thread, restored afterwards): Dask runs one
    task per worker thread, so a renderer with a thread per core in each would oversubscribe the
    cores, as Dask's nanny already prevents for OpenMP, MKL and OpenBLAS. The nanny also fixes
    glibc's allocator thresholds, which makes every frame fault in fresh pages: keep_freed_memory
    lifts that for the task."""
    with render_threads(1), keep_freed_memory():
        return [render_job(scene, t, render_one, ext) for t in times]


#: A Dask task renders at most this many frames; fewer towards the film's end (_chunks).
DASK_CHUNK = 8
DASK_TASKS_PER_WORKER = 4


def _chunks(jobs: list[tuple[int, float]], workers: int) -> list[list[tuple[int, float]]]:
    """Consecutive jobs in tasks that shrink towards the end (guided self-scheduling): a task takes
    at most 1/(DASK_TASKS_PER_WORKER · workers) of the jobs still left, and at most DASK_CHUNK, so
    that the workers that finish first have single frames left to share while the last long task
    ends, rather than one waiting out another's task of DASK_CHUNK frames."""
    out: list[list[tuple[int, float]]] = []
    k, share = 0, max(1, workers) * DASK_TASKS_PER_WORKER
    while k < len(jobs):
        size = max(1, min(DASK_CHUNK, -(-(len(jobs) - k) // share)))
        out.append(jobs[k:k + size])
        k += size
    return out


# Per-process state of a pool worker, set once by the initializer so the scene is pickled once per
# worker rather than once per frame.
_WORKER: dict[str, Any] = {}


def _init_worker(scene: Any, render_one: RenderOne, ext: str) -> None:
    _one_thread_libraries()
    _WORKER.update(scene=scene, render_one=render_one, ext=ext)


def _pool_job(t: float) -> JobResult:
    return render_job(_WORKER["scene"], t, _WORKER["render_one"], _WORKER["ext"])


def _one_thread_libraries() -> None:
    """In a pool worker: the phong renderer on the worker's own thread alone (its siblings use the other
    cores; the C kernel starts and joins its threads within each render, so a fork inherits none) and
    no OpenEXR thread pool, whose threads stayed behind in the parent: a forked worker would wait for
    them forever (measured: an EXR frame encoded in a forked child after the parent had encoded one
    never finished)."""
    set_default_threads(1)
    if "OpenImageIO" in sys.modules:
        import OpenImageIO

        OpenImageIO.attribute("exr_threads", -1)


#: Thread pools of numerical libraries: one thread per worker process, as Dask's nanny does, or a
#: pool of N processes would run N x cores threads. (A forked worker has its libraries' settings from
#: the parent; _one_thread_libraries sets them.)
_SINGLE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "FDD_RENDER_THREADS")


#: Modules every pool worker needs, imported once in the forkserver so forked workers start warm.
_BASE_PRELOAD = ("numpy", "OpenImageIO", "fdd_engine.film.render_film")


def _preload_for(render_one: RenderOne) -> list[str]:
    """The forkserver's preload list: ours, render_one's module, and that module's WORKER_PRELOAD
    (modules its function imports lazily). A module that fails to import is skipped by the server."""
    func = getattr(render_one, "func", render_one)
    name = getattr(func, "__module__", None)
    mods = list(_BASE_PRELOAD)
    if name == "__main__":  # only then: a command's main module may import far more than it renders
        mods.insert(0, "__main__")
    elif name:
        mods.append(name)
        mods.extend(getattr(sys.modules.get(name), "WORKER_PRELOAD", ()))
    return list(dict.fromkeys(mods))


#: How pool workers start: "fork" on Linux, else "forkserver" where the platform has it, else "spawn".
START_METHOD = ("fork" if sys.platform.startswith("linux") else
                "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn")


def _start_method(ext: str) -> str:
    """START_METHOD, except for EXR films: a forked worker encoding EXR frames hung when the parent
    had used Mitsuba in-process (our test suite does), even with OpenEXR's thread pool off, so those
    workers start from a forkserver, which has loaded neither."""
    if ext == ".exr" and START_METHOD == "fork" and "forkserver" in multiprocessing.get_all_start_methods():
        return "forkserver"
    return START_METHOD


def _pool_context(render_one: RenderOne, method: str = START_METHOD) -> multiprocessing.context.BaseContext:
    """fork: a worker is a copy of this process made after its first frame, with every module imported
    and the renderer loaded, so it starts in milliseconds (under forkserver, measured on this 2-core
    machine with the earlier numba kernels, ~0.65 s a worker of imports and kernel loading, a sixth of
    a 100-frame 320x240 film). macOS cannot fork safely once system frameworks are loaded, and Windows has no
    fork: there, workers fork from a server that has imported the renderer (forkserver) or spawn."""
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":
        ctx.set_forkserver_preload(_preload_for(render_one))  # no effect once the server runs
    return ctx


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """While worker processes (and a forkserver, which starts with the first of them) start, ask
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


#: Jobs handed to each child process ahead of time, so that it never waits for the parent (which
#: renders too) to hand it the next one.
_AHEAD = 4


def _one_renderer_thread(render_one: RenderOne) -> contextlib.AbstractContextManager[None]:
    """While the parent renders beside its children, give its phong renders one thread (when
    render_one's module preloads the phong renderer), as the children have: otherwise it would run a
    thread per core next to them. The previous setting is restored."""
    if "fdd_engine.render.phong" not in _preload_for(render_one):
        return contextlib.nullcontext()
    return render_threads(1)


def _steal(futures: dict[Future[JobResult], tuple[int, float]]) -> tuple[int, float] | None:
    """Cancel a submitted job that no child has started and return its (index, time), or None."""
    for fut in list(futures):
        if fut.cancel():
            return futures.pop(fut)
    return None


def _run_pool(scene: Any, jobs: list[tuple[int, float]], render_one: RenderOne, ext: str, sink: _Sink,
              workers: int, method: str | None = None) -> None:
    """`workers` renderers: this process and workers - 1 pool processes. The parent renders the first
    frame before the children exist (under fork they inherit what it loaded), then beside them from
    the front of the queue; each child always has _AHEAD jobs, and at the end the parent takes back
    any a child has not started. The children are started here, on this thread, while no other
    thread of ours renders or encodes: a fork copies only the calling thread, and a lock that
    another thread held at that moment would stay locked in the child."""
    children = workers - 1
    queue = deque(jobs)
    futures: dict[Future[JobResult], tuple[int, float]] = {}
    with _one_renderer_thread(render_one):
        job = queue.popleft()
        sink(job[0], render_job(scene, job[1], render_one, ext))
        context = _pool_context(render_one, method or _start_method(ext))
        pool = ProcessPoolExecutor(max_workers=children, mp_context=context, initializer=_init_worker,
                                   initargs=(scene, render_one, ext))

        def top_up() -> None:
            while queue and len(futures) < children * _AHEAD:
                job = queue.pop()  # children from the back, the parent from the front
                futures[pool.submit(_pool_job, job[1])] = job

        try:
            with _single_threaded_children():  # the pool starts its processes inside submit()
                top_up()
            while queue or futures:
                done = [f for f in futures if f.done()]
                for fut in sorted(done, key=lambda f: futures[f][0]):
                    i, _ = futures.pop(fut)
                    sink(i, fut.result())  # re-raises a worker's exception here
                top_up()
                job = queue.popleft() if queue else (_steal(futures) if futures else None)
                if job is not None:
                    sink(job[0], render_job(scene, job[1], render_one, ext))
                elif futures:
                    wait(futures, return_when=FIRST_COMPLETED)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


#: A scheduler address: an optional protocol, then host:port (IPv6 hosts in brackets).
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):\d{1,5}$")


def check_scheduler_address(address: str) -> None:
    """FilmError unless `address` looks like a scheduler address (distributed would otherwise try to
    connect to anything for 30 s, then print a traceback from Client.__del__)."""
    if not _ADDRESS.match(address):
        raise FilmError(f"--scheduler '{address}' is not a scheduler address such as tcp://host:8786")


def _run_dask(address: str, scene: Any, jobs: list[tuple[int, float]], render_one: RenderOne, ext: str,
              sink: _Sink) -> None:
    check_scheduler_address(address)
    from distributed import Client, as_completed
    from distributed.scheduler import KilledWorker

    try:
        client = Client(address, timeout=DASK_CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise FilmError(f"cannot connect to the Dask scheduler at {address}: {exc}") from None
    try:
        if not client.scheduler_info().get("workers"):
            client.wait_for_workers(1, timeout=DASK_CONNECT_TIMEOUT)
        scene_ref = client.scatter(scene, broadcast=True, hash=False)
        token = uuid.uuid4().hex[:12]
        index: dict[str, list[int]] = {}
        futures = []
        for chunk in _chunks(jobs, len(client.scheduler_info().get("workers", {})) or 1):
            fut = client.submit(render_jobs, scene_ref, [t for _, t in chunk], render_one, ext,
                                key=f"fdd-frames-{token}-{chunk[0][0]}", pure=False)
            index[fut.key] = [i for i, _ in chunk]
            futures.append(fut)
        written = 0
        try:
            for fut in as_completed(futures, loop=client.loop):
                for i, result in zip(index[fut.key], fut.result(), strict=True):
                    sink(i, result)
                    written += 1
        except (KilledWorker, CancelledError, OSError) as exc:  # workers or the scheduler went away
            client.cancel(futures)
            why = ("a frame killed every worker that tried it" if isinstance(exc, KilledWorker)
                   else "the cluster lost its workers or its scheduler")
            raise FilmError(f"the Dask film stopped: {why} ({type(exc).__name__}: {exc}); {written} of "
                            f"{len(jobs)} frames were written and are kept: rerun with --resume") from None
        except BaseException:
            client.cancel(futures)
            raise
    except TimeoutError as exc:
        raise FilmError(f"the Dask scheduler at {address} has no workers: {exc}") from None
    finally:
        client.close()


def _keep(path: Path, size: tuple[int, int] | None) -> bool:
    """For --resume: keep a complete frame; say so when an existing frame is damaged."""
    if frame_is_complete(path, size):
        return True
    if path.exists():
        print(f"fddc: frame {path.name} is damaged or of another size; rendering it again", file=sys.stderr)
    return False


def render_film(scene: Any, times: Iterable[float], out: str | os.PathLike[str], render_one: RenderOne, *,
                workers: int | None = None, scheduler: str | None = None, resume: bool = False,
                progress: bool = True, size: tuple[int, int] | None = None) -> list[Path]:
    """Render frame i at times[i] to OUT's i-th file; returns every frame's path.

    workers: rendering processes, this one included (None = all cores; 1 = only this one).
    scheduler: a Dask scheduler address; the frames are sent there instead. resume: keep frames
    whose file exists and decodes completely (at `size` = (width, height) when given).
    progress: a bar on stderr when it is a terminal.
    """
    ts = [float(t) for t in np.asarray(list(times), dtype=np.float64).ravel()]
    paths = frame_paths(out, len(ts), create=True)
    if len(set(paths)) != len(paths):
        raise FilmError(f"'{out}' gives several frames the same file name")
    ext = paths[0].suffix.lower()
    remove_stale_temps(paths)
    jobs = [(i, t) for i, t in enumerate(ts) if not (resume and _keep(paths[i], size))]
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
