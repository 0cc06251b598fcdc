"""How fast the time layer evaluates frame ranges (targets: >= 1,000,000 object-frames/s for keyed
objects with displacements; per-object-frame cost within 2x between positioning chains of depth 1
and depth 16). Also: parented objects that aim at targets (the cases an evaluation group of one
used to take alone), and one object at one time after an edit (what the language server asks).

Run: .venv/bin/python -m benchmarks.bench_eval
Scenes are built as IR directly, so parsing is not counted. Each figure is the best of a few runs;
rates use CPU time (time.process_time) because the machine may be shared, with wall time beside.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable

import numpy as np

from fdd_engine.time import evaluate_frame, evaluate_frames, evaluate_objects, frame_times
from fdd_lang import ir


def _p(x: float, y: float, z: float) -> ir.PointPosition:
    return ir.PointPosition((float(x), float(y), float(z)))


def _d(kind: str, *params: float) -> ir.Displacement:
    return ir.Displacement(kind, tuple(float(p) for p in params))  # type: ignore[arg-type]


def keyed(objects: int, keys: int = 100) -> ir.Scene:
    """`objects` spheres travelling between keys, with a wheel and a salto on the way and a growing
    translation at the end: five states, three interpolations, four displacements per object."""
    objs = [ir.Object(f"k{i}", ir.Key(), track=(ir.ATState(0, 0, position=_p(i % 10, i // 10, 0)),))
            for i in range(keys)]
    for i in range(objects):
        a, b = f"k{i % keys}", f"k{(7 * i + 3) % keys}"
        track = (
            ir.ATState(0, 0, position=ir.RefPosition(ir.Ref(a))),
            ir.ATState(2, 6, displacements=(_d("wheel", 0, 0, 1, 1), _d("salto", 1, 0, 0, 1))),
            ir.ATState(8, 8, "C0", position=ir.RefPosition(ir.Ref(b))),
            ir.ATState(9, 11, position=_p(i % 7, 3, 1), displacements=(_d("translation", 0, 0, 2),
                                                                        _d("rotate", 0, 1, 0, 30))),
        )
        objs.append(ir.Object(f"s{i}", ir.Sphere(0.5), track=track))
    return ir.Scene(objects=tuple(objs), settings=ir.Settings(duration=12.0))


def chains(depth: int, total: int) -> ir.Scene:
    """total // depth chains; object k of a chain is positioned by object k - 1 (`p NAME`) with a
    displacement, so every object needs its predecessor at its own interpolation borders."""
    objs: list[ir.Object] = []
    for c in range(total // depth):
        prev = f"root{c}"
        objs.append(ir.Object(prev, ir.Key(), track=(ir.ATState(0, 0, position=_p(c, 0, 0)),
                                                      ir.ATState(10, 10, position=_p(c, 5, 2)))))
        for k in range(depth):
            name = f"c{c}_{k}"
            ref = ir.RefPosition(ir.Ref(prev))
            track = (ir.ATState(0, 1, position=ref, displacements=(_d("translation", 0, 0, 1),)),
                     ir.ATState(3, 6, position=ref, displacements=(_d("wheel", 0, 0, 1, 0.5),)),
                     ir.ATState(8, 9, position=ref, displacements=(_d("translation", 1, 0, 0),)))
            objs.append(ir.Object(name, ir.Sphere(0.2), track=track))
            prev = name
    return ir.Scene(objects=tuple(objs), settings=ir.Settings(duration=10.0))


def aiming(objects: int, keys: int = 10) -> ir.Scene:
    """`objects` cameras, each the child of one of `keys` turning keys, travelling between two points
    of its parent's CS while looking at another key: a parent, a look-at and two interpolations."""
    spin = (_d("wheel", 0, 0, 1, 0.1),)
    objs = [ir.Object(f"k{i}", ir.Key(),
                      track=(ir.ATState(0, 12, position=_p(10 * i, 0, 0), displacements=spin),))
            for i in range(keys)]
    for i in range(objects):
        look = ir.LookAt(ir.Ref(f"k{(i + 1) % keys}"))
        track = (ir.ATState(0, 2, position=_p(i % 5, 1, 2), look_at=look),
                 ir.ATState(5, 6, position=_p(-1, i % 3, 4), look_at=look),
                 ir.ATState(9, 9, "C0", position=_p(2, 2, i % 4), look_at=look))
        objs.append(ir.Object(f"c{i}", ir.Camera(), parent=ir.Ref(f"k{i % keys}"), track=track))
    return ir.Scene(objects=tuple(objs), settings=ir.Settings(duration=12.0))


