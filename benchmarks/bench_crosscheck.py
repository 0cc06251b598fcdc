"""Cross-check figures: every example scene at two or more times, in-engine (matched mode) against Mitsuba.

Run: .venv/bin/python -m benchmarks.bench_crosscheck [--size 160x120] [--spp 64] [--variant V]
     [--no-bake-study] [--bake-spp 256] [--json]

Prints one row per (scene, time): PSNR (dB, sRGB display values after one common exposure), mean
absolute error, mean FLIP (LDR), the Mitsuba variant and the seconds taken. The times include a
moving camera (flight_camera t=2, on its Hermite route), a time after a cut (flight_camera t=7, cut
to `watcher` at 5), a surface blend from colour to texture (salto_metamorphose t=2) and a texture
state (t=4). The bake study renders a close-up of a chessboard plane, where the texture's checker
edges are magnified, with Mitsuba's bitmap baked at the exporter's resolution and at 2x and 4x
that (at --bake-spp samples), to show how much of the remaining difference is the bilinear bake
rather than sampling noise.
Exit status 1 when a row is below the threshold (40 dB).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from fdd_engine.export import crosscheck as cc

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CASES: tuple[tuple[str, float, str], ...] = (
    ("thesis_demo", 0.0, "start"),
    ("thesis_demo", 6.0, "salto displacement"),
    ("salto_metamorphose", 2.0, "colour->texture blend, spinning"),
    ("salto_metamorphose", 4.0, "texture state"),
    ("eye_ball", 1.0, "textured eye tracking the fly"),
    ("eye_ball", 6.0, "textured eye tracking the fly"),
    ("flight_camera", 2.0, "moving camera"),
    ("flight_camera", 7.0, "after the cut at 5"),
    ("ballet", 0.5, "shared displacement"),
    ("ballet", 2.5, "private paths"),
    ("bouncing_ball", 1.0, "parabola chain, chessboard"),
    ("bouncing_ball", 2.0, "parabola chain, chessboard"),
)


def _size(text: str) -> tuple[int, int]:
    w, _, h = text.lower().partition("x")
    return int(w), int(h)


def run_case(name: str, t: float, options: cc.CrosscheckOptions) -> tuple[cc.CrosscheckResult, float]:
    from fdd_engine.time import evaluate_frame
    from fdd_lang import compile_file

    path = EXAMPLES / f"{name}.fdd"
    result = compile_file(str(path))
    if result.scene is None or not result.ok:
        raise SystemExit(f"{path}: does not compile")
    frame = evaluate_frame(result.scene, t)
    t0 = time.perf_counter()
    out = cc.crosscheck(frame, options)
    return out, time.perf_counter() - t0


def bake_study(options: cc.CrosscheckOptions) -> list[tuple[str, cc.CrosscheckResult]]:
    """A chessboard plane filling the view: the exporter's bake resolution against 2x and 4x it."""
    from fdd_engine.export import mitsuba_surface
    from fdd_engine.render import handmade
    from fdd_engine.space import at
    from fdd_lang import ir

    board = ir.SurfaceState(0, 0, kind="texture", texture="chessboard", scale=4.0)
    plane = handmade.state("board", ir.Plane(4, 4), at.translation((0, 0, 0)), board)
    lamp = handmade.state("lamp", ir.Light((1, 1, 1), 4.0), at.translation((0.3, -0.4, 2.0)))
    cam = handmade.camera_state((0.2, -1.2, 1.2), (0.2, 0.0, 0.0), distance=1.0, magnification=1.5)
    frame = handmade.frame([plane, lamp, cam], cam, ambient=(0, 0, 0))
    rows = []
    base = mitsuba_surface.TEXTURE_RES
    for res in (base, 2 * base, 4 * base):
        mitsuba_surface.TEXTURE_RES = res
        try:
            rows.append((f"chessboard close-up, bake {res}", cc.crosscheck(frame, options)))
        finally:
            mitsuba_surface.TEXTURE_RES = base
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bench_crosscheck", description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=_size, default=cc.DEFAULT_SIZE)
    ap.add_argument("--spp", type=int, default=cc.DEFAULT_SPP)
    ap.add_argument("--variant", default=None)
    ap.add_argument("--no-bake-study", action="store_true")
    ap.add_argument("--bake-spp", type=int, default=256)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    options = cc.CrosscheckOptions(size=args.size, spp=args.spp, variant=args.variant)
    w, h = args.size
    print(f"cross-check at {w}x{h}, {cc.square_spp(args.spp)} spp, threshold {options.threshold_db:g} dB")
    print(f"{'scene':<20} {'t':>5}  {'PSNR dB':>8} {'MAE':>8} {'FLIP':>7}  {'variant':<12} {'s':>5}  what")
    rows = []
    status = 0
    for name, t, what in CASES:
        r, secs = run_case(name, t, options)
        status = status or (0 if r.passed else 1)
        rows.append({"scene": name, "time": t, "what": what, "seconds": round(secs, 2), **r.to_json()})
        print(f"{name:<20} {t:>5g}  {r.psnr:>8.2f} {r.mean_abs_error:>8.5f} {r.flip:>7.4f}  {r.variant:<12} "
              f"{secs:>5.1f}  {what}{'' if r.passed else '  << FAIL'}", flush=True)
    if not args.no_bake_study:
        print(f"bake study at {cc.square_spp(args.bake_spp)} spp:")
        for label, r in bake_study(dataclasses.replace(options, spp=args.bake_spp)):
            rows.append({"scene": label, **r.to_json()})
            print(f"{label:<34}  {r.psnr:>8.2f} {r.mean_abs_error:>8.5f} {r.flip:>7.4f}  {r.variant}",
                  flush=True)
    if args.json:
        print(json.dumps(rows, indent=1))
    return status


if __name__ == "__main__":
    sys.exit(main())
