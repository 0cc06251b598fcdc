"""Peak memory of a 3840x2160 Phong frame (target: under 2 GB), per kernel variant, each in a fresh
process.

Run: .venv/bin/python -m benchmarks.bench_render_memory [--size 3840x2160] [--spp 1]
     [--engines fast,reference]

Each variant renders the bench_render scene in its own child process; the parent collects the child's
peak resident set size with os.wait4 (ru_maxrss, the child alone), so interpreter, numpy and
compiled-kernel memory all count. The output image alone is W·H·3 float32 (about 100 MB at 4K); the
kernel needs one pixel's samples per thread beyond it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LIMIT_BYTES = 2_000_000_000


def _child(engine: str, w: int, h: int, spp: int) -> None:
    import resource

    from benchmarks.bench_render import build
    from fdd_engine.render.phong import PhongOptions, render_phong

    t0 = time.perf_counter()
    img = render_phong(build(), w, h, PhongOptions(spp=spp, variant=engine))
    wall = time.perf_counter() - t0
    peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"engine": engine, "wall_s": wall, "self_peak_kb": peak_kb, "mean": float(img.mean()),
                      "shape": list(img.shape)}))


def measure(engine: str, w: int, h: int, spp: int) -> tuple[int, dict[str, object] | None, str]:
    """(peak RSS of the child in bytes, its JSON report or None, its stderr tail)."""
    root = str(Path(__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    cmd = [sys.executable, "-m", "benchmarks.bench_render_memory", "--child", engine, "--size", f"{w}x{h}",
           "--spp", str(spp)]
    with tempfile.TemporaryFile(mode="w+") as err_file:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err_file, text=True, env=env, cwd=root)
        assert proc.stdout is not None
        out = proc.stdout.read()
        proc.stdout.close()
        _, status, usage = os.wait4(proc.pid, 0)  # this child's own rusage, not all children's
        proc.returncode = os.waitstatus_to_exitcode(status)
        err_file.seek(0)
        err = err_file.read()
    lines = [ln for ln in out.splitlines() if ln.startswith("{")]
    report = json.loads(lines[-1]) if lines and proc.returncode == 0 else None
    peak = usage.ru_maxrss * 1024  # kilobytes on Linux
    return peak, report, (err.strip().splitlines() or [""])[-1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--size", default="3840x2160")
    ap.add_argument("--spp", type=int, default=1)
    ap.add_argument("--engines", default="fast,reference")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    if args.child:
        _child(args.child, w, h, args.spp)
        return 0
    print(f"bench_render_memory: phong {w}x{h} spp {args.spp}; limit {LIMIT_BYTES / 1e9:.0f} GB "
          f"({LIMIT_BYTES / 2**20:.0f} MiB)", flush=True)
    status = 0
    for engine in [e for e in args.engines.split(",") if e]:
        peak, report, err = measure(engine, w, h, args.spp)
        if report is None:
            print(f"  {engine:<6} failed: {err}", flush=True)
            status = 1
            continue
        ok = peak < LIMIT_BYTES
        status = status or (0 if ok else 1)
        print(f"  {engine:<6} peak RSS {peak / 2**20:8.1f} MiB ({'under' if ok else 'OVER'} the limit), "
              f"render {report['wall_s']:.2f} s, image {report['shape']}", flush=True)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
