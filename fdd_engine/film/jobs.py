"""Picklable per-frame render functions: what a worker process or a Dask worker runs for one frame.

A film job is `render_one(scene, t) -> (H, W, C) linear float image`. It must be a module-level
function (or a functools.partial of one) so that spawn/forkserver pools and Dask can ship it by
reference; closures and lambdas cannot cross a process boundary.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["WORKER_PRELOAD", "render_scene_frame", "scene_renderer"]

#: What render_scene_frame imports when it first runs; a process pool imports these once, in its
#: forkserver, so that its workers start warm (render_film._preload_for).
WORKER_PRELOAD = ("fdd_engine.time", "fdd_engine.render.phong", "fdd_engine.render.wireframe")


def render_scene_frame(scene: Any, t: float, *, shading: str, width: int, height: int, spp: int = 1,
                       falloff: str = "none", base_dir: str | None = None,
                       floor: bool = False) -> NDArray[np.float32]:
    """The scene at time t with the in-engine renderers (fdd_engine.render), as `fddc render` draws it."""
    from fdd_engine.time import evaluate_frame

    frame = evaluate_frame(scene, float(t))
    if shading == "wireframe":
        from fdd_engine.render.wireframe import WireframeOptions, render_wireframe

        return render_wireframe(frame, width, height, WireframeOptions(floor=floor))
    from fdd_engine.render.phong import PhongOptions, render_phong

    opts = PhongOptions(spp=spp, falloff=falloff, base_dir=Path(base_dir) if base_dir else None)
    return render_phong(frame, width, height, opts)


def scene_renderer(*, shading: str, width: int, height: int, spp: int = 1, falloff: str = "none",
                   base_dir: str | Path | None = None, floor: bool = False) -> functools.partial[Any]:
    """A picklable `render_one` for render_film with these settings fixed."""
    return functools.partial(render_scene_frame, shading=shading, width=int(width), height=int(height),
                             spp=int(spp), falloff=falloff,
                             base_dir=str(base_dir) if base_dir is not None else None, floor=floor)
