"""Whole-process rendering as a user runs it: `fddc render` against Mitsuba 3 rendering the scene that
`fddc mitsuba` exports, interleaved, medians, peak RSS (issue: renderer speed).

Run: .venv/bin/python -m benchmarks.bench_render_process [--quick] [--repeat 5]
     [--sizes 640x480:64,1600x1200:16,3840x2160:4] [--counts 100,1000,10000] [--count-size 640x480:16]
     [--variants llvm_ad_rgb,scalar_rgb] [--baseline DIR] [--json]
(also `python -m benchmarks.bench_render --whole-process ...`)

Scenes (written to a temporary folder): "four" is a plane, two spheres, a cylinder and two point
lights (shadows on); "spheres N" is N small spheres in a grid over a plane, the same two lights.
For each case the scene is exported once (`fddc mitsuba SCENE -o scene.xml --size --spp`, not timed),
then each command runs once untimed (Dr.Jit's cache, a baseline's Numba cache and the page cache
warm) and `--repeat` times timed, the commands interleaved run by run:

    ours      fddc render SCENE -o out.png --size WxH --spp N       (load, render, write PNG)
    VARIANT   mitsuba -m VARIANT -o out.exr scene.xml               (load, render, write EXR)
    before    PYTHONPATH=DIR python -m fdd_engine.cli render ...    (with --baseline DIR: another tree
              of this project, e.g. a checkout of main, to compare a change before and after; run
              with DIR/.venv/bin/python where that exists, since its dependencies may differ)

Each timing is the child's wall time (perf_counter around the process), its CPU time and its peak
RSS (os.wait4 ru_maxrss, the child alone). Reported: medians, and speed-up = median(theirs) /
median(ours) (targets: >= 1.5x llvm_ad_rgb and >= 5x scalar_rgb at the three sizes, >= 1x llvm with
100 / 1,000 / 10,000 spheres; RSS <= Mitsuba's). Ratios mean something only within one run, on one
machine: say which, and how loaded it was (the load average is printed).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

LIGHTS = """light lamp at (-3, -4, 6)
light fill2 at (3, -4, 4)
"""

FOUR = """scene { duration 1 size 320 240 spp 1 }
""" + LIGHTS + """plane floor size 8 8 { surface { at 0: color diffuse (0.7, 0.7, 0.7) } }
sphere ball radius 0.8 at (0, 0, 1) {
  surface { at 0: color diffuse (0.6, 0.2, 0.15) specular (0.3, 0.3, 0.3) exponent 40 }
}
sphere globe radius 0.5 at (-1, 1.8, 0.5) { surface { at 0: color diffuse (0.2, 0.3, 0.8) } }
cylinder can radius 0.4 height 1.2 at (1.5, 1.5, 0) { surface { at 0: color diffuse (0.2, 0.7, 0.3) } }
camera cam distance 1.5 magnification 1 { track { at 0: p (-6, -3, 3) l ball target } }
"""

TARGETS = {"llvm_ad_rgb": 1.5, "scalar_rgb": 5.0}
COUNT_TARGETS = {"llvm_ad_rgb": 1.0}


def spheres_scene(n: int) -> str:
    """n spheres of radius 0.4·spacing in a square grid over a plane, seen from above at an angle."""
    side = math.ceil(math.sqrt(n))
    spacing = 8.0 / side
    lines = ["scene { duration 1 size 320 240 spp 1 }", LIGHTS.strip(),
             "plane floor size 10 10 { surface { at 0: color diffuse (0.7, 0.7, 0.7) } }"]
    for i in range(n):
        x = (i % side - (side - 1) / 2) * spacing
        y = (i // side - (side - 1) / 2) * spacing
        lines.append(f"sphere s{i} radius {0.4 * spacing:.4f} at ({x:.4f}, {y:.4f}, {0.4 * spacing:.4f}) "
                     "{ surface { at 0: color diffuse (0.8, 0.3, 0.2) } }")
    lines.append("camera cam distance 1.5 magnification 1 { track { at 0: p (-9, -6, 7) l floor target } }")
    return "\n".join(lines) + "\n"


@dataclass
class Runs:
    wall: list[float] = field(default_factory=list)
    cpu: list[float] = field(default_factory=list)
    rss: list[int] = field(default_factory=list)
    error: str | None = None

    def median(self) -> float:
        return statistics.median(self.wall)


def run_once(cmd: list[str], cwd: Path, env: dict[str, str] | None = None
             ) -> tuple[float, float, int, str | None]:
    """(wall s, CPU s, peak RSS bytes, error or None) of one child process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    assert proc.stderr is not None
    err = proc.stderr.read()
    proc.stderr.close()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    problem = None
    if proc.returncode != 0:
        tail = [ln for ln in err.decode(errors="replace").splitlines() if ln.strip()]
        problem = f"exit {proc.returncode}: {tail[-1] if tail else 'no output'}"
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024, problem


def _tool(name: str) -> str:
    here = Path(sys.executable).parent / name
    found = str(here) if here.exists() else shutil.which(name)
    if found is None:
        raise SystemExit(f"bench_render_process: '{name}' not found beside {sys.executable} or on PATH")
    return found


