"""`fddc render FILE -o OUT [--time T] [--shading phong|wireframe] [--size WxH] [--spp N] [--floor]`.

One image of the scene at time T (default 0). FILE is an .fdd scene, or the IR JSON that
`fddc compile` writes (a .json file). OUT's extension picks the format: .png (sRGB 8-bit) or
.exr (linear float). With `--frames A:B:N` it renders a film instead: OUT is then a frame pattern
(`out/%04d.png`) or a folder (docs/film.md). Exit codes: 0 ok, 1 errors in the input (diagnostics
printed), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from fdd_engine import atomic
from fdd_engine import time as time_layer
from fdd_engine.cli import UsageError, common
from fdd_engine.cli.blank import is_blank, why_blank
from fdd_engine.cli.check import add_allow_root, allowed_roots
from fdd_engine.cli.film_arguments import add_film_arguments, run_film
from fdd_engine.film import OutputError, scene_renderer
from fdd_engine.film.output import FRAME_EXTS, encode_frame
from fdd_engine.time import EvalError, evaluate_frame

_OUT_EXTS = (".png", ".exr", ".jpg", ".jpeg", ".tif", ".tiff")
TRACE_SAMPLES = 100



def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("render", help="render one image of a scene",
                       description="Render the scene at one time as a PNG (sRGB) or EXR (linear) image.")
    p.add_argument("file", metavar="FILE", help="scene (.fdd) or compiled IR (.json)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="image to write (.png or .exr); with --frames a pattern like out/%%04d.png or folder")
    p.add_argument("--time", type=float, default=0.0, metavar="T", help="scene time in seconds (default 0)")
    p.add_argument("--shading", choices=("phong", "wireframe"), default=None,
                   help="renderer (default: the scene's setting)")
    p.add_argument("--size", default=None, metavar="WxH", help="image size (default: the scene's setting)")
    p.add_argument("--spp", type=int, default=None, metavar="N", help="samples per pixel (phong)")
    p.add_argument("--floor", action="store_true", help="draw the 1 m floor grid (wireframe)")
    p.add_argument("--trace", action="append", default=[], metavar="NAME",
                   help="draw the path of object NAME's origin over the scene's duration (wireframe)")
    p.add_argument("--falloff", choices=("none", "inverse-square"), default="none",
                   help="light falloff with distance (phong; default none)")
    add_film_arguments(p)
    add_allow_root(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from fdd_engine.render.errors import RenderError
    from fdd_engine.render.image import ImageError, write_image
    from fdd_engine.render.phong import PhongOptions, render_phong
    from fdd_engine.render.wireframe import WireframeOptions, render_wireframe

    film = args.frames is not None
    out = Path(args.output)
    if not film and out.suffix.lower() not in _OUT_EXTS:
        raise UsageError(f"-o {out}: the extension must be one of {', '.join(_OUT_EXTS)}")
    if not film:  # before any work: never fail after the render
        folder = out.parent if str(out.parent) else Path(".")
        if not folder.is_dir():
            raise UsageError(f"{out}: folder {folder} does not exist")
        common.check_output_file(out)
    if not np.isfinite(args.time):
        raise UsageError(f"--time must be a finite number, got {args.time}")
    if args.spp is not None and not 1 <= args.spp <= common.MAX_SPP:
        raise UsageError(f"--spp must be in 1..{common.MAX_SPP}, got {args.spp}")
    if film:
        if args.trace:
            raise UsageError("--trace is not available with --frames")
        common.parse_frames(args.frames)  # refuse a bad range before compiling (run_film uses it)
    src = Path(args.file)
    scene = common.load_scene(src, allowed_roots(args))
    if scene is None:
        return 1
    settings = scene.settings
    width, height = common.parse_size(args.size) if args.size else (settings.width, settings.height)
    shading = args.shading or settings.shading
    spp = args.spp if args.spp is not None else max(1, int(settings.spp))
    where = "--size/--spp" if args.size or args.spp is not None else f"{src}: the scene's size/spp"
    common.check_image(width, height, spp if shading == "phong" else None, where)
    for name in args.trace:
        if scene.object(name) is None:
            raise UsageError(f"--trace: the scene has no object named '{name}'")

    np_errors = np.seterr(over="ignore", invalid="ignore")  # overflow is reported below, by value
    try:
        if film:
            render_one = scene_renderer(shading=shading, width=width, height=height, spp=spp,
                                        falloff=args.falloff, base_dir=src.resolve().parent, floor=args.floor)
            return run_film(args, scene, render_one, size=(width, height))
        frame = evaluate_frame(scene, float(args.time))
        if shading == "wireframe":
            traces = {name: _tracer(scene, name) for name in args.trace}
            duration = settings.duration or time_layer.scene_duration(scene)
            wopts = WireframeOptions(floor=args.floor, traces=traces, trace_samples=TRACE_SAMPLES,
                                     trace_span=(0.0, float(duration or 1.0)))
            image = render_wireframe(frame, width, height, wopts)
        else:
            opts = PhongOptions(spp=spp, falloff=args.falloff, base_dir=src.resolve().parent)
            image = render_phong(frame, width, height, opts)
    except RenderError as exc:
        print(f"fddc render: {exc}", file=sys.stderr)
        return 1
    except (OverflowError, FloatingPointError) as exc:  # e.g. radius 1e308: its square overflows
        print(f"{src}: a number in the scene is too large to render ({exc}); keep sizes and positions "
              "far below 1e150", file=sys.stderr)
        return 1
    except EvalError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    finally:
        np.seterr(**np_errors)
    if not np.isfinite(np.asarray(image)).all():
        print(f"{src}: the image has non-finite pixels: a number in the scene overflows (NaN or infinity); "
              "keep sizes and positions far below 1e150", file=sys.stderr)
        return 1
    if is_blank(image):
        print(f"fddc render: warning: {out} is one flat colour: {why_blank(scene, frame, shading)}",
              file=sys.stderr)
    try:
        if out.suffix.lower() in FRAME_EXTS:
            # encoded in memory and checked to decode completely, then written atomically: a full
            # disk is an error here, never a truncated image under OUT's name (and the bytes are the
            # same as a film frame's)
            atomic.write_bytes(out, encode_frame(image, out.suffix))
        else:
            write_image(out, image)
    except (ImageError, OutputError) as exc:
        raise UsageError(f"cannot write {out}: {exc}") from None
    except OSError as exc:
        raise UsageError(f"cannot write {out}: {exc.strerror or exc}") from None
    return 0


def _tracer(scene: Any, name: str) -> Any:
    """Times -> world origins of object `name` (its trace), evaluated through the time layer."""

    def positions(times: np.ndarray) -> np.ndarray:
        t = np.asarray(times, dtype=np.float64)
        arrays = time_layer.evaluate_objects(scene, [name], t)
        keep = arrays.exists[:, 0]
        return np.asarray(arrays.world[keep, 0, :3, 3], dtype=np.float64)

    return positions
