"""Compile every render kernel once into Numba's on-disk cache (`make jit-warm`, part of `make setup`).

A fresh clone has no cached machine code, and the first render would compile the kernels for a
minute or more of CPU. Run here once, at setup, every later process (the first `fddc render`
included) loads them from the cache in milliseconds. `python -m fdd_engine.render.warm` prints what
it compiled and how long it took.
"""

from __future__ import annotations

import sys
import time

import numpy as np

__all__ = ["warm_kernels"]


def _frame():  # type: ignore[no-untyped-def]
    """One of every drawable kind (fdd_engine.shapes), a textured and a blended surface, two lights."""
    from fdd_engine.frame import SurfaceBlend
    from fdd_engine.render import handmade as hm
    from fdd_engine.shapes import MODULES
    from fdd_lang import ir

    tex = ir.SurfaceState(0.0, 0.0, kind="texture", texture="chessboard", specular=(0.3, 0.3, 0.3))
    plain = ir.SurfaceState(0.0, 0.0, diffuse=(0.7, 0.2, 0.1))
    examples = [g for m in MODULES for g in m.EXAMPLES]
    objs = [hm.state(f"{g.kind}{i}", g, position=(0.0, 1.5 * i - 3.0, 0.0),
                     surface=SurfaceBlend(tex, plain, 0.4) if i % 2 else tex) for i, g in enumerate(examples)]
    objs += [hm.state("key", ir.Light((1.0, 0.95, 0.9), 0.9), position=(-3, -4, 6)),
             hm.state("fill", ir.Light((0.5, 0.6, 1.0), 0.5), position=(4, -2, 3))]
    cam = hm.camera_state((-7.0, -2.0, 3.5), (0.0, 0.0, 0.5), distance=1.2, magnification=0.6)
    return hm.frame(objs, cam, ambient=(0.1, 0.1, 0.12))


def warm_kernels() -> list[str]:
    """Run every compiled function once (both variants, parallel and one-thread kernels, the array
    forms of textures and ray queries); the names of what ran."""
    import numba

    from fdd_engine.render.phong import PhongOptions, render_phong
    from fdd_engine.render.textures import evaluate_texture, sample_bilinear
    from fdd_engine.render.threads import numba_threads

    frame = _frame()
    done = []
    for variant in ("fast", "reference"):
        render_phong(frame, 8, 6, PhongOptions(spp=4, variant=variant))
        done.append(f"render_kernel ({variant})")
        if numba.get_num_threads() > 1:
            with numba_threads(1):
                render_phong(frame, 8, 6, PhongOptions(spp=4, variant=variant))
            done.append(f"render_kernel_serial ({variant})")
    uv = np.full((2, 2), 0.25)
    evaluate_texture("chessboard", uv, np.zeros((2, 3)))
    sample_bilinear(np.zeros((2, 2, 3)), uv)
    done.append("textures (arrays)")
    return done


def main() -> int:
    start = time.perf_counter()
    cpu = time.process_time()
    names = warm_kernels()
    print(f"jit-warm: {', '.join(names)} ready in {time.perf_counter() - start:.1f} s "
          f"({time.process_time() - cpu:.1f} CPU-s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
