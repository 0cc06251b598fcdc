"""An evaluated frame: what the renderers and exporters consume.

The time layer (`fdd_engine.time`) produces it from (IR, t); renderers never look at tracks.
All matrices are 4x4 float64, object CS -> world; columns 0-2 are the basis vectors, column 3 the
origin (docs/engine.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd_lang import ir


@dataclass(frozen=True)
class SurfaceBlend:
    """A surface at time t: `a` blended with `b` by weight `w` for b (thesis 2.23-2.25).

    Colour-to-colour interpolation is done explicitly by the time layer (then b is None, w = 0);
    texture and picture states are blended per hit point by the renderer.
    """

    a: ir.SurfaceState
    b: ir.SurfaceState | None = None
    w: float = 0.0


@dataclass(frozen=True)
class ObjectState:
    obj: ir.Object
    """The object at this frame's time: its geometry holds each parameter track's value at t
    (fdd_engine.time.params), so a consumer reads sizes, colours and intensities here, never tracks."""
    world: np.ndarray
    exists: bool
    surface: SurfaceBlend


@dataclass(frozen=True)
class FrameState:
    time: float
    objects: tuple[ObjectState, ...]
    camera: ObjectState
    """The active camera (cut list); a synthesized default camera when the scene has none."""
    ambient: tuple[float, float, float]
    """The ambient light at this frame's time (the scene's `ambient` track, else its setting)."""
    settings: ir.Settings

    def lights(self) -> list[ObjectState]:
        return [o for o in self.objects if o.exists and o.obj.kind == "light"]
