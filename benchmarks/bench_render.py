"""Phong ray-tracing throughput: pixel samples per second (target later: >= Mitsuba llvm, ~40 M/s).

Run: .venv/bin/python -m benchmarks.bench_render [--size 640x480] [--spp 4] [--tile 64] [--repeat 3]
The frame is built by hand (no parsing, no time layer): 5 objects (sphere, textured sphere,
cylinder, textured plane, path tube), 2 point lights, shadows on. The figure is the pure numpy
path; a JIT path comes later.
"""

from __future__ import annotations

import argparse
import time

from fdd_engine.frame import FrameState
from fdd_engine.render import handmade as hm
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_lang import ir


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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--tile", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    frame = build()
    opts = PhongOptions(spp=args.spp, tile=args.tile)
    times = []
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        render_phong(frame, w, h, opts)
        times.append(time.perf_counter() - t0)
    best = min(times)
    samples = w * h * args.spp
    print(f"bench_render: phong {w}x{h} spp {args.spp} tile {args.tile}, 5 objects, 2 lights, shadows")
    print(f"  best of {len(times)}: {best:.3f} s  ->  {samples / best / 1e6:.2f} M pixel-samples/s "
          f"(numpy path; target >= 40 M/s needs the JIT path)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
