"""Frames built by hand, without a scene file or the time layer: for tests, benchmarks and previews.

`look_at` places a camera the thesis's way (+x toward the target, +z as close to `up` as possible).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fdd_engine.frame import FrameState, ObjectState, SurfaceBlend
from fdd_engine.space import at
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["camera_state", "frame", "look_at", "state"]


def look_at(eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 0.0, 1.0)) -> Array:
    """A rigid world matrix whose origin is `eye`, x axis toward `target` and z axis up-ish.

    Note: for a thesis camera the *eye* is at (-d, 0, 0) of this CS; use `camera_state` to put the
    eye itself at a point."""
    e = np.asarray(eye, dtype=np.float64)
    x = np.asarray(target, dtype=np.float64) - e
    x /= np.linalg.norm(x)
    u = np.asarray(up, dtype=np.float64)
    y = np.cross(u, x)
    if np.linalg.norm(y) < 1e-12:
        y = np.cross((0.0, 1.0, 0.0) if abs(x[1]) < 0.9 else (1.0, 0.0, 0.0), x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    return at.from_basis(x, y, z, e)


def state(name: str, geometry: ir.Geometry, world: ArrayLike | None = None,
          surface: ir.SurfaceState | SurfaceBlend | None = None, exists: bool = True,
          position: ArrayLike | None = None) -> ObjectState:
    """An object at `world` (or translated to `position`) with the given surface (default grey)."""
    if world is None:
        world = at.translation(position if position is not None else (0.0, 0.0, 0.0))
    if surface is None:
        surface = ir.DEFAULT_SURFACE
    blend = surface if isinstance(surface, SurfaceBlend) else SurfaceBlend(surface)
    return ObjectState(ir.Object(name, geometry), np.asarray(world, dtype=np.float64), exists, blend)


def camera_state(eye: ArrayLike, target: ArrayLike, distance: float = 1.0, magnification: float = 1.0,
                 up: ArrayLike = (0.0, 0.0, 1.0), name: str = "camera") -> ObjectState:
    """A camera whose eye (not its CS origin) is at `eye`, looking at `target`."""
    e = np.asarray(eye, dtype=np.float64)
    w = look_at(e, target, up)
    w[:3, 3] = e + distance * w[:3, 0]  # CS origin d in front of the eye
    return state(name, ir.Camera(distance, magnification), w)


def frame(objects: Sequence[ObjectState], camera: ObjectState, ambient: ArrayLike = (0.1, 0.1, 0.1),
          time: float = 0.0, settings: ir.Settings | None = None) -> FrameState:
    amb = tuple(float(a) for a in np.asarray(ambient, dtype=np.float64))
    return FrameState(time, tuple(objects), camera, (amb[0], amb[1], amb[2]), settings or ir.Settings())
