"""Warming a long-lived render worker: import the renderers (and map the C kernel) once, at worker
start, instead of during the first film's first frame.

A Dask worker started as `dask worker --preload fdd_engine.film.warm tcp://HOST:8786` (or a
`LocalCluster(..., preload=["fdd_engine.film.warm"])`) runs `dask_setup` before it takes tasks, so
the first film it renders does not pay its imports per worker (docs/film.md). Not needed by the
process pool: its workers fork from the parent or from a server that imported the same modules.
"""

from __future__ import annotations

from typing import Any

__all__ = ["WARM_SCENE", "dask_setup", "warm_up"]

#: A scene with one of each kind the renderers draw, small enough to render in milliseconds.
WARM_SCENE = """scene { duration 1 size 8 6 }
light sun at (-4, 2, 6)
sphere ball radius 1
cylinder post radius 0.3 height 2 at (1, -1.5, 0) { surface { at 0: texture chessboard scale 2 } }
plane floor size 4 4
camera cam distance 2 magnification 2 { track { at 0: p (-6, 0, 3) l ball target } }
"""


def warm_up() -> None:
    """Render WARM_SCENE with the phong renderer on one thread (as a film task does) and the wireframe
    renderer, and encode it as a film frame is."""
    from fdd_engine.film.output import encode_frame
    from fdd_engine.render.phong import PhongOptions, render_phong
    from fdd_engine.render.threads import render_threads
    from fdd_engine.render.wireframe import WireframeOptions, render_wireframe
    from fdd_engine.time import evaluate_frame
    from fdd_lang import compile_text

    result = compile_text(WARM_SCENE, "<warm-up>")
    if not result.ok:  # pragma: no cover - the scene above is checked by the tests
        raise RuntimeError(f"the warm-up scene does not compile: {[d.message for d in result.diagnostics]}")
    frame = evaluate_frame(result.scene, 0.5)
    with render_threads(1):  # as a film task renders (render_film.render_jobs)
        encode_frame(render_phong(frame, 8, 6, PhongOptions()), ".png")
    encode_frame(render_wireframe(frame, 8, 6, WireframeOptions()), ".png")


def dask_setup(worker: Any) -> None:
    """Dask's preload hook (`--preload fdd_engine.film.warm`): warm the worker before it takes tasks."""
    warm_up()