def best(fn: Callable[[], object], repeat: int = 3) -> tuple[float, float]:
    """(CPU seconds, wall seconds), each the best of `repeat` runs."""
    cpu, wall = [], []
    for _ in range(repeat):
        gc.collect()
        c0, w0 = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return min(cpu), min(wall)


def main() -> None:
    frames = 1000
    times = frame_times(0.0, 12.0, frames, False)
    for objects in (100, 1000):
        scene = keyed(objects)
        t, wall = best(lambda scene=scene: evaluate_frames(scene, times))
        total = len(scene.objects)
        rate, rate_all = objects * frames / t / 1e6, total * frames / t / 1e6
        print(f"keyed, {objects:>5} objects + 100 keys x {frames} frames: {t:6.3f} s CPU "
              f"({wall:6.3f} s wall) = {rate:5.2f} M object-frames/s ({rate_all:5.2f} M counting keys)")
    scene = keyed(1000)
    t1, w1 = best(lambda: evaluate_frame(scene, 7.0))
    print(f"one frame of that scene (evaluate_frame, with its default camera): {t1 * 1e3:6.1f} ms CPU "
          f"({w1 * 1e3:6.1f} ms wall)")
    one = np.array([7.0])
    t1, w1 = best(lambda: evaluate_objects(scene, ["s500"], one))
    t2, _ = best(lambda: evaluate_frames(scene, one))
    print(f"one object of that scene at one time (evaluate_objects, what it reads included): "
          f"{t1 * 1e3:6.1f} ms CPU ({w1 * 1e3:6.1f} ms wall); every object at that time {t2 * 1e3:6.1f} ms")
    for objects in (100, 1000):
        scene = aiming(objects)
        t, wall = best(lambda scene=scene: evaluate_frames(scene, times))
        print(f"aiming, {objects:>5} parented cameras x {frames} frames: {t:6.3f} s CPU "
              f"({wall:6.3f} s wall) = {objects * frames / t / 1e6:5.2f} M object-frames/s")

    total, frames = 256, 500
    times = frame_times(0.0, 10.0, frames, False)
    base = base_link = None
    for depth in (1, 2, 4, 8, 16, 32):
        scene = chains(depth, total)
        n = len(scene.objects)
        links = (total // depth) * depth
        t, _ = best(lambda scene=scene: evaluate_frames(scene, times))
        per, per_link = t / (n * frames), t / (links * frames)
        base, base_link = base or per, base_link or per_link
        print(f"chain depth {depth:>2}: {n:>3} objects ({links} links + root keys) x {frames} frames "
              f"{t:6.3f} s CPU: {per * 1e6:5.3f} us per object-frame ({per / base:4.2f}x depth 1), "
              f"{per_link * 1e6:5.3f} us per link-frame ({per_link / base_link:4.2f}x)")
    scene = chains(16, 16)
    check = evaluate_frames(scene, np.array([9.0]))
    dx = check.world[0, -1, 0, 3] - check.world[0, 0, 0, 3]
    print(f"(sanity: at t = 9 the 16th link of a chain is {dx:.3f} along x from its root; expected 16.000)")


if __name__ == "__main__":
    main()
