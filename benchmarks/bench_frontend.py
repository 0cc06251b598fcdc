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
        [--variants extended,...] [--baseline /other/tree/.venv/bin/fddc]

`--baseline` times another tree's `fddc` (and, in process, its venv's python) interleaved with
ours and USD, for before/after figures from one run.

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
    """One measured run: wall seconds and the child's CPU seconds."""

    __slots__ = ("wall", "cpu")

    def __init__(self, wall: float, cpu: float) -> None:
        self.wall, self.cpu = wall, cpu


def run_process(cmd: list[str]) -> Run:
    """Run a command to its end; its own wall and CPU time (os.wait4), not that of earlier children."""
    with tempfile.TemporaryFile() as err, open(os.devnull, "wb") as null:
        t = time.perf_counter()
        pid = os.posix_spawn(
            cmd[0], cmd, os.environ, file_actions=[(os.POSIX_SPAWN_DUP2, null.fileno(), 1),
                                                   (os.POSIX_SPAWN_DUP2, err.fileno(), 2)]
        )
        _, status, ru = os.wait4(pid, 0)
        wall = time.perf_counter() - t
        err.seek(0)
        text = err.read().decode(errors="replace")
    code = os.waitstatus_to_exitcode(status)
    if code not in (0, 1) or "Traceback" in text:
        raise RuntimeError(f"{' '.join(cmd)} failed ({code}): {text[-2000:]}")
    return Run(wall, ru.ru_utime + ru.ru_stime)


# `fddc ARGS` in this interpreter, then its peak resident memory (VmHWM belongs to the memory map made
# at exec, unlike ru_maxrss, which keeps the spawning parent's pages counted during the spawn).
_PEAK_PROBE = """
import sys
from fdd_engine.cli import main
rc = main(sys.argv[1:])
with open("/proc/self/status") as f:
    hwm = next(line for line in f if line.startswith("VmHWM:"))
sys.stderr.write("\\n" + hwm)
sys.exit(rc)
"""


def peak_rss(*args: str) -> int | None:
    """Peak RSS in bytes of `fddc ARGS` (Linux only; None elsewhere)."""
    if not os.path.exists("/proc/self/status"):
        return None
    p = subprocess.run([sys.executable, "-c", _PEAK_PROBE, *args], capture_output=True, text=True)
    return int(p.stderr.strip().splitlines()[-1].split()[1]) * 1024


def fddc(*args: str) -> list[str]:
    return [_FDDC, *args] if os.path.exists(_FDDC) else [sys.executable, "-m", "fdd_engine.cli", *args]


# fdd_lang.compile_file timed in this interpreter, or (with its __main__) in the baseline's.
_FDD_TIMER = """
import sys, time

def timed(path):
    from fdd_lang import compile_file

    t, c = time.perf_counter(), time.process_time()
    r = compile_file(path)
    dt, dc = time.perf_counter() - t, time.process_time() - c
    if not r.ok or r.diagnostics:
        raise RuntimeError(f"{path}: the generated scene has diagnostics: {r.diagnostics[:3]}")
    return dt, dc

if __name__ == "__main__":
    timed(sys.argv[1])  # warm, as the benchmark's own process is after its first size
    print(*timed(sys.argv[1]))
"""


def in_process_fdd(path: str) -> tuple[float, float]:
    """(wall, CPU) seconds of fdd_lang.compile_file: parse, lower and check."""
    ns: dict = {"__name__": "bench_fdd"}
    exec(_FDD_TIMER, ns)  # the same timer the baseline's interpreter runs
    return ns["timed"](path)


def in_process_baseline(python: str, path: str) -> tuple[float, float]:
    """(wall, CPU) seconds of compile_file in the baseline's own interpreter, timed on a second run
    (modules, caches and the heap warm, as they are in this process)."""
    # run outside this tree: `python -c` puts the working folder first on sys.path, where this
    # tree's fdd_lang would be imported instead of the baseline's
    p = subprocess.run([python, "-c", _FDD_TIMER, path], capture_output=True, text=True, check=True,
                       cwd=os.path.dirname(os.path.abspath(path)))
    w, c = p.stdout.split()
    return float(w), float(c)


_usd_read: Callable[[str], tuple[int, int]] | None = None


def in_process_usd(path: str) -> tuple[float, float]:
    """(wall, CPU) seconds of Stage.Open and the traversal."""
    global _usd_read
    if _usd_read is None:
        ns: dict = {"__name__": "bench_usd"}
        exec(_USD_READER, ns)  # the same reader the subprocess runs
        _usd_read = ns["read"]
    t, c = time.perf_counter(), time.process_time()
    _usd_read(path)
    return time.perf_counter() - t, time.process_time() - c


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


