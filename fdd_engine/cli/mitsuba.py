"""`fddc mitsuba FILE --time T [--size WxH] [--spp N] -o OUT.xml`: the frame at T as a Mitsuba 3 scene.

Writes OUT.xml and, when the scene needs them, its resource files (baked textures, curve points,
meshes) in OUT_files/ beside it (docs/mitsuba.md). FILE is an .fdd scene or the IR JSON that
`fddc compile` writes. Exit codes: 0 ok, 1 errors in the input (diagnostics printed), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

from fdd_engine.cli import UsageError

_SIZE = re.compile(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$")
MAX_SIDE = 16384


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("mitsuba", help="export one frame as a Mitsuba 3 scene",
                       description="Write the scene at time T as Mitsuba 3 XML (resources beside it).")
    p.add_argument("file", metavar="FILE", help="scene (.fdd) or compiled IR (.json)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.xml", help="scene file to write")
    p.add_argument("--time", type=float, default=0.0, metavar="T", help="scene time in seconds (default 0)")
    p.add_argument("--size", default=None, metavar="WxH", help="film size (default: the scene's setting)")
    p.add_argument("--spp", type=int, default=None, metavar="N",
                   help="samples per pixel (default: the scene's)")
    p.add_argument("--integrator", default="direct", help="Mitsuba integrator plugin (default direct)")
    p.add_argument("--rfilter", choices=("box", "gaussian"), default="box",
                   help="film reconstruction filter (default box)")
    p.add_argument("--ambient", action="store_true",
                   help="export the scene's ambient colour as a constant environment emitter")
    p.set_defaults(func=run)


def parse_size(text: str) -> tuple[int, int]:
    m = _SIZE.match(text)
    if not m:
        raise UsageError(f"--size: expected WxH such as 640x480, got '{text}'")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise UsageError(f"--size: width and height must be in 1..{MAX_SIDE}, got {w}x{h}")
    return w, h


def _diagnostic_line(d: Any) -> str:
    sp = d.span
    return f"{sp.file}:{sp.start.line + 1}:{sp.start.character + 1}: {d.severity}: {d.code}: {d.message}"


def load_scene(path: Path) -> Any:
    """The checked scene, or an exit code (1) after printing the diagnostics."""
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
        raise UsageError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if isinstance(result, tuple):
        scene, diagnostics = result[0], result[1]
    else:
        scene, diagnostics = getattr(result, "scene", None), getattr(result, "diagnostics", ())
    for d in diagnostics:
        print(_diagnostic_line(d), file=sys.stderr)
    if scene is None or any(getattr(d, "is_error", False) for d in diagnostics):
        return 1
    return scene


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    if out.suffix.lower() != ".xml":
        raise UsageError(f"-o {out}: the output must be an .xml file")
    if not math.isfinite(args.time):
        raise UsageError(f"--time must be a finite number, got {args.time}")
    if args.spp is not None and args.spp < 1:
        raise UsageError(f"--spp must be >= 1, got {args.spp}")
    size = parse_size(args.size) if args.size else None
    src = Path(args.file)
    scene = load_scene(src)
    if isinstance(scene, int):
        return scene
    try:
        import fdd_engine.time as time_layer

        evaluate_frame = time_layer.evaluate_frame
    except (ImportError, AttributeError):
        raise UsageError("the time layer (fdd_engine.time.evaluate_frame) is not available in this build"
                         ) from None
    eval_errors = tuple(e for e in (getattr(time_layer, "EvalError", None),) if isinstance(e, type))
    from fdd_engine.export.mitsuba import ExportError, write_xml

    try:
        frame = evaluate_frame(scene, float(args.time))
    except eval_errors as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    try:
        export = write_xml(frame, out, size=size, spp=args.spp, integrator=args.integrator,
                           rfilter=args.rfilter, ambient=args.ambient, base_dir=src.resolve().parent)
    except OSError as exc:
        raise UsageError(f"-o {out}: cannot write: {exc.strerror or exc}") from None
    except ExportError as exc:  # carries its own position
        print(f"fddc mitsuba: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    for note in export.notes:
        print(f"fddc mitsuba: note: {note}", file=sys.stderr)
    return 0
