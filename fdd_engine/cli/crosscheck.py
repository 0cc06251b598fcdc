"""`fddc crosscheck FILE --time T [--size WxH] [--spp N] [--out DIR] [--json] [--threshold DB]`.

Renders the frame at T in-engine in matched mode and with Mitsuba 3 and compares them
(docs/crosscheck.md). Exit codes: 0 PSNR at or above the threshold, 1 below it (or errors in the
input, diagnostics printed, or a frame that cannot be compared), 2 usage or I/O error.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
from pathlib import Path

from fdd_engine.cli import UsageError
from fdd_engine.cli.check import add_allow_root, allowed_roots
from fdd_engine.cli.common import check_output_folder, load_scene, parse_size


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from fdd_engine.export.crosscheck import DEFAULT_SIZE, DEFAULT_SPP, DEFAULT_THRESHOLD_DB

    p = sub.add_parser("crosscheck", help="compare the in-engine render of a frame with Mitsuba 3",
                       description="Render the frame at T in-engine (matched mode: diffuse only, no ambient, "
                                   "inverse-square point lights) and with Mitsuba, and compare them.")
    p.add_argument("file", metavar="FILE", help="scene (.fdd) or compiled IR (.json)")
    p.add_argument("--time", type=float, default=0.0, metavar="T", help="scene time in seconds (default 0)")
    p.add_argument("--size", default=None, metavar="WxH",
                   help=f"image size (default {DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]})")
    p.add_argument("--spp", type=int, default=DEFAULT_SPP, metavar="N",
                   help="samples per pixel for both renderers, rounded up to a square "
                        f"(default {DEFAULT_SPP})")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write both images, their linear EXRs, a difference heat-map and FLIP's error "
                        "map into DIR")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD_DB, metavar="DB",
                   help=f"lowest PSNR that passes (default {DEFAULT_THRESHOLD_DB:g} dB)")
    p.add_argument("--exposure", type=float, default=None, metavar="K",
                   help="scale both linear images by K before comparing (default: chosen from the images)")
    p.add_argument("--variant", default=None,
                   help="Mitsuba variant (default: llvm_ad_rgb where it runs, else scalar_rgb)")
    add_allow_root(p)
    p.set_defaults(func=run)


def _print_human(result: object, src: Path) -> None:
    from fdd_engine.export.crosscheck import CrosscheckResult

    assert isinstance(result, CrosscheckResult)
    verdict = "PASS" if result.passed else "FAIL"
    print(f"{src} at t={result.time:g}: {verdict}  PSNR {result.psnr:.2f} dB "
          f"(threshold {result.threshold_db:g}), MAE {result.mean_abs_error:.5f}, FLIP {result.flip:.5f}")
    print(f"  Mitsuba variant {result.variant}; {result.size[0]}x{result.size[1]}, {result.spp} spp, "
          f"exposure {result.exposure:.4g}")
    for note in result.notes:
        print(f"  note: {note}")
    for role, path in result.paths.items():
        print(f"  {role}: {path}")


def run(args: argparse.Namespace) -> int:
    if not math.isfinite(args.time):
        raise UsageError(f"--time must be a finite number, got {args.time}")
    if args.spp < 1:
        raise UsageError(f"--spp must be >= 1, got {args.spp}")
    if not math.isfinite(args.threshold):
        raise UsageError(f"--threshold must be a finite number of dB, got {args.threshold}")
    if args.exposure is not None and not (args.exposure > 0 and math.isfinite(args.exposure)):
        raise UsageError(f"--exposure must be a positive number, got {args.exposure}")
    for module, requirement in (("mitsuba", "mitsuba"), ("flip_evaluator", "flip-evaluator")):
        if importlib.util.find_spec(module) is None:
            raise UsageError(f"the cross-check needs the '{requirement}' package (pip install {requirement})")
    from fdd_engine.export.crosscheck import DEFAULT_SIZE, CrosscheckOptions, crosscheck, write_outputs

    size = parse_size(args.size) if args.size else DEFAULT_SIZE
    if args.out is not None:
        check_output_folder(args.out, "--out")  # before the two renders
    src = Path(args.file)
    variant = args.variant
    if variant is not None:
        import mitsuba as mi

        if variant not in mi.variants():
            raise UsageError(f"--variant: '{variant}' is not a Mitsuba variant here "
                             f"(available: {', '.join(mi.variants())})")
    scene = load_scene(src, allowed_roots(args))
    if scene is None:
        return 1
    import fdd_engine.time as time_layer
    from fdd_engine.render.errors import RenderError

    try:
        frame = time_layer.evaluate_frame(scene, float(args.time))
    except time_layer.EvalError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    options = CrosscheckOptions(size=size, spp=args.spp, threshold_db=args.threshold, exposure=args.exposure,
                                variant=variant, base_dir=src.resolve().parent)
    try:
        result = crosscheck(frame, options)
    except RenderError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:  # the exporter's refusals (camera, sizes) carry their own message
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    if args.out is not None:
        try:
            write_outputs(result, args.out, src.stem)
        except OSError as exc:
            raise UsageError(f"--out {args.out}: cannot write: {exc}") from None
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        _print_human(result, src)
    return 0 if result.passed else 1