def bench(
    sizes: list[int], repeat: int, variants: list[str], folder: str, baseline: str | None = None
) -> None:
    usd = have_usd()
    print(f"USD reader: {'usd-core ' + _usd_version() if usd else 'not installed (pip install -e .[bench])'}")
    one = os.path.join(folder, "one.fdd")
    with open(one, "w", encoding="utf-8") as f:
        f.write("sphere s radius 1\n")
    floor = peak_rss("check", one)  # the interpreter and the modules a check loads
    print(
        "times in s, medians; 'x USD' = USD's time / ours (>= 1: at least as fast as USD), by wall clock"
        " and by CPU time; RSS/obj = (peak RSS - that of a one-line check) / objects"
    )
    header = (
        f"{'scene':<12} {'objects':>7} {'lines':>7} | whole: {'fddc':>6} {'cpu':>6} {'lines/s':>8} "
        f"{'obj/s':>7} {'USD':>6} {'cpu':>5} {'x USD':>5} {'cpu':>5} | in-proc: {'ours':>6} {'cpu':>6} "
        f"{'obj/s':>7} {'USD':>6} {'cpu':>5} {'x USD':>5} {'cpu':>5} | {'RSS/obj':>8}"
    )
    for name in variants:
        dialect, kw = VARIANTS[name]
        series: dict[str, list[float]] = {"whole": [], "cpu": [], "in": []}
        print()
        print(header)
        for n in sizes:
            path = os.path.join(folder, f"{name}-{n}.fdd")
            text = extended_scene(n, **kw) if dialect == "extended" else classic_scene(n, **kw)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            lines = text.count("\n")
            upath = os.path.join(folder, f"{name}-{n}.usda")
            with_usd = usd and dialect == "extended"
            if with_usd:
                with open(upath, "w", encoding="utf-8") as f:
                    f.write(usda_scene(n, **kw))
            runs: dict[str, list[Run]] = {"ours": [], "usd": [], "base": []}
            ins: dict[str, list[tuple[float, float]]] = {"ours": [], "usd": [], "base": []}
            order = ["ours", "usd"] + (["base"] if baseline else [])
            for r in range(repeat):  # interleaved, rotating which goes first
                for who in order[r % len(order) :] + order[: r % len(order)]:
                    if who == "base":
                        assert baseline is not None
                        runs["base"].append(run_process([baseline, "check", path]))
                        ins["base"].append(
                            in_process_baseline(os.path.join(os.path.dirname(baseline), "python"), path)
                        )
                    elif who == "ours":
                        runs["ours"].append(run_process(fddc("check", path)))
                        ins["ours"].append(in_process_fdd(path))
                    elif with_usd:
                        runs["usd"].append(run_process([sys.executable, "-c", _USD_READER, upath]))
                        ins["usd"].append(in_process_usd(upath))
            w = _med([x.wall for x in runs["ours"]])
            c = _med([x.cpu for x in runs["ours"]])
            iw = _med([x[0] for x in ins["ours"]])
            ic = _med([x[1] for x in ins["ours"]])
            rss = peak_rss("check", path)
            per_object = "-" if rss is None or floor is None else f"{(rss - floor) / n / 1024:6.1f}KB"
            series["whole"].append(w)
            series["cpu"].append(c)
            series["in"].append(ic)
            if with_usd:
                uw = _med([x.wall for x in runs["usd"]])
                uc = _med([x.cpu for x in runs["usd"]])
                uiw = _med([x[0] for x in ins["usd"]])
                uic = _med([x[1] for x in ins["usd"]])
                whole_usd = f"{uw:6.2f} {uc:5.2f} {uw / w:5.2f} {uc / c:5.2f}"
                in_usd = f"{uiw:6.3f} {uic:5.3f} {uiw / iw:5.2f} {uic / ic:5.2f}"
            else:
                whole_usd = f"{'-':>6} {'-':>5} {'-':>5} {'-':>5}"
                in_usd = f"{'-':>6} {'-':>5} {'-':>5} {'-':>5}"
            print(
                f"{name:<12} {n:>7} {lines:>7} | whole: {w:6.2f} {c:6.2f} {lines / w:8,.0f} {n / w:7,.0f} "
                f"{whole_usd} | in-proc: {iw:6.3f} {ic:6.3f} {n / iw:7,.0f} {in_usd} | {per_object}",
                flush=True,
            )
            if baseline:
                bw, bc = _med([x.wall for x in runs["base"]]), _med([x.cpu for x in runs["base"]])
                bic = _med([x[1] for x in ins["base"]])
                print(
                    f"{'':<12} {'':>7} {'':>7} | baseline: fddc {bw:6.2f} s, CPU {bc:6.2f} s (ours "
                    f"{bc / c:4.2f}x as fast); in process CPU {bic:6.3f} s (ours {bic / ic:4.2f}x)",
                    flush=True,
                )
        if len(sizes) > 1:
            print(
                f"{name}: log-log slope of time over size: whole process "
                f"{_slope(sizes, series['whole']):.2f} (CPU {_slope(sizes, series['cpu']):.2f}), "
                f"in process CPU {_slope(sizes, series['in']):.2f}"
            )


def startup(repeat: int, folder: str, baseline: str | None = None) -> None:
    one = os.path.join(folder, "one.fdd")
    with open(one, "w", encoding="utf-8") as f:
        f.write("sphere s radius 1\n")
    runs: dict[str, list[Run]] = {"check": [], "help": [], "python": [], "base check": [], "base help": []}
    for _ in range(repeat):
        runs["python"].append(run_process([sys.executable, "-c", "pass"]))
        runs["check"].append(run_process(fddc("check", one)))
        runs["help"].append(run_process(fddc("--help")))
        if baseline:
            runs["base check"].append(run_process([baseline, "check", one]))
            runs["base help"].append(run_process([baseline, "--help"]))
    print()
    labels = {"check": "fddc check one-line.fdd", "help": "fddc --help", "python": "python -c pass"}
    if baseline:
        labels.update({"base check": "baseline check one-line", "base help": "baseline --help"})
    for k, label in labels.items():
        w, c = _med([x.wall for x in runs[k]]), _med([x.cpu for x in runs[k]])
        target = "  (target 0.25 s)" if k in ("check", "help") else ""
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
    ap.add_argument("--baseline", metavar="FDDC",
                    help="another tree's fddc (its venv's python beside it), timed interleaved with ours")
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
        startup(max(args.repeat, 5), folder, args.baseline)
        bench(sizes, args.repeat, variants, folder, args.baseline)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
