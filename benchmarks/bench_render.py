"""Phong ray-tracing throughput, the fast and reference kernels against Mitsuba 3 on the same scene.

Run: .venv/bin/python -m benchmarks.bench_render [--size 640x480] [--spp 64] [--numpy-spp 4]
     [--repeat 3] [--variants scalar_rgb,llvm_ad_rgb] [--no-mitsuba]
     .venv/bin/python -m benchmarks.bench_render --pack 10000   (packing only: N spheres, CPU-s)
     .venv/bin/python -m benchmarks.bench_render --build        (compiling the C kernel, as setup does)
     .venv/bin/python -m benchmarks.bench_render --whole-process [-- bench_render_process options]
     (whole processes, `fddc render` against the `mitsuba` command: benchmarks/bench_render_process.py)

Target (issue): kernel pixel-samples/s >= 1x Mitsuba llvm_ad_rgb and >= 5x scalar_rgb, same scene, size
and spp, Mitsuba's `direct` integrator. The frame is built by hand (no parsing, no time layer): 5
objects (sphere, textured sphere, textured cylinder, textured plane, path tube), 2 point lights,
shadows on. Mitsuba gets it through fdd_engine.export.mitsuba.frame_to_dict and runs in a subprocess
per variant (a Mitsuba JIT variant may abort its process: "LLVM ERROR: Cannot select ... fminimum"). Each
figure is the best of --repeat renders after a warm-up render (page faults of our kernel, Mitsuba's
kernel compilation are not counted; first-render times are printed beside). The reference variant runs at
--numpy-spp (cost per sample does not depend on spp) so the benchmark stays short.

Rates are given per wall second and per CPU second (all threads of the process); the targets are
judged on wall time, what a user waits for. The development machine is shared, so run it twice.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fdd_engine.frame import FrameState
from fdd_engine.render import handmade as hm
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_lang import ir

MITSUBA_TIMEOUT_S = 900.0


def build() -> FrameState:
    cam = hm.camera_state((-6.0, -3.0, 3.0), (0.0, 0.0, 0.6), distance=1.5, magnification=1.0)
    shiny = ir.SurfaceState(0, 0, diffuse=(0.8, 0.25, 0.2), specular=(0.5, 0.5, 0.5), exponent=40.0)
    objs = [
        hm.state("ball", ir.Sphere(0.8), position=(0.0, 0.0, 1.0), surface=shiny),
        hm.state("globe", ir.Sphere(0.5), position=(-1.0, 1.8, 0.5),
                 surface=ir.SurfaceState(0, 0, kind="texture", texture="yinyang")),
        hm.state("can", ir.Cylinder(0.4, 1.2), position=(1.5, 1.5, 0.0),
                 surface=ir.SurfaceState(0, 0, kind="texture", texture="rainbow")),
        hm.state("floor", ir.Plane(8.0, 8.0),
                 surface=ir.SurfaceState(0, 0, kind="texture", texture="chessboard")),
        hm.state("arc", ir.BSplineCurve(((0, -2, 0.2), (1, -2, 2), (2, -1, 0.5), (2, 0, 1.5)))),
        hm.state("key", ir.Light((1.0, 1.0, 1.0), 0.8), position=(-3.0, -4.0, 6.0)),
        hm.state("fill", ir.Light((0.6, 0.6, 1.0), 0.4), position=(3.0, -4.0, 4.0)),
    ]
    return hm.frame(objs, cam, ambient=(0.1, 0.1, 0.1))


@dataclass
class Rate:
    """Best wall and CPU seconds of one renderer, with the first (warm-up) render's wall time."""

    name: str
    samples: int
    wall_s: float
    cpu_s: float
    first_s: float

    @property
    def per_wall(self) -> float:
        return self.samples / self.wall_s

    @property
    def per_cpu(self) -> float:
        return self.samples / self.cpu_s

    def line(self, detail: str) -> str:
        return (f"  {self.name:<12} {self.per_wall / 1e6:8.2f} M samples/s wall ({self.wall_s:.3f} s), "
                f"{self.per_cpu / 1e6:8.2f} M/CPU-s; first {self.first_s:.2f} s  [{detail}]")


