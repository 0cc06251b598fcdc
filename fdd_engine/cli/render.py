"""`fddc render FILE -o OUT [--time T] [--shading phong|wireframe] [--size WxH] [--spp N] [--floor]`.

One image of the scene at time T (default 0). FILE is an .fdd scene, or the IR JSON that
`fddc compile` writes (a .json file). OUT's extension picks the format: .png (sRGB 8-bit) or
.exr (linear float). Exit codes: 0 ok, 1 errors in the input (diagnostics printed), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from fdd_engine.cli import UsageError

_OUT_EXTS = (".png", ".exr", ".jpg", ".jpeg", ".tif", ".tiff")
_SIZE = re.compile(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$")
MAX_SIDE = 16384
TRACE_SAMPLES = 100


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("render", help="render one image of a scene",
                       description="Render the scene at one time as a PNG (sRGB) or EXR (linear) image.")
    p.add_argument("file", metavar="FILE", help="scene (.fdd) or compiled IR (.json)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="image to write (.png or .exr)")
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
    p.set_defaults(func=run)


def parse_size(text: str) -> tuple[int, int]:
    m = _SIZE.match(text)
    if not m:
        raise UsageError(f"--size: expected WxH such as 640x480, got '{text}'")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise UsageError(f"--size: width and height must be in 1..{MAX_SIDE}, got {w}x{h}")
    return w, h


def _format_diagnostic(d: Any) -> str:
    sp = d.span
    return f"{sp.file}:{sp.start.line + 1}:{sp.start.character + 1}: {d.severity}: {d.code}: {d.message}"


def _load_scene(path: Path) -> Any:
    """The checked scene, or an int exit code after printing why not."""
    from fdd_lang import ir

    if not path.is_file():
        raise UsageError(f"{path}: no such file")
    if path.suffix.lower() == ".json":
        try:
            return ir.Scene.loads(path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise UsageError(f"{path}: cannot read: {exc.strerror or exc}") from None
        except (ValueError, KeyError, TypeError, json.JSONDecodeError) as exc:
            print(f"{path}: not a valid compiled scene: {exc}", file=sys.stderr)
            return 1
    try:
        from fdd_lang import compile_file  # type: ignore[attr-defined]
    except ImportError:
        raise UsageError("the scene compiler (fdd_lang.compile_file) is not available in this build"
                         ) from None
    try:
        result = compile_file(str(path))
    except OSError as exc:
        raise UsageError(f"{path}: cannot read: {exc.strerror}" if exc.strerror else str(exc)) from None
    if isinstance(result, tuple):
        scene, diagnostics = result[0], result[1]
    else:
        scene, diagnostics = getattr(result, "scene", None), getattr(result, "diagnostics", ())
    errors = [d for d in diagnostics if getattr(d, "is_error", False)]
    for d in diagnostics:
        print(_format_diagnostic(d), file=sys.stderr)
    if errors or scene is None:
        return 1
    return scene


def run(args: argparse.Namespace) -> int:
    from fdd_engine.render.image import ImageError, write_image
    from fdd_engine.render.materials import RenderError
    from fdd_engine.render.phong import PhongOptions, render_phong
    from fdd_engine.render.wireframe import WireframeOptions, render_wireframe

    out = Path(args.output)
    if out.suffix.lower() not in _OUT_EXTS:
        raise UsageError(f"-o {out}: the extension must be one of {', '.join(_OUT_EXTS)}")
    if not np.isfinite(args.time):
        raise UsageError(f"--time must be a finite number, got {args.time}")
    if args.spp is not None and args.spp < 1:
        raise UsageError(f"--spp must be >= 1, got {args.spp}")
    src = Path(args.file)
    scene = _load_scene(src)
    if isinstance(scene, int):
        return scene
    settings = scene.settings
    width, height = parse_size(args.size) if args.size else (settings.width, settings.height)
    shading = args.shading or settings.shading
    spp = args.spp if args.spp is not None else max(1, int(settings.spp))
    for name in args.trace:
        if scene.object(name) is None:
            raise UsageError(f"--trace: the scene has no object named '{name}'")

    try:
        import fdd_engine.time as time_layer

        evaluate_frame = time_layer.evaluate_frame
    except (ImportError, AttributeError):
        raise UsageError("the time layer (fdd_engine.time.evaluate_frame) is not available in this build"
                         ) from None
    eval_errors: tuple[type[BaseException], ...] = tuple(
        e for e in (getattr(time_layer, "EvalError", None),) if isinstance(e, type))
    try:
        frame = evaluate_frame(scene, float(args.time))
        if shading == "wireframe":
            traces = {name: _tracer(scene, name, time_layer) for name in args.trace}
            duration = settings.duration or getattr(time_layer, "scene_duration", lambda _s: 1.0)(scene)
            wopts = WireframeOptions(floor=args.floor, traces=traces, trace_samples=TRACE_SAMPLES,
                                     trace_span=(0.0, float(duration or 1.0)))
            image = render_wireframe(frame, width, height, wopts)
        else:
            opts = PhongOptions(spp=spp, falloff=args.falloff, base_dir=src.resolve().parent)
            image = render_phong(frame, width, height, opts)
    except RenderError as exc:
        print(f"fddc render: {exc}", file=sys.stderr)
        return 1
    except eval_errors as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    try:
        write_image(out, image)
    except (ImageError, OSError) as exc:
        raise UsageError(str(exc)) from None
    return 0


def _tracer(scene: Any, name: str, time_layer: Any) -> Any:
    """Times -> world origins of object `name` (its trace), evaluated through the time layer."""

    def positions(times: np.ndarray) -> np.ndarray:
        t = np.asarray(times, dtype=np.float64)
        arrays = time_layer.evaluate_objects(scene, [name], t)
        keep = arrays.exists[:, 0]
        return np.asarray(arrays.world[keep, 0, :3, 3], dtype=np.float64)

    return positions
