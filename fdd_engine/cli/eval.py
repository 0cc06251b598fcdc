"""`fddc eval`: world transforms of every declared object at one time, or over a frame range.

    fddc eval FILE --time T [--json]
    fddc eval FILE --frames A:B:N --out PATH.npz

FILE is FDD source, or the IR JSON that `fddc compile` writes (a `.json` file). The frame range
is sampled like a film (docs/engine.md): A and B inclusive, unless the scene is cyclic, where B is
left out so the film does not repeat its first frame.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from fdd_engine.atomic import atomic_target
from fdd_engine.cli import UsageError
from fdd_engine.cli.check import add_allow_root, allowed_roots
from fdd_engine.cli.common import check_output_file, finite_number, load_scene, parse_frames
from fdd_engine.time import EvalError, active_camera, ambient, evaluate_frames, frame_times
from fdd_engine.time.params import parameters_at
from fdd_lang import ir

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("eval", help="world transform of every object at a time or over frames",
                       description="Evaluate the scene: every declared object's world transform.")
    p.add_argument("file", metavar="FILE", help="an .fdd scene or the IR JSON of `fddc compile`")
    when = p.add_mutually_exclusive_group(required=True)
    when.add_argument("--time", metavar="T", help="one time, in seconds")
    when.add_argument("--frames", metavar="A:B:N", help="N frames from A to B seconds (needs --out)")
    p.add_argument("--json", action="store_true", help="with --time: print JSON instead of a table")
    p.add_argument("--out", metavar="PATH.npz", help="with --frames: where to write the arrays")
    add_allow_root(p)
    p.set_defaults(func=run)


def _kind_parent(scene: ir.Scene) -> dict[str, tuple[str, str | None]]:
    out: dict[str, tuple[str, str | None]] = {}
    for o in scene.objects:
        out.setdefault(o.name, (o.kind, o.parent.name if o.parent is not None else None))
    return out


def run(args: argparse.Namespace) -> int:
    if args.frames is not None:
        if args.out is None:
            raise UsageError("--frames needs --out PATH.npz")
        if args.json:
            raise UsageError("--json goes with --time; --frames writes arrays to --out")
        a, b, n = parse_frames(args.frames)
        _check_out(args.out)  # before any work
    else:
        if args.out is not None:
            raise UsageError("--out goes with --frames")
        t = finite_number(args.time, "--time")
    scene = load_scene(args.file, allowed_roots(args))
    if scene is None:
        return 1
    try:
        # overflow shows up as non-finite values, which _nonfinite reports by object: no numpy warnings
        with np.errstate(over="ignore", invalid="ignore"):
            if args.frames is not None:
                return _evaluate(args, scene, a, b, n)
            return _evaluate_at(args, scene, t)
    except EvalError as exc:
        print(f"{args.file}: {exc}", file=sys.stderr)
        return 1


def _nonfinite(arrays: object, path: str) -> str | None:
    """A message naming the first object whose world transform is not finite where it exists."""
    world = np.asarray(arrays.world)  # type: ignore[attr-defined]
    exists = np.asarray(arrays.exists, dtype=bool)  # type: ignore[attr-defined]
    bad = exists & ~np.isfinite(world).all(axis=(2, 3))
    if not bad.any():
        return None
    i, j = (int(k[0]) for k in np.nonzero(bad))
    t = float(arrays.times[i])  # type: ignore[attr-defined]
    return (f"{path}: object '{arrays.names[j]}' has a non-finite transform at t = {t:g} "  # type: ignore[attr-defined]
            "(a value in the scene overflows: NaN or infinity)")


def _evaluate(args: argparse.Namespace, scene: ir.Scene, a: float, b: float, n: int) -> int:
    arrays = evaluate_frames(scene, frame_times(a, b, n, scene.settings.cyclic))
    bad = _nonfinite(arrays, args.file)
    if bad is not None:
        print(bad, file=sys.stderr)
        return 1
    _write_npz(args.out, names=np.array(arrays.names, dtype=str), times=arrays.times,
               world=arrays.world, exists=arrays.exists)
    print(f"wrote {len(arrays.times)} frames x {len(arrays.names)} objects to {args.out}")
    return 0


def _evaluate_at(args: argparse.Namespace, scene: ir.Scene, t: float) -> int:
    arrays = evaluate_frames(scene, np.array([t]))
    bad = _nonfinite(arrays, args.file)
    if bad is not None:  # never print NaN, which is not JSON
        print(bad, file=sys.stderr)
        return 1
    info = _kind_parent(scene)
    camera = active_camera(scene, t)
    first = {o.name: o for o in reversed(scene.objects)}
    rows = []
    for j, name in enumerate(arrays.names):
        kind, parent = info[name]
        rows.append({"name": name, "kind": kind, "parent": parent, "exists": bool(arrays.exists[0, j]),
                     "matrix": arrays.world[0, j].tolist(), "params": parameters_at(first[name], t)})
    if args.json:
        print(json.dumps({"time": t, "camera": camera, "ambient": ambient(scene, t), "objects": rows},
                         allow_nan=False))
    else:
        _print_table(t, camera, rows)
    return 0


def _print_table(t: float, camera: str | None, rows: list[dict]) -> None:
    print(f"time {t:g} s   camera {camera if camera is not None else '(default)'}")
    w = max([len("object"), *(len(r["name"]) for r in rows)])
    print(f"{'object':<{w}}  {'kind':<9} {'parent':<12} exists  {'origin':<30} x axis")
    for r in rows:
        m = np.asarray(r["matrix"])
        origin = "(" + ", ".join(_num(v) for v in m[:3, 3]) + ")"
        xaxis = "(" + ", ".join(_num(v) for v in m[:3, 0]) + ")"
        exists = "yes" if r["exists"] else "no"
        print(f"{r['name']:<{w}}  {r['kind']:<9} {r['parent'] or '-':<12} {exists:<7} {origin:<30} {xaxis}")


def _num(v: float) -> str:
    """`v` to 4 significant digits, rounding-off noise such as 6.123e-17 (cos 90°) shown as 0."""
    x = round(float(v), 9)
    return f"{x + 0.0:.4g}"  # + 0.0: no "-0"


def _check_out(out: str) -> None:
    target = Path(out)
    if target.suffix != ".npz":
        raise UsageError(f"--out must end in .npz, got {out!r}")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"cannot write {out}: folder {folder} does not exist")
    check_output_file(target, "--out")


def _write_npz(out: str, **arrays: np.ndarray) -> None:
    target = Path(out)
    with atomic_target(target) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
