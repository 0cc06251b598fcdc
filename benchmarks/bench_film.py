"""Film benchmarks: Table B.4 (run-length pictures vs delta frames) and parallel rendering speed.

Run: .venv/bin/python -m benchmarks.bench_film [--quick] [--table-only | --speed-only]

Part 1 renders three films made like the thesis's (B.3.2): A) a rotating wireframe cylinder,
100 frames at 216x146; B) a rotating texture-mapped sphere, 10 frames at 214x144; C) a mostly
static scene in which one ball moves, 10 frames at 210x141. They are rendered with the engine's
renderers (fdd_engine.render) when the scene compiler and renderers are importable, else drawn with
numpy stand-ins (fdd_engine.film.synthetic) — the output says which. Each film is stored with the
runlength and the delta method of fdd_engine.film.store and the rows i–x of Table B.4 are
measured on the files. Sizes are in KB = 1000 bytes; an "adjustment" is a changed pixel.

Part 2 renders 100 frames at 320x240 (phong, the thesis demo scene) with workers=1, workers=2 and a
2-worker local Dask cluster on loopback, checks that all give the same bytes, and prints the
speed-ups (targets: >= 1.8x for 2 processes, >= 1.6x for Dask). Beside them it times two bare
forked processes sharing out the frames by a counter (no pool, no files): the most two processes get
out of this machine's two vCPUs, which are shared with other tenants and do not always give 2x.
Cluster start-up is timed apart; every Dask run gets a fresh cluster, once with plain workers and
once with workers started with `--preload fdd_engine.film.warm` (which load the renderer before
taking tasks). Each way runs --repeat times (default 5), the ways taking turns, and the median is
reported: this machine's timings vary by 10-20 %.
--quick renders 20 frames at spp 1 instead of 100 at --spp (default 16: with the C phong kernel
a frame at spp 4 takes ~25 ms of CPU, so worker start-up, not rendering, would dominate). The serial
baseline runs with one renderer thread (FDD_RENDER_THREADS=1; the phong kernel is itself
row-parallel) unless --renderer-threads; pool and Dask workers always get one thread each.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fdd_engine.film import render_film, write_film
from fdd_engine.film.output import encode_frame
from fdd_engine.film.store import count_adjustments, encode_delta
from fdd_engine.film.synthetic import rotating_bars, static_with_ball, textured_disc
from fdd_engine.render.image import file_data

ROOT = Path(__file__).resolve().parent.parent

SCENE_A = """scene { duration 10 size 216 146 shading wireframe cyclic true }
key mid at (0, 0, 1)
cylinder drum radius 1 height 2 { track { at 0 .. 10: p (0, 0, 0) d wheel((0, 0, 1), 0.1) } }
camera cam distance 2 magnification 2 { track { at 0: p (-6, 0, 3) l mid target } }
"""
SCENE_B = """scene { duration 10 size 214 144 shading phong ambient (0.2, 0.2, 0.2) cyclic true }
light sun at (-4, 2, 6)
sphere globe radius 1 {
  track { at 0 .. 10: p (0, 0, 0) d wheel((0, 0, 1), 0.05) }
  surface { at 0: texture chessboard scale 2 }
}
camera cam distance 2 magnification 3 { track { at 0: p (-5, 0, 1) l globe target } }
"""
SCENE_C = """scene { duration 10 size 210 141 shading phong ambient (0.2, 0.2, 0.2) }
light sun at (-4, 2, 6)
plane floor size 8 8 { surface { at 0: texture waves scale 1 } }
cylinder post radius 0.3 height 2 at (1, -1.5, 0) { surface { at 0: texture rainbow } }
sphere still radius 0.6 at (1.5, 1.5, 0.6) { surface { at 0: texture chessboard scale 6 } }
sphere ball radius 0.5 {
  track { at 0: p (0, -2, 0.5)  at 10: p (0, 2, 0.5) }
  surface { at 0: color diffuse (0.9, 0.2, 0.1) }
}
camera cam distance 2 magnification 1 { track { at 0: p (-6, 0, 3) l floor target } }
"""


@dataclass
class FilmSpec:
    label: str
    text: str
    frames: int
    synthetic: Callable[..., np.ndarray]


FILMS = [FilmSpec("A", SCENE_A, 100, rotating_bars), FilmSpec("B", SCENE_B, 10, textured_disc),
         FilmSpec("C", SCENE_C, 10, static_with_ball)]


def _engine_renderer(text: str) -> tuple[Any, Callable[[Any, float], np.ndarray], tuple[int, int]] | None:
    """(scene, render_one, size) with the real compiler and renderers, or None when the scene fails."""
    from fdd_engine.film import scene_renderer
    from fdd_lang import compile_text

    result = compile_text(text, "bench.fdd")
    if not result.ok:
        print(f"  (scene does not compile: {[d.message for d in result.diagnostics]})", file=sys.stderr)
        return None
    s = result.scene.settings
    render_one = scene_renderer(shading=s.shading, width=s.width, height=s.height)
    return result.scene, render_one, (s.width, s.height)


def film_frames(spec: FilmSpec) -> tuple[list[np.ndarray], str]:
    from fdd_engine.time import frame_times

    times = frame_times(0.0, 10.0, spec.frames, True)
    found = _engine_renderer(spec.text)
    if found is not None:
        scene, render_one, _size = found
        source = "engine renderer"
    else:
        scene, render_one, source = None, spec.synthetic, "numpy stand-in (fdd_engine.film.synthetic)"
    return [file_data(render_one(scene, float(t)), ".png") for t in times], source


#: Bytes of a plain adjustment's pixel index (the thesis stored it in one INTEGER; 4 bytes lift its
#: small-film limit), followed by the pixel's colour bytes.
PLAIN_INDEX_BYTES = 4


@dataclass
class Row:
    rle_kb: float
    delta_kb: float
    first_adj: int
    avg_adj: float
    r: float  # run-length KB per frame
    a: float  # delta: fixed part (KB)
    b: float  # delta: KB per frame
    break_even: int | None
    b1_kb: float  # delta with the first frame as adjustments (the thesis's file), for (B.1)
    plain_a: float  # plain adjustments (index + colour, no run-length): fixed part (KB)
    plain_b: float  # ... KB per frame


def measure(frames: list[np.ndarray], tmp: Path, label: str) -> Row:
    n = len(frames)
    rle = write_film(tmp / f"{label}_rle.fddfilm", frames, range(n), "runlength")
    delta = write_film(tmp / f"{label}_delta.fddfilm", frames, range(n), "delta")
    adj = [count_adjustments(p, c) for p, c in zip(frames, frames[1:], strict=False)]
    overhead_rle = rle.file_size - sum(rle.record_sizes)
    overhead_delta = delta.file_size - sum(delta.record_sizes)
    r = rle.file_size / n / 1000
    b = float(np.mean(delta.record_sizes[1:])) / 1000 if n > 1 else 0.0
    a = (delta.record_sizes[0] + overhead_delta) / 1000 - b
    a_rle = overhead_rle / 1000
    break_even = None
    if r > b:  # a + b n <= r n (+ the run-length file's own small overhead)
        break_even = max(1, math.ceil((a - a_rle) / (r - b)))
    first_as_adjustments = len(encode_delta(np.zeros_like(frames[0]), frames[0]))
    b1 = (delta.file_size - delta.record_sizes[0] + first_as_adjustments) / 1000
    first_adj = count_adjustments(None, frames[0])
    avg_adj = float(np.mean(adj)) if adj else 0.0
    per_adj = PLAIN_INDEX_BYTES + frames[0].shape[2]
    plain_b = avg_adj * per_adj / 1000
    plain_a = first_adj * per_adj / 1000 - plain_b
    return Row(rle.file_size / 1000, delta.file_size / 1000, first_adj, avg_adj, r, a, b, break_even, b1,
               plain_a, plain_b)


def print_table(rows: dict[str, Row], specs: list[FilmSpec], sizes: dict[str, tuple[int, int]]) -> None:
    labels = [s.label for s in specs]
    n_of = {id(rows[s.label]): s.frames for s in specs}
    head = "       " + "".join(f"{f'{s.label}) n={s.frames} @ {sizes[s.label][0]}x{sizes[s.label][1]}':>26}"
                             for s in specs)
    print(head)

    def line(key: str, fmt: Callable[[Row], str], what: str) -> None:
        print(f"{key:>5}) " + "".join(f"{fmt(rows[k]):>26}" for k in labels) + f"   {what}")

    line("i", lambda r: f"{r.rle_kb:.1f}", "file size, run-length pictures (KB)")
    line("ii", lambda r: f"{r.delta_kb:.1f}", "file size, delta frames (KB)")
    line("iii", lambda r: f"{r.first_adj}", "adjustments of the first frame (vs a blank frame)")
    line("iv", lambda r: f"~ {r.avg_adj:.0f}", "average adjustments of the following frames")
    line("v", lambda r: f"~ {r.r:.2f}n", "run-length complexity (KB)")
    line("vi", lambda r: f"~ {r.a:.2f} + {r.b:.2f}n", "delta complexity (KB)")
    line("vii", lambda r: f"~ {1000 * r.r:.0f}", "estimated run-length file, 1000 frames (KB)")
    line("viii", lambda r: f"~ {r.a + 1000 * r.b:.0f}", "estimated delta file, 1000 frames (KB)")
    line("ix", lambda r: f"n= {r.break_even}" if r.break_even else "never", "break-even point")
    line("x", lambda r: f"~ {r.r / r.b:.2f}" if r.b else "inf", "delta performance ratio (frame average)")
    print()
    print(f"The thesis's FrameAdjustments stored each changed pixel plainly (index + colour, here "
          f"{PLAIN_INDEX_BYTES} + 3 bytes), the first frame too:")
    line("ii*", lambda r: f"{r.plain_a + r.plain_b * n_of[id(r)]:.1f}", "file size, plain adjustments (KB)")
    line("vi*", lambda r: f"~ {r.plain_a:.2f} + {r.plain_b:.2f}n", "plain-adjustment complexity (KB)")
    line("ix*", lambda r: (f"n= {max(1, math.ceil(r.plain_a / (r.r - r.plain_b)))}" if r.r > r.plain_b
                           else "never"), "break-even point against run-length pictures")
    line("x*", lambda r: f"~ {r.r / r.plain_b:.2f}" if r.plain_b else "inf", "performance ratio")
    print()
    print("(B.1) the first frame as a run-length picture instead of adjustments:")
    for k in labels:
        r = rows[k]
        print(f"  {k}) delta film with an adjustment-coded first frame {r.b1_kb:.1f} KB -> "
              f"with a run-length first frame {r.delta_kb:.1f} KB")


def table() -> None:
    print("Table B.4 — delta versus run-length compression (measured on .fddfilm files)\n")
    rows: dict[str, Row] = {}
    sizes: dict[str, tuple[int, int]] = {}
    with tempfile.TemporaryDirectory(prefix="fdd-bench-film-") as d:
        for spec in FILMS:
            t0 = time.perf_counter()
            frames, source = film_frames(spec)
            sizes[spec.label] = (frames[0].shape[1], frames[0].shape[0])
            print(f"  film {spec.label}: {len(frames)} frames from the {source} in "
                  f"{time.perf_counter() - t0:.1f} s")
            rows[spec.label] = measure(frames, Path(d), spec.label)
    print()
    print_table(rows, FILMS, sizes)


def _timed(fn: Callable[[], list[Path]]) -> tuple[float, list[bytes]]:
    t0 = time.perf_counter()
    paths = fn()
    dt = time.perf_counter() - t0
    return dt, [p.read_bytes() for p in paths]


def _median(xs: list[float]) -> float:
    return sorted(xs)[len(xs) // 2]


def _runs(xs: list[float]) -> str:
    return " ".join(f"{x:.2f}" for x in xs)


def _bare_worker(scene: Any, times: list[float], render_one: Callable[[Any, float], np.ndarray],
                 counter: Any) -> None:
    while True:
        with counter.get_lock():
            i = counter.value
            counter.value += 1
        if i >= len(times):
            return
        encode_frame(render_one(scene, times[i]), ".png")


def bare_pair(scene: Any, times: Any, render_one: Callable[[Any, float], np.ndarray]) -> float:
    """Wall seconds for two forked processes to render and encode the frames, each taking the next
    one from a shared counter, with no film machinery (no pool, no result transfer, no files): what
    this machine gives two processes doing the film's work, the ceiling of a 2-worker speed-up."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    counter = ctx.Value("i", 0)
    ts = [float(t) for t in times]
    procs = [ctx.Process(target=_bare_worker, args=(scene, ts, render_one, counter)) for _ in range(2)]
    t0 = time.perf_counter()
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    if any(p.exitcode != 0 for p in procs):
        raise SystemExit("a bare render process failed")
    return time.perf_counter() - t0


