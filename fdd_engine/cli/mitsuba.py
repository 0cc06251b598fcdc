"""`fddc mitsuba FILE (--time T | --frames A:B:N) [--size WxH] [--spp N] -o OUT`: Mitsuba 3 scenes.

With --time (default 0) it writes the frame at T as OUT.xml and, when the scene needs them, its
resource files (baked textures, curve points, meshes) in OUT_files/ beside it. With --frames it
writes a film: one XML per frame, OUT being a pattern (out/%04d.xml) or a folder
(OUT/frame_%04d.xml), every frame with the sensor of its cut-list camera, all frames sharing one
resource folder (docs/mitsuba.md, "Films"). FILE is an .fdd scene or the IR JSON that
`fddc compile` writes. Exit codes: 0 ok, 1 errors in the input (diagnostics printed), 2 usage or I/O.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from fdd_engine.cli import UsageError
from fdd_engine.cli.check import add_allow_root, allowed_roots
from fdd_engine.cli.common import check_output_file, check_output_folder, load_scene, parse_frames, parse_size
from fdd_engine.export.mitsuba_nodes import INTEGRATORS
from fdd_engine.time import EvalError, evaluate_frame, evaluate_frame_states, frame_times


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("mitsuba", help="export a frame or a film as Mitsuba 3 scenes",
                       description="Write the scene at time T (or a film of frames) as Mitsuba 3 XML, "
                                   "resources beside it.")
    p.add_argument("file", metavar="FILE", help="scene (.fdd) or compiled IR (.json)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="scene file to write (OUT.xml); with --frames a pattern (out/%%04d.xml) or a folder")
    p.add_argument("--time", type=float, default=None, metavar="T",
                   help="scene time in seconds (default 0)")
    p.add_argument("--frames", default=None, metavar="A:B:N",
                   help="a film: N frames from time A to B, one XML each (sampled as `fddc render` does)")
    p.add_argument("--size", default=None, metavar="WxH", help="film size (default: the scene's setting)")
    p.add_argument("--spp", type=int, default=None, metavar="N",
                   help="samples per pixel (default: the scene's)")
    p.add_argument("--integrator", default="direct", choices=INTEGRATORS,
                   help="Mitsuba integrator plugin (default direct)")
    p.add_argument("--rfilter", choices=("box", "gaussian"), default="box",
                   help="film reconstruction filter (default box)")
    p.add_argument("--ambient", action="store_true",
                   help="export the scene's ambient colour as a constant environment emitter")
    p.add_argument("--physical", action="store_true",
                   help="point lights as the raw physical model (intensity c*I W/sr: 1/pi and inverse-square "
                        "falloff, much darker than the in-engine image); by default each light is scaled so "
                        "the scene looks as bright as in-engine (docs/mitsuba.md, Radiometry)")
    add_allow_root(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.time is not None and args.frames is not None:
        raise UsageError("give either --time or --frames, not both")
    if args.time is not None and not math.isfinite(args.time):
        raise UsageError(f"--time must be a finite number, got {args.time}")
    if args.spp is not None and args.spp < 1:
        raise UsageError(f"--spp must be >= 1, got {args.spp}")
    size = parse_size(args.size) if args.size else None
    if args.frames is not None:
        return _run_film(args, size)
    out = Path(args.output)
    if out.suffix.lower() != ".xml":
        raise UsageError(f"-o {out}: the output must be an .xml file")
    check_output_file(out)
    src = Path(args.file)
    scene = load_scene(src, allowed_roots(args))
    if scene is None:
        return 1
    from fdd_engine.export.mitsuba import ExportError, write_xml

    try:
        frame = evaluate_frame(scene, float(args.time if args.time is not None else 0.0))
    except EvalError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    try:
        export = write_xml(frame, out, size=size, spp=args.spp, integrator=args.integrator,
                           rfilter=args.rfilter, ambient=args.ambient, base_dir=src.resolve().parent,
                           lights=_lights(args))
    except OSError as exc:
        raise UsageError(f"-o {out}: cannot write: {exc.strerror or exc}") from None
    except ExportError as exc:  # carries its own position
        print(f"fddc mitsuba: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    _print_notes(export.notes)
    return 0


def _run_film(args: argparse.Namespace, size: tuple[int, int] | None) -> int:
    from fdd_engine.export.mitsuba import ExportError
    from fdd_engine.export.mitsuba_film import OutputError, write_film, xml_pattern

    start, end, n = parse_frames(args.frames)
    try:
        pattern = xml_pattern(args.output)  # refuse a bad OUT before compiling anything
    except OutputError as exc:
        raise UsageError(f"-o: {exc}") from None
    check_output_folder(Path(pattern).parent)
    src = Path(args.file)
    scene = load_scene(src, allowed_roots(args))
    if scene is None:
        return 1
    try:
        frames = evaluate_frame_states(scene, frame_times(start, end, n, bool(scene.settings.cyclic)))
    except EvalError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    try:
        film = write_film(frames, args.output, size=size, spp=args.spp, integrator=args.integrator,
                          rfilter=args.rfilter, ambient=args.ambient, base_dir=src.resolve().parent,
                           lights=_lights(args))
    except OutputError as exc:
        raise UsageError(f"-o: {exc}") from None
    except OSError as exc:
        raise UsageError(f"-o {args.output}: cannot write: {exc.strerror or exc}") from None
    except ExportError as exc:
        print(f"fddc mitsuba: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"{src}: {exc}", file=sys.stderr)
        return 1
    _print_notes(film.notes)
    print(f"wrote {len(film.paths)} frames: {film.paths[0]} .. {film.paths[-1]} "
          f"({len(film.resources)} shared resource files in {film.resources_dir})", file=sys.stderr)
    return 0


def _lights(args: argparse.Namespace) -> str:
    return "physical" if args.physical else "matched"


def _print_notes(notes: list[str]) -> None:
    for note in notes:
        print(f"fddc mitsuba: note: {note}", file=sys.stderr)
