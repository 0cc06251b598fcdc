"""Front-end speed: `fddc check` of generated scenes against OpenUSD's `.usda` reader on the same scene.

Scenes (issue 10): N objects, each `sphere oI radius R { track { at T: p (x, y, z) d rotate((ax, ay,
az), deg) } }` with 4 states (8 lines an object); variants with and without a hierarchy (`in oP`, a
4-ary tree) and with and without the displacement; the classic dialect's equivalent (`NEW
"FDDObj.ReadSphere" R t( ... )`, a salto of the same axis in place of the rotation; classic objects
have no parents, so no hierarchy). The same scene as a `.usda` stage: the same prim hierarchy, a
`xformOp:translate` and (with displacements) a `xformOp:orient` time sample per state, read by
`Usd.Stage.Open` plus a traversal that reads every prim's xform ops at every sample.

Printed per scene and size: whole process (`fddc check FILE` against `python -c <usd reader> FILE`)
and in process (`fdd_lang.compile_file` against Stage.Open + traversal), lines/s and objects/s, the
ratio USD time / our time (>= 1 means we are at least as fast), the peak RSS per object of the whole
process, and the log-log slope of time over the sizes (1 = linear). Then start-up: `fddc check` of a
one-line file and `fddc --help`, target 0.25 s. Times are medians of interleaved runs (wall clock;
the CPU time of the child is printed too, fairer on a shared machine).

    .venv/bin/python -m benchmarks.bench_frontend [--sizes 1000,10000] [--huge] [--repeat 3]

`--huge` adds 100,000 objects (slow). USD needs `pip install -e '.[bench]'` (usd-core); without it
only our numbers are printed. Exits 0.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_FDDC = os.path.join(os.path.dirname(sys.executable), "fddc")

# ----------------------------------------------------------------------------------------- scenes


def _parent(i: int) -> int:
    """The 4-ary tree of the hierarchy variant: object i > 0 lives in object (i - 1) // 4."""
    return (i - 1) // 4


def _state(i: int, k: int) -> tuple[tuple[float, float, float], tuple[int, int, int], int]:
    """Position, rotation axis and angle (degrees) of object i's state k."""
    return ((i % 50) + k, (i % 13) * 0.5, k * 0.25 + 1), (k % 2, (k + 1) % 2, 1), (i * 7 + k * 30) % 360


def extended_scene(n: int, *, hierarchy: bool = False, displacements: bool = True) -> str:
    """n spheres of 8 lines each (a light first, so that the scene checks without warnings)."""
    out = ["light sun at (0, 0, 20)"]
    for i in range(n):
        parent = f" in o{_parent(i)}" if hierarchy and i else ""
        out.append(f"sphere o{i} radius {0.5 + (i % 7) * 0.1:g}{parent} {{")
        out.append("  track {")
        for k in range(4):
            (x, y, z), (ax, ay, az), deg = _state(i, k)
            d = f" d rotate(({ax}, {ay}, {az}), {deg})" if displacements else ""
            out.append(f"    at {k}: p ({x:g}, {y:g}, {z:g}){d}")
        out.append("  }")
        out.append("}")
    return "\n".join(out) + "\n"


def classic_scene(n: int, *, displacements: bool = True) -> str:
    """The classic equivalent: one NEW line an object, 4 states (a salto for the rotation)."""
    out = ["FDDScript.Bench", 'NEW "FDDObj.ReadLight" t( 0 0 C1 p 0 0 20 )']
    for i in range(n):
        states = []
        for k in range(4):
            (x, y, z), (ax, ay, az), deg = _state(i, k)
            d = f' d "FDDDis.NewSalto" {ax} {ay} {az} {deg / 360:g}' if displacements else ""
            states.append(f"( {k} {k} C1 p {x:g} {y:g} {z:g}{d} )")
        out.append(f'NEW "FDDObj.ReadSphere" {0.5 + (i % 7) * 0.1:g} t' + " ".join(states))
    return "\n".join(out) + "\n~\n"


