"""How long semantic checks take on big scenes, and how that grows (target: a 10,000-line scene in
well under 100 ms, linear growth).

Run: .venv/bin/python -m benchmarks.bench_checks
The scene is built as IR directly (one object per line of state, about four lines per object in
the extended language), so parsing time is not counted.
"""

from __future__ import annotations

import gc
import time

from fdd_lang import checks, graph, ir
from fdd_lang.span import Span


def _span(line: int) -> Span:
    return Span.of("bench.fdd", line, 0, line, 20)


def build(lines: int) -> ir.Scene:
    """About `lines` lines: keys, spheres positioned by keys and aiming at the previous sphere,
    children of a rig, a camera and cuts."""
    objs: list[ir.Object] = [ir.Object("sun", ir.Light(), track=(ir.ATState(0, 0, position=ir.PointPosition(
        (0, 0, 10), _span(0)), span=_span(0)),), span=_span(0), name_span=_span(0))]
    line = 1
    i = 0
    while line < lines:
        k = f"k{i}"
        objs.append(ir.Object(k, ir.Key(), track=(ir.ATState(0, 0, position=ir.PointPosition(
            (i, 0, 1), _span(line)), span=_span(line)),), span=_span(line), name_span=_span(line)))
        line += 1
        track = tuple(ir.ATState(
            5 * j, 5 * j + 2, position=ir.RefPosition(ir.Ref(k, _span(line + j)), _span(line + j)),
            look_at=ir.LookAt(ir.Ref(f"s{i - 1}" if i else "sun", _span(line + j)), span=_span(line + j)),
            displacements=(ir.Displacement("wheel", (0, 0, 1, 1), span=_span(line + j)),),
            span=_span(line + j)) for j in range(3))
        surface = (ir.SurfaceState(0, 1, span=_span(line + 3)),)
        objs.append(ir.Object(f"s{i}", ir.Sphere(1), parent=ir.Ref(k, _span(line)), track=track,
                              surface=surface, span=_span(line), name_span=_span(line)))
        line += 4
        i += 1
    cam_state = ir.ATState(0, 0, position=ir.PointPosition((-5, 0, 2)), look_at=ir.LookAt(ir.Ref("s0")))
    objs.append(ir.Object("cam", ir.Camera(), track=(cam_state,)))
    cuts = tuple(ir.Cut(float(c), ir.Ref("cam")) for c in range(10))
    return ir.Scene(objects=tuple(objs), cuts=cuts, settings=ir.Settings(duration=100.0))


def best(fn, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        gc.collect()  # do not charge the builder's garbage to the run
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def traverse(s: ir.Scene) -> int:
    """Baseline: touch every state once, doing nothing (memory traffic alone)."""
    return sum(1 for o in s.objects for st in o.track if st.position is not None and st.span is not None)


def main() -> None:
    results = {}
    for lines in (10_000, 20_000):
        s = build(lines)
        check = best(lambda s=s: checks.check_scene(s))
        order = best(lambda s=s: graph.evaluation_order(s))
        base = best(lambda s=s: traverse(s))
        results[lines] = (check, base)
        n_diag = len(checks.check_scene(s))
        print(f"{lines:>6} lines, {len(s.objects):>5} objects: check_scene {check * 1e3:7.2f} ms, "
              f"evaluation_order {order * 1e3:6.2f} ms, bare traversal {base * 1e3:5.2f} ms "
              f"({n_diag} diagnostics)")
    ratio = results[20_000][0] / results[10_000][0]
    base_ratio = results[20_000][1] / results[10_000][1]
    print(f"20k/10k time ratio: check_scene {ratio:.2f}, bare traversal {base_ratio:.2f} "
          "(2.0 = linear; above 2 the caches are the cause when the traversal grows alike)")


if __name__ == "__main__":
    main()