def speed(frames: int, spp: int, repeat: int = 5) -> None:
    from distributed import LocalCluster

    from fdd_engine.film import scene_renderer
    from fdd_engine.time import frame_times
    from fdd_lang import compile_file

    result = compile_file(str(ROOT / "examples" / "thesis_demo.fdd"))
    if not result.ok:
        print("the demo scene does not compile; speed benchmark skipped")
        return
    scene = result.scene
    render_one = scene_renderer(shading="phong", width=320, height=240, spp=spp,
                                base_dir=str(ROOT / "examples"))
    times = frame_times(0.0, 10.0, frames, False)
    print(f"Parallel rendering: {frames} frames at 320x240, phong, spp {spp}, demo scene; "
          f"{os.cpu_count()} cores on this machine, load average {os.getloadavg()[0]:.1f} before; "
          f"renderer threads in this process: "
          f"FDD_RENDER_THREADS={os.environ.get('FDD_RENDER_THREADS', 'all')}; "
          f"median of {repeat} runs (all runs in brackets)")
    outputs: dict[str, list[bytes]] = {}
    with tempfile.TemporaryDirectory(prefix="fdd-bench-speed-") as d:
        run = functools.partial(render_film, scene, times, render_one=render_one, progress=False)
        w0 = time.perf_counter()
        render_one(scene, float(times[0]))  # imports and page faults, not part of the baseline
        print(f"  warm-up frame    {time.perf_counter() - w0:7.2f} s   (renderer start-up in this process)")

        ways = ["w1", "w2", "dask0", "dask1", "bare"]  # dask1: workers preloaded with fdd_engine.film.warm
        ts: dict[str, list[float]] = {w: [] for w in ways}
        starts: dict[str, list[float]] = {"dask0": [], "dask1": []}
        for k in range(repeat):  # the ways take turns, so that a slow spell of the machine hits all
            for way in ways:
                out = Path(d) / f"{way}-{k}"
                if way == "bare":
                    ts[way].append(bare_pair(scene, times, render_one))
                    continue
                if way.startswith("w"):
                    n = int(way[1])
                    t, outputs[f"{way}-{k}"] = _timed(lambda out=out, n=n: run(out=out, workers=n))
                    ts[way].append(t)
                    continue
                preload = ["fdd_engine.film.warm"] if way == "dask1" else []
                c0 = time.perf_counter()  # a fresh cluster per run: its workers have rendered nothing
                with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, preload=preload) as cluster:
                    starts[way].append(time.perf_counter() - c0)
                    t, outputs[f"{way}-{k}"] = _timed(
                        lambda out=out, cluster=cluster: run(out=out, scheduler=cluster.scheduler_address))
                    ts[way].append(t)
        t1 = _median(ts["w1"])
        print(f"  workers=1        {t1:7.2f} s   {frames / t1:6.2f} frames/s   [{_runs(ts['w1'])}]")
        t2 = _median(ts["w2"])
        print(f"  workers=2        {t2:7.2f} s   {frames / t2:6.2f} frames/s   speed-up {t1 / t2:.2f}x "
              f"(target >= 1.8x; pool start-up included)   [{_runs(ts['w2'])}]")
        tb = _median(ts["bare"])
        print(f"  2 bare processes {tb:7.2f} s   {frames / tb:6.2f} frames/s   speed-up {t1 / tb:.2f}x "
              f"(this machine's ceiling for two processes: same frames, no pool, no files; workers=2 "
              f"reaches {tb / t2:.0%} of it)   [{_runs(ts['bare'])}]")
        hows = {"dask0": "fresh workers", "dask1": "workers preloaded with fdd_engine.film.warm"}
        for way, how in hows.items():
            t3 = _median(ts[way])
            print(f"  dask, 2 workers  {t3:7.2f} s   {frames / t3:6.2f} frames/s   speed-up {t1 / t3:.2f}x "
                  f"(target >= 1.6x; {how}; cluster start-up {_median(starts[way]):.1f} s not counted)   "
                  f"[{_runs(ts[way])}]")
        print(f"  load average after: {os.getloadavg()[0]:.1f} (speed-ups need idle cores to mean much)")
        first = next(iter(outputs.values()))
        same = all(v == first for v in outputs.values())
        print(f"  identical bytes in all {len(outputs)} runs: {same}")
        if not same:
            raise SystemExit("parallel output differs from serial output")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="20 frames at spp 1 for the speed part")
    p.add_argument("--spp", type=int, default=16, help="samples per pixel of the speed part (default 16)")
    p.add_argument("--frames", type=int, default=100, help="frames of the speed part (default 100)")
    p.add_argument("--repeat", type=int, default=5, help="runs of each way in the speed part (default 5)")
    p.add_argument("--renderer-threads", action="store_true",
                   help="let the renderer use its own threads in the serial run (default: one thread, so "
                        "workers=1 is a one-core baseline)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--table-only", action="store_true")
    g.add_argument("--speed-only", action="store_true")
    args = p.parse_args(argv)
    if not args.renderer_threads:
        # before the phong renderer first reads its thread count (threads.threads)
        for k in ("FDD_RENDER_THREADS", "OMP_NUM_THREADS"):
            os.environ.setdefault(k, "1")
    if not args.speed_only:
        table()
        print()
    if not args.table_only:
        speed(20 if args.quick else args.frames, 1 if args.quick else args.spp, max(1, args.repeat))
    return 0


if __name__ == "__main__":
    sys.exit(main())