def usda_scene(n: int, *, hierarchy: bool = False, displacements: bool = True) -> str:
    """The extended scene as a USD stage: the same prims, parents and time samples."""
    kids: list[list[int]] = [[] for _ in range(n)]
    roots = []
    for i in range(n):
        if hierarchy and i:
            kids[_parent(i)].append(i)
        else:
            roots.append(i)
    out = ["#usda 1.0", "(", '    defaultPrim = "World"', ")", "", 'def Xform "World"', "{"]
    out.append('    def SphereLight "sun"')
    out.append("    {")
    out.append("        double3 xformOp:translate = (0, 0, 20)")
    out.append('        uniform token[] xformOpOrder = ["xformOp:translate"]')
    out.append("    }")
    stack = [(r, 1, False) for r in reversed(roots)]
    while stack:  # depth first, closing each prim after its children
        i, depth, close = stack.pop()
        pad = "    " * depth
        if close:
            out.append(f"{pad}}}")
            continue
        out.append(f'{pad}def Sphere "o{i}"')
        out.append(f"{pad}{{")
        out.append(f"{pad}    double radius = {0.5 + (i % 7) * 0.1:g}")
        translate, orient = [], []
        for k in range(4):
            (x, y, z), axis, deg = _state(i, k)
            translate.append(f"{k}: ({x:g}, {y:g}, {z:g})")
            norm = math.sqrt(sum(a * a for a in axis))
            h = math.radians(deg) / 2
            s = math.sin(h) / norm
            q = (math.cos(h), axis[0] * s, axis[1] * s, axis[2] * s)
            orient.append(f"{k}: ({', '.join(f'{v:.7g}' for v in q)})")
        out.append(f"{pad}    double3 xformOp:translate.timeSamples = {{ {', '.join(translate)} }}")
        order = '"xformOp:translate"'
        if displacements:
            out.append(f"{pad}    quatf xformOp:orient.timeSamples = {{ {', '.join(orient)} }}")
            order += ', "xformOp:orient"'
        out.append(f"{pad}    uniform token[] xformOpOrder = [{order}]")
        stack.append((i, depth, True))
        stack.extend((c, depth + 1, False) for c in reversed(kids[i]))
    out.append("}")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------------------- readers

_USD_READER = """
import sys
from pxr import Usd, UsdGeom

def read(path):
    stage = Usd.Stage.Open(path)
    prims = samples = 0
    for prim in stage.Traverse():
        for op in UsdGeom.Xformable(prim).GetOrderedXformOps():
            times = op.GetTimeSamples()
            for t in times:
                op.Get(t)
            samples += len(times) or (op.Get() is not None)
        prims += 1
    return prims, samples

if __name__ == "__main__":
    read(sys.argv[1])
"""


def have_usd() -> bool:
    try:
        import pxr.Usd  # noqa: F401
    except ImportError:
        return False
    return True


class Run:
    """One measured run: wall seconds, the child's CPU seconds, its peak RSS in bytes."""

    __slots__ = ("wall", "cpu", "rss")

    def __init__(self, wall: float, cpu: float, rss: int) -> None:
        self.wall, self.cpu, self.rss = wall, cpu, rss