def bench_case(label: str, scene_text: str, size: tuple[int, int], spp: int, variants: list[str],
               repeat: int, work: Path, baseline: Path | None = None) -> dict[str, Runs]:
    folder = work / label.replace(" ", "_")
    folder.mkdir()
    (folder / "scene.fdd").write_text(scene_text)
    w, h = size
    fddc = _tool("fddc")
    subprocess.run([fddc, "mitsuba", "scene.fdd", "-o", "scene.xml", "--size", f"{w}x{h}", "--spp", str(spp)],
                   cwd=folder, check=True, capture_output=True)
    cmds = {"ours": [fddc, "render", "scene.fdd", "-o", "out.png", "--size", f"{w}x{h}", "--spp", str(spp)]}
    envs: dict[str, dict[str, str] | None] = {"ours": None}
    if baseline is not None:
        # the baseline's own environment where it has one: its dependencies may differ from ours
        own = baseline / ".venv" / "bin" / "python"
        python = str(own) if own.exists() else sys.executable
        cmds["before"] = [python, "-m", "fdd_engine.cli", *cmds["ours"][1:]]
        envs["before"] = {**os.environ, "PYTHONPATH": str(baseline)}
    for v in variants:
        cmds[v] = [_tool("mitsuba"), "-m", v, "-o", f"out-{v}.exr", "scene.xml"]
    runs = {name: Runs() for name in cmds}
    for name, cmd in cmds.items():  # warm-up: caches, page cache
        runs[name].error = run_once(cmd, folder, envs.get(name))[3]
    for _ in range(repeat):
        for name, cmd in cmds.items():
            if runs[name].error:
                continue
            wall, cpu, rss, err = run_once(cmd, folder, envs.get(name))
            if err:
                runs[name].error = err
                continue
            runs[name].wall.append(wall)
            runs[name].cpu.append(cpu)
            runs[name].rss.append(rss)
    return runs


def report(label: str, runs: dict[str, Runs], targets: dict[str, float]) -> dict[str, object]:
    ours = runs["ours"]
    row: dict[str, object] = {"case": label}
    if ours.error:
        print(f"  {label:<26} ours failed: {ours.error}", flush=True)
        return {**row, "error": ours.error}
    parts = [f"ours {ours.median():6.2f} s, {max(ours.rss) / 2**20:5.0f} MiB"]
    row["ours"] = {"wall_s": ours.median(), "cpu_s": statistics.median(ours.cpu),
                   "rss_mib": max(ours.rss) / 2**20}
    for name, r in runs.items():
        if name == "ours":
            continue
        if r.error:
            parts.append(f"{name}: {r.error}")
            continue
        speed = r.median() / ours.median()
        need = None if name == "before" else targets.get(name)
        verdict = "" if need is None else (" met" if speed >= need else f" NOT met (>= {need:g}x)")
        rss_ok = "<=" if max(ours.rss) <= max(r.rss) else ">"
        parts.append(f"{name} {r.median():6.2f} s, {max(r.rss) / 2**20:5.0f} MiB: {speed:5.2f}x{verdict}, "
                     f"RSS {rss_ok}")
        row[name] = {"wall_s": r.median(), "cpu_s": statistics.median(r.cpu), "rss_mib": max(r.rss) / 2**20,
                     "speedup": speed}
    print(f"  {label:<26} " + "; ".join(parts), flush=True)
    return row


def _pairs(text: str) -> list[tuple[tuple[int, int], int]]:
    out = []
    for item in [t for t in text.split(",") if t]:
        size, spp = item.split(":")
        w, h = (int(v) for v in size.lower().split("x"))
        out.append(((w, h), int(spp)))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--sizes", default="640x480:64,1600x1200:16,3840x2160:4")
    ap.add_argument("--counts", default="100,1000,10000")
    ap.add_argument("--count-size", default="640x480:16")
    ap.add_argument("--variants", default="llvm_ad_rgb,scalar_rgb")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="640x480:16 and 100 spheres, 3 runs, llvm only")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="another tree of this project to time as 'before', interleaved")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.counts, args.repeat, args.variants = "640x480:16", "100", 3, "llvm_ad_rgb"
    variants = [v for v in args.variants.split(",") if v]
    print(f"bench_render_process: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; medians of "
          f"{args.repeat} interleaved runs; speed-up = Mitsuba's wall time / ours", flush=True)
    rows = []
    with tempfile.TemporaryDirectory(prefix="fdd-bench-") as tmp:
        work = Path(tmp)
        for size, spp in _pairs(args.sizes):
            label = f"four {size[0]}x{size[1]} spp {spp}"
            runs = bench_case(label, FOUR, size, spp, variants, args.repeat, work, args.baseline)
            rows.append(report(label, runs, TARGETS))
        (csize, cspp), = _pairs(args.count_size)
        for n in [int(c) for c in args.counts.split(",") if c]:
            label = f"spheres {n} {csize[0]}x{csize[1]} spp {cspp}"
            runs = bench_case(label, spheres_scene(n), csize, cspp, variants, args.repeat, work,
                              args.baseline)
            rows.append(report(label, runs, COUNT_TARGETS))
    print(f"  load average after: {os.getloadavg()[0]:.2f}", flush=True)
    if args.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
