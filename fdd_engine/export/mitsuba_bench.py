"""Time Mitsuba renders of an exported frame per variant: `python -m fdd_engine.export.mitsuba_bench`.

Each variant runs in its own subprocess (a JIT variant may abort the process), renders a fixed
hand-built frame (sphere, cylinder, plane, point light) twice and reports the first render (with
kernel compilation) and the second, in seconds and million samples per second.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np


def bench_frame(width: int, height: int, spp: int):  # -> FrameState
    from fdd_engine.frame import FrameState, ObjectState, SurfaceBlend
    from fdd_lang import ir

    def at(x: float, y: float, z: float) -> np.ndarray:
        m = np.eye(4)
        m[:3, 3] = (x, y, z)
        return m

    def obj(name: str, geom: object, world: np.ndarray, surf: ir.SurfaceState) -> ObjectState:
        return ObjectState(ir.Object(name, geom), world, True, SurfaceBlend(surf))  # type: ignore[arg-type]

    cam = obj("cam", ir.Camera(distance=4.0, magnification=1.0), at(-1.0, 0, 0.8), ir.DEFAULT_SURFACE)
    objs = (obj("ball", ir.Sphere(0.6), at(1.0, 0, 0.6), ir.SurfaceState(0, 0, diffuse=(0.8, 0.3, 0.2))),
            obj("can", ir.Cylinder(0.3, 1.0), at(1.5, 1.2, 0), ir.SurfaceState(0, 0, diffuse=(0.2, 0.6, 0.3),
                                                                             specular=(0.3, 0.3, 0.3))),
            obj("floor", ir.Plane(8, 8), at(1.0, 0, 0), ir.SurfaceState(0, 0, diffuse=(0.7, 0.7, 0.7))),
            obj("lamp", ir.Light(intensity=30.0), at(-1.0, -1.5, 3.0), ir.DEFAULT_SURFACE), cam)
    return FrameState(0.0, objs, cam, (0.0, 0.0, 0.0), ir.Settings(width=width, height=height, spp=spp))


def _child(variant: str, width: int, height: int, spp: int) -> None:
    from fdd_engine.export.mitsuba import frame_to_dict, render_dict

    d = frame_to_dict(bench_frame(width, height, spp), integrator="direct")
    times = []
    for _ in range(2):
        t0 = time.perf_counter()
        img = render_dict(d, variant)
        times.append(time.perf_counter() - t0)
    print(json.dumps({"variant": variant, "first_s": times[0], "second_s": times[1],
                      "mean": float(img.mean())}))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variants", default="scalar_rgb,llvm_ad_rgb")
    p.add_argument("--size", default="640x480")
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    w, h = (int(x) for x in args.size.lower().split("x"))
    if args.child:
        _child(args.child, w, h, args.spp)
        return 0
    samples = w * h * args.spp
    for v in args.variants.split(","):
        res = subprocess.run([sys.executable, "-m", "fdd_engine.export.mitsuba_bench", "--child", v,
                              "--size", args.size, "--spp", str(args.spp)], capture_output=True, text=True)
        line = res.stdout.strip().splitlines()[-1] if res.stdout.strip() else ""
        if res.returncode != 0 or not line.startswith("{"):
            print(f"{v}: failed (exit {res.returncode}): {res.stderr.strip().splitlines()[-1:]}")
            continue
        r = json.loads(line)
        print(f"{v}: {w}x{h} spp {args.spp} direct: first {r['first_s']:.2f} s, second {r['second_s']:.2f} s "
              f"({samples / r['second_s'] / 1e6:.1f} M samples/s), mean {r['mean']:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