def _timed(fn, repeat: int) -> tuple[float, float, float]:
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    walls, cpus = [], []
    for _ in range(max(1, repeat)):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus), first


def bench_engine(engine: str, w: int, h: int, spp: int, repeat: int) -> Rate:
    frame = build()
    opts = PhongOptions(spp=spp, variant=engine)
    wall, cpu, first = _timed(lambda: render_phong(frame, w, h, opts), repeat)
    return Rate(engine, w * h * spp, wall, cpu, first)


def _mitsuba_child(variant: str, w: int, h: int, spp: int, repeat: int) -> None:
    import mitsuba as mi

    mi.set_variant(variant)
    from fdd_engine.export.mitsuba import frame_to_dict

    scene = mi.load_dict(frame_to_dict(build(), size=(w, h), spp=spp, integrator="direct"))
    out: dict[str, float] = {}

    def render() -> None:
        out["mean"] = float(np.array(mi.render(scene, seed=0)).mean())

    wall, cpu, first = _timed(render, repeat)
    print(json.dumps({"variant": variant, "wall_s": wall, "cpu_s": cpu, "first_s": first,
                      "mean": out["mean"]}))


def bench_mitsuba(variant: str, w: int, h: int, spp: int, repeat: int) -> Rate | str:
    """Mitsuba in a subprocess: its Rate, or a one-line reason it gave none."""
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    cmd = [sys.executable, "-m", "benchmarks.bench_render", "--mitsuba-child", variant, "--size", f"{w}x{h}",
           "--spp", str(spp), "--repeat", str(repeat)]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=root,
                             timeout=MITSUBA_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return f"timed out after {MITSUBA_TIMEOUT_S:.0f} s"
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("{")]
    if res.returncode != 0 or not lines:
        err = [ln for ln in (res.stderr or "").splitlines() if ln.strip()]
        return f"failed (exit {res.returncode}): {err[-1] if err else 'no output'}"
    r = json.loads(lines[-1])
    return Rate(variant, w * h * spp, r["wall_s"], r["cpu_s"], r["first_s"])


def agreement(w: int = 160, h: int = 120, spp: int = 4) -> tuple[float, float]:
    """(max |fast - reference|, share of pixels differing by more than 1e-4) on the benchmark scene."""
    frame = build()
    a = render_phong(frame, w, h, PhongOptions(spp=spp))
    b = render_phong(frame, w, h, PhongOptions(spp=spp, variant="reference"))
    d = np.abs(a - b)
    return float(d.max()), float(np.mean(d.max(axis=2) > 1e-4))


def bench_pack(n: int, repeat: int) -> None:
    """CPU seconds to pack a frame of n spheres (plus a plane, a cylinder, a path and a light) for the
    kernels: `primitives` and `flatten`, the per-frame work before the kernel (best of `repeat`)."""
    from fdd_engine.render.camera import View
    from fdd_engine.render.packed import flatten
    from fdd_engine.render.textures import PictureCache
    from fdd_engine.shapes import primitives

    rng = np.random.default_rng(5)
    surf = [ir.SurfaceState(0, 0, diffuse=tuple(rng.uniform(0, 1, 3))) for _ in range(7)]
    objs = [hm.state(f"s{i}", ir.Sphere(0.05), position=rng.uniform(-5, 5, 3), surface=surf[i % 7])
            for i in range(n)]
    objs += [hm.state("c", ir.Cylinder(0.3, 1), position=(1, 1, 0)), hm.state("p", ir.Plane(9, 9)),
             hm.state("arc", ir.BSplineCurve(((0, -2, 0.2), (1, -2, 2), (2, -1, 0.5), (2, 0, 1.5)))),
             hm.state("l", ir.Light(), position=(0, 0, 9))]
    frame = hm.frame(objs, hm.camera_state((-12, -9, 8), (0, 0, 0)))
    view = View.from_state(frame.camera, 320, 240)
    best = (math.inf, math.inf)
    for _ in range(repeat):
        t0 = time.process_time()
        prims = primitives(frame.objects)
        t1 = time.process_time()
        flatten(frame, view, prims, PictureCache(), "none", (0.0, 0.0, 0.0))
        t2 = time.process_time()
        best = min(best, (t2 - t0, t1 - t0))
    print(f"bench_render --pack: {n} spheres packed in {best[0]:.3f} CPU-s (primitives {best[1]:.3f}), "
          f"{best[0] / n * 1e6:.1f} us an object; load average {os.getloadavg()[0]:.2f}", flush=True)


