"""Point lights and their falloff.

A light is the origin of a `Light` object's CS; its radiant colour is colour × intensity. How that
arrives at a surface point is a function of the squared distance d², chosen by name (the kernel's
code in packed.FALLOFF_CODES): `none` (factor 1, the default: the thesis's model has no distance
term, so a scene looks the same whatever its scale) or `inverse-square` (1 / max(d², 1e-12), a
physical point light as Mitsuba's `point` emitter; kept for the cross-check).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["FALLOFFS", "PointLight", "point_lights"]

#: Light falloff names, in the order of their kernel codes.
FALLOFFS = ("none", "inverse-square")


@dataclass(frozen=True)
class PointLight:
    name: str
    position: Array
    radiance: Array
    """colour × intensity (linear RGB)."""


def point_lights(frame: FrameState) -> list[PointLight]:
    """The frame's existing lights in the world."""
    out = []
    for s in frame.lights():
        g = s.obj.geometry
        assert isinstance(g, ir.Light)
        rad = np.asarray(g.color, dtype=np.float64) * float(g.intensity)
        out.append(PointLight(s.obj.name, np.asarray(s.world, dtype=np.float64)[:3, 3].copy(), rad))
    return out
