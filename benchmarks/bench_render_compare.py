"""Images of two trees compared pixel by pixel: this tree's renderer against another checkout's (e.g.
main before a kernel change), on a fixed set of scenes: every primitive (torus and tubes, a sheared
sphere), all seven textures, pictures, blends, both falloffs, with and without shadows, spp 1 and 4,
both variants, and every examples/*.fdd.

Run: .venv/bin/python -m benchmarks.bench_render_compare --baseline DIR
Each tree renders in its own process (DIR/.venv/bin/python where that exists: its dependencies may
differ); reported: byte-identical images, max and mean difference, share of differing pixels, and
each image that differs by more than 1e-5.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def render_all(tree: Path, out: str, pics: Path) -> None:
    """In a child: render every scene with the renderer of `tree` (on sys.path) into the .npz `out`."""
    import time

    sys.path.insert(0, str(tree / "tests"))
    import numpy as np
    import test_render_variants as tv

    from fdd_engine.frame import SurfaceBlend
    from fdd_engine.render import handmade as hm
    from fdd_engine.render.image import write_image
    from fdd_engine.render.phong import PhongOptions, render_phong
    from fdd_engine.time import evaluate_frame
    from fdd_lang import compile_file, ir

    pic_dir = pics

    rng = np.random.default_rng(3)
    write_image(pic_dir / "rgb.png", rng.random((9, 13, 3)).astype(np.float32))
    write_image(pic_dir / "lin.exr", rng.random((7, 5, 3)).astype(np.float32))
    names = ["chessboard", "chessboard3d", "mandelbrot", "rainbow", "rubik", "waves", "yinyang"]
    def pic(name, scale=1.0):
        return ir.SurfaceState(0.0, 0.0, kind="picture", picture=str(pic_dir / name), scale=scale)
    scenes = {}
    scenes["every"] = tv.every_primitive()
    scenes["textures"] = tv.every_primitive({"ball": tv.tex(names[0], 2.0), "can": tv.tex(names[4], 1.5),
        "floor": tv.tex(names[1], 1.3), "arc": tv.tex(names[3]), "egg": tv.tex(names[2], 1.2)})
    scenes["textures2"] = tv.every_primitive({"ball": tv.tex(names[5], 2.0), "can": tv.tex(names[6], 1.5),
        "floor": tv.tex(names[2], 3.0), "egg": tv.tex(names[6], 0.7)})
    scenes["pictures_blends"] = tv.every_primitive({
        "ball": pic("rgb.png", 2.0),
        "floor": SurfaceBlend(tv.tex("rubik", 2.0), pic("lin.exr"), 0.4),
        "can": SurfaceBlend(tv.colour((0.1, 0.9, 0.2), specular=(0.4,) * 3, exponent=0.0), tv.tex("waves"),
                            1.3),
        "egg": SurfaceBlend(tv.tex("yinyang"), tv.colour((0.9, 0.1, 0.1), emission=(0.2, 0.1, 0.0)), 0.6)})
    tor = hm.state("ring", ir.Torus(0.9, 0.3), position=(0.0, 0.0, 1.0), surface=tv.tex("chessboard", 3.0))
    f = tv.every_primitive()
    scenes["torus"] = hm.frame([*f.objects, tor], f.camera, f.ambient)
    images = {}
    t0 = time.process_time()
    for name, frame in scenes.items():
        for spp in (1, 4):
            for variant in ("fast", "reference"):
                for falloff, shadows in (("none", True), ("inverse-square", True), ("none", False)):
                    images[f"{name}-spp{spp}-{variant}-{falloff}-{shadows}"] = render_phong(
                        frame, 96, 72,
                        PhongOptions(spp=spp, variant=variant, falloff=falloff, shadows=shadows, seed=3))
    for ex in sorted((tree / "examples").glob("*.fdd")):
        res = compile_file(ex)
        assert res.ok, ex
        frame = evaluate_frame(res.scene, 0.7)
        for spp in (1, 4):
            opts = PhongOptions(spp=spp, base_dir=ex.parent)
            images[f"{ex.stem}-spp{spp}"] = render_phong(frame, 160, 120, opts)
    np.savez(out, **images)
    print(len(images), "images", f"{time.process_time() - t0:.1f} CPU-s", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--baseline", type=Path, required=True, help="the other tree")
    ap.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        render_all(Path(args.child[0]), args.child[1], Path(args.child[2]))
        return 0
    import numpy as np

    with tempfile.TemporaryDirectory(prefix="fdd-compare-") as d:
        pics = Path(d) / "pics"
        pics.mkdir()
        files = {}
        for name, tree in (("ours", ROOT), ("baseline", args.baseline.resolve())):
            own = tree / ".venv" / "bin" / "python"
            python = str(own) if own.exists() else sys.executable
            files[name] = f"{d}/{name}.npz"
            env = {**os.environ, "PYTHONPATH": str(tree)}  # this file runs as a script, the tree's modules
            me = str(Path(__file__).resolve())
            child = ["--baseline", str(tree), "--child", str(tree), files[name], str(pics)]
            subprocess.run([python, me, *child], cwd=tree, env=env, check=True)
        a, b = np.load(files["baseline"]), np.load(files["ours"])
        total = differing = same = 0
        worst = 0.0
        for key in a.files:
            diff = np.abs(a[key].astype(np.float64) - b[key]).max(axis=2)
            total += diff.size
            differing += int((diff > 0).sum())
            worst = max(worst, float(diff.max()))
            same += int(np.array_equal(a[key], b[key]))
            if diff.max() > 1e-5:
                print(f"  {key}: max {diff.max():.3g}, mean {diff.mean():.3g}, "
                      f"{np.mean(diff > 0):.3%} differ")
        print(f"bench_render_compare: {len(a.files)} images, {same} byte-identical; max difference "
              f"{worst:.3g}; {differing} of {total} pixels differ ({differing / max(total, 1):.4%})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