def run_process(cmd: list[str]) -> Run:
    """Run a command to its end; its own resource use (os.wait4), not that of earlier children."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    err = p.stderr.read().decode(errors="replace") if p.stderr else ""
    if p.stderr:
        p.stderr.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode not in (0, 1) or "Traceback" in err:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {err[-2000:]}")
    return Run(wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss * 1024)


def fddc(*args: str) -> list[str]:
    return [_FDDC, *args] if os.path.exists(_FDDC) else [sys.executable, "-m", "fdd_engine.cli", *args]


def in_process_fdd(path: str) -> float:
    from fdd_lang import compile_file

    t = time.perf_counter()
    r = compile_file(path)
    dt = time.perf_counter() - t
    if not r.ok:
        raise RuntimeError(f"{path}: the generated scene has errors: {r.diagnostics[:3]}")
    return dt


_usd_read: Callable[[str], tuple[int, int]] | None = None


def in_process_usd(path: str) -> float:
    global _usd_read
    if _usd_read is None:
        ns: dict = {"__name__": "bench_usd"}
        exec(_USD_READER, ns)  # the same reader the subprocess runs
        _usd_read = ns["read"]
    t = time.perf_counter()
    _usd_read(path)
    return time.perf_counter() - t


# ----------------------------------------------------------------------------------------- report


def _slope(sizes: list[int], times: list[float]) -> float:
    """Least-squares slope of log(time) over log(size): 1 is linear growth."""
    if len(sizes) < 2:
        return float("nan")
    xs = [math.log(s) for s in sizes]
    ys = [math.log(t) for t in times]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sum((x - mx) ** 2 for x in xs)


def _med(xs: list[float]) -> float:
    return statistics.median(xs)


VARIANTS: dict[str, tuple[str, dict]] = {
    "extended": ("extended", {"hierarchy": False, "displacements": True}),
    "extended+in": ("extended", {"hierarchy": True, "displacements": True}),
    "extended-d": ("extended", {"hierarchy": False, "displacements": False}),
    "classic": ("classic", {"displacements": True}),
}


def bench(sizes: list[int], repeat: int, variants: list[str], folder: str) -> None:
    usd = have_usd()
    print(f"USD reader: {'usd-core ' + _usd_version() if usd else 'not installed (pip install -e .[bench])'}")
    base = run_process(fddc("--help"))  # warms the file cache; a baseline RSS below
    one = os.path.join(folder, "one.fdd")
    with open(one, "w", encoding="utf-8") as f:
        f.write("sphere s radius 1\n")
    floor = min(run_process(fddc("check", one)).rss for _ in range(2))
    del base
    header = (
        f"{'scene':<12} {'objects':>7} {'lines':>7} | {'fddc s':>7} {'cpu s':>6} {'lines/s':>9} {'obj/s':>8} "
        f"{'USD s':>6} {'USD/us':>6} | {'in-proc s':>9} {'obj/s':>8} {'USD s':>6} {'USD/us':>6} | "
        f"{'RSS/obj':>8}"
    )
    for name in variants:
        dialect, kw = VARIANTS[name]
        whole_ours: list[float] = []
        inproc_ours: list[float] = []
        print()
        print(header)
        for n in sizes:
            path = os.path.join(folder, f"{name}-{n}.fdd")
            text = extended_scene(n, **kw) if dialect == "extended" else classic_scene(n, **kw)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            lines = text.count("\n")
            upath = os.path.join(folder, f"{name}-{n}.usda")
            if usd and dialect == "extended":
                with open(upath, "w", encoding="utf-8") as f:
                    f.write(usda_scene(n, **kw))
            runs: dict[str, list[Run]] = {"ours": [], "usd": []}
            ins: dict[str, list[float]] = {"ours": [], "usd": []}
            for r in range(repeat):  # interleaved, alternating which goes first
                order = ["ours", "usd"] if r % 2 == 0 else ["usd", "ours"]
                for who in order:
                    if who == "ours":
                        runs["ours"].append(run_process(fddc("check", path)))
                        ins["ours"].append(in_process_fdd(path))
                    elif usd and dialect == "extended":
                        runs["usd"].append(run_process([sys.executable, "-c", _USD_READER, upath]))
                        ins["usd"].append(in_process_usd(upath))
            w = _med([x.wall for x in runs["ours"]])
            c = _med([x.cpu for x in runs["ours"]])
            rss = max(x.rss for x in runs["ours"])
            i = _med(ins["ours"])
            whole_ours.append(w)
            inproc_ours.append(i)
            if runs["usd"]:
                uw = _med([x.wall for x in runs["usd"]])
                ui = _med(ins["usd"])
                usd_cols = (f"{uw:6.2f} {uw / w:6.2f}", f"{ui:6.2f} {ui / i:6.2f}")
            else:
                usd_cols = (f"{'-':>6} {'-':>6}", f"{'-':>6} {'-':>6}")
            print(
                f"{name:<12} {n:>7} {lines:>7} | {w:7.2f} {c:6.2f} {lines / w:9,.0f} {n / w:8,.0f} "
                f"{usd_cols[0]} | {i:9.3f} {n / i:8,.0f} {usd_cols[1]} | "
                f"{max(rss - floor, 0) / n / 1024:6.1f}KB",
                flush=True,
            )
        if len(sizes) > 1:
            print(
                f"{name}: log-log slope of time over size: whole process {_slope(sizes, whole_ours):.2f}, "
                f"in process {_slope(sizes, inproc_ours):.2f}"
            )


def startup(repeat: int, folder: str) -> None:
    one = os.path.join(folder, "one.fdd")
    with open(one, "w", encoding="utf-8") as f:
        f.write("sphere s radius 1\n")
    runs: dict[str, list[Run]] = {"check": [], "help": [], "python": []}
    for _ in range(repeat):
        runs["python"].append(run_process([sys.executable, "-c", "pass"]))
        runs["check"].append(run_process(fddc("check", one)))
        runs["help"].append(run_process(fddc("--help")))
    print()
    labels = {"check": "fddc check one-line.fdd", "help": "fddc --help", "python": "python -c pass"}
    for k, label in labels.items():
        w, c = _med([x.wall for x in runs[k]]), _med([x.cpu for x in runs[k]])
        target = "  (target 0.25 s)" if k != "python" else ""
        print(f"start-up: {label:<24} {w:.3f} s wall, {c:.3f} s CPU{target}")


def _usd_version() -> str:
    from pxr import Usd

    return ".".join(str(v) for v in Usd.GetVersion())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1000,10000", help="object counts (default 1000,10000)")
    ap.add_argument("--huge", action="store_true", help="add 100,000 objects (slow)")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved runs per measurement (median)")
    ap.add_argument("--variants", default=",".join(VARIANTS), help=f"of {', '.join(VARIANTS)}")
    args = ap.parse_args([] if argv is None and __name__ != "__main__" else argv)
    if os.environ.get("FDD_BENCH_QUICK"):
        args.sizes, args.repeat = "300,1000", 1
    sizes = [int(s) for s in args.sizes.split(",")] + ([100_000] if args.huge else [])
    variants = args.variants.split(",")
    unknown = set(variants) - set(VARIANTS)
    if unknown:
        ap.error(f"unknown variants {sorted(unknown)}")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {os.cpu_count()} cpus, load average {load:.1f} (shared: compare ratios within a run)")
    with tempfile.TemporaryDirectory(prefix="fdd-bench-") as folder:
        startup(max(args.repeat, 5), folder)
        bench(sizes, args.repeat, variants, folder)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
