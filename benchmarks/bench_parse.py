"""Parse throughput and edit latency of the language front end.

Cold: `fdd_lang.compile_text` (parse, lower, semantic checks) of a generated 10,000-line classic
scene, the way `fddc check` runs it, in lines per second; also with the fast paths off (every
statement through Lark). Incremental: an IncrementalParser holding a 2,000- and a 10,000-line
scene, the time from a one-line edit (a changed line, an inserted line) to its diagnostics.
Targets (docs/language.md section 7): cold >= 20,000 lines/s; edit <= 50 ms (2,000 lines),
<= 100 ms (10,000 lines). Prints what it measured; exits 0.

    .venv/bin/python -m benchmarks.bench_parse
"""

from __future__ import annotations

import os
import statistics
import time

from fdd_lang import compile_text
from fdd_lang.compiler import IncrementalParser

GENERATORS = (
    '"FDDObj.ReadSphere" 1',
    '"FDDObj.ReadCylinder" 1 0.5',
    '"FDDObj.ReadLight"',
    '"FDDObj.ReadPlane"',
)


def classic_scene(n: int) -> str:
    """n classic NEW lines like Figure 3.7's first (about 32 tokens each), all different."""
    lines = ["FDDScript.Bench"]
    for i in range(n):
        g = GENERATORS[i % len(GENERATORS)]
        lines.append(
            f'NEW {g} t( 0 0 C1 p {i % 50} {i % 7} 1 ) ( 5 7 C1 d "FDDDis.NewSalto" 1 0 0 {i % 3 + 1} ) '
            f"( 10 10 C1 p 1 {i % 97} 1.5 )"
        )
    return "\n".join(lines) + "\n~\n"


def _best(f, repeat: int) -> tuple[float, float]:
    """Best wall time and best CPU time of this process (the CPU time is fair on a busy machine)."""
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return min(wall), min(cpu)


def cold(n: int, repeat: int) -> None:
    text = classic_scene(n)
    wall, cpu = _best(lambda: compile_text(text, "bench.fdd"), repeat)
    print(
        f"cold compile_text, {n} classic lines: {wall * 1000:.0f} ms wall = {n / wall:,.0f} lines/s; "
        f"{cpu * 1000:.0f} ms CPU = {n / cpu:,.0f} lines/s"
    )
    wall, cpu = _best(lambda: IncrementalParser("bench.fdd", fast=False).update(text), 1)
    print(
        f"cold compile_text, fast paths off (all through Lark): {n / wall:,.0f} lines/s wall, "
        f"{n / cpu:,.0f} lines/s CPU"
    )


def edits(n: int, repeat: int) -> None:
    text = classic_scene(n)
    ip = IncrementalParser("bench.fdd")
    ip.update(text)
    lines = text.split("\n")
    changed: list[tuple[float, float]] = []
    inserted: list[tuple[float, float]] = []
    reparsed = lowered = 0
    for k in range(repeat):
        i = n // 2 + k
        edited = "\n".join(lines[:i] + [lines[i].replace("C1 p 1", "C1 p 2")] + lines[i + 1 :])
        changed.append(_best(lambda e=edited: ip.update(e), 1))
        reparsed, lowered = ip.stats.reparsed, ip.stats.lowered
        ip.update(text)
        grown = "\n".join(lines[:i] + ["# new line"] + lines[i:])
        inserted.append(_best(lambda g=grown: ip.update(g), 1))
        ip.update(text)

    def ms(xs: list[tuple[float, float]], k: int) -> str:
        return f"{statistics.median(x[k] for x in xs) * 1000:.1f}"

    print(
        f"edit in {n} lines: changed line {ms(changed, 0)} ms wall / {ms(changed, 1)} ms CPU "
        f"(re-parsed {reparsed}, re-lowered {lowered} statement); inserted line {ms(inserted, 0)} ms wall "
        f"/ {ms(inserted, 1)} ms CPU (median of {repeat})"
    )


def main() -> int:
    quick = os.environ.get("FDD_BENCH_QUICK")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {os.cpu_count()} cpus, load average {load:.1f}")
    cold(10_000 if not quick else 1_000, 3)
    edits(2_000, 5)
    edits(10_000 if not quick else 2_000, 5)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