def bench_build() -> None:
    """Wall and CPU seconds of compiling the C kernel from scratch as `pip install -e .` does
    (setup.py build_ext into a temporary folder): the one-time cost that replaced the JIT warm-up."""
    import tempfile

    root = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory(prefix="fdd-bench-build-") as d:
        before = os.times()
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--build-temp", f"{d}/tmp",
                        "--build-lib", f"{d}/lib", "--force"], cwd=root, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    print(f"bench_render --build: the C kernel compiled in {wall:.2f} s wall, {cpu:.2f} CPU-s; "
          f"load average {os.getloadavg()[0]:.2f}", flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--numpy-spp", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--variants", default="scalar_rgb,llvm_ad_rgb")
    ap.add_argument("--no-mitsuba", action="store_true")
    ap.add_argument("--pack", type=int, default=0, metavar="N", help="time packing N spheres, nothing else")
    ap.add_argument("--build", action="store_true", help="time compiling the C kernel, nothing else")
    ap.add_argument("--mitsuba-child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--whole-process", action="store_true",
                    help="time `fddc render` against the `mitsuba` command as a user runs them "
                         "(benchmarks.bench_render_process; the options after -- go to it)")
    args, rest = ap.parse_known_args(argv)
    if args.whole_process:
        from benchmarks import bench_render_process

        return bench_render_process.main([a for a in rest if a != "--"])
    if rest:
        ap.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.pack:
        bench_pack(args.pack, args.repeat)
        return 0
    if args.build:
        bench_build()
        return 0
    w, h = (int(v) for v in args.size.lower().split("x"))
    if args.mitsuba_child:
        _mitsuba_child(args.mitsuba_child, w, h, args.spp, args.repeat)
        return 0
    print(f"bench_render: phong {w}x{h}, 5 objects, 2 lights, shadows; {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.2f}", flush=True)
    fast = bench_engine("fast", w, h, args.spp, args.repeat)
    print(fast.line(f"spp {args.spp}"), flush=True)
    ref = bench_engine("reference", w, h, args.numpy_spp, 1)
    print(ref.line(f"spp {args.numpy_spp}"), flush=True)
    dmax, share = agreement()
    print(f"  agreement fast vs reference (160x120 spp 4): max |diff| {dmax:.2e}, pixels > 1e-4: {share:.3%}")
    print(f"  fast / reference: {fast.per_wall / ref.per_wall:.1f}x wall, "
          f"{fast.per_cpu / ref.per_cpu:.1f}x CPU")
    if args.no_mitsuba:
        return 0
    targets = {"scalar_rgb": 5.0, "llvm_ad_rgb": 1.0}
    for variant in [v for v in args.variants.split(",") if v]:
        m = bench_mitsuba(variant, w, h, args.spp, args.repeat)
        if isinstance(m, str):
            print(f"  mitsuba {variant}: {m}", flush=True)
            continue
        print(m.line(f"mitsuba, spp {args.spp}, direct"), flush=True)
        need = targets.get(variant)
        verdict = "" if need is None else (
            f"; target >= {need:g}x wall: {'met' if fast.per_wall >= need * m.per_wall else 'NOT met'}")
        print(f"  fast / {variant}: {fast.per_wall / m.per_wall:.2f}x wall, "
              f"{fast.per_cpu / m.per_cpu:.2f}x CPU{verdict}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
