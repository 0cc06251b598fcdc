"""`fddc mitsuba FILE --time T [--size WxH] [--spp N] -o OUT.xml`: the frame at T as a Mitsuba 3 scene.

Writes OUT.xml and, when the scene needs them, its resource files (baked textures, curve points,
meshes) in OUT_files/ beside it (docs/mitsuba.md). FILE is an .fdd scene or the IR JSON that
`fddc compile` writes. Exit codes: 0 ok, 1 errors in the input (diagnostics printed), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from fdd_engine.cli import UsageError
from fdd_engine.cli.common import load_scene, parse_size
from fdd_engine.time import EvalError, evaluate_frame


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
    if scene is None:
        return 1
    from fdd_engine.export.mitsuba import ExportError, write_xml

    try:
        frame = evaluate_frame(scene, float(args.time))
    except EvalError as exc:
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
