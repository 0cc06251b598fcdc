"""How bright the exported point lights are: the raw physical model, or matched to the in-engine look.

The in-engine Phong default lights a diffuse surface with L = kd·c·I·cosθ: no 1/π and no distance
falloff. Mitsuba's `point` emitter of intensity c·I gives L = kd/π·c·I·cosθ/r². Exported as is
("physical", what the cross-check compares against its matched in-engine mode), a scene lit from a
few metres away renders ~100× darker in Mitsuba than in the preview. "matched" (the default of
`fddc mitsuba`) multiplies each light's intensity by π·r̄², r̄² being the mean squared distance from
the light to the origins of the frame's visible shapes: a surface at that distance looks as it does
in-engine, nearer ones brighter and farther ones darker (Mitsuba keeps its inverse-square law and
shadows). docs/mitsuba.md, "Radiometry".
"""

from __future__ import annotations

import math

import numpy as np

from fdd_engine.frame import FrameState
from fdd_lang import ir

__all__ = ["LIGHT_MODELS", "light_scale"]

#: The values `build_scene(lights=…)` and `fddc mitsuba` accept.
LIGHT_MODELS = ("matched", "physical")

_SHAPES = (ir.Sphere, ir.Cylinder, ir.Plane, ir.HermiteCurve, ir.BSplineCurve, ir.ParabolaChain)


def light_scale(frame: FrameState, position: np.ndarray, model: str) -> float:
    """The factor on the intensity of a point light at `position` (world) under `model`."""
    if model == "physical":
        return 1.0
    if model != "matched":
        raise ValueError(f"unknown light model {model!r} (one of {', '.join(LIGHT_MODELS)})")
    centres = [np.asarray(s.world, dtype=np.float64).reshape(4, 4)[:3, 3] for s in frame.objects
               if s.exists and s is not frame.camera and isinstance(s.obj.geometry, _SHAPES)]
    if not centres:
        return math.pi  # nothing to light: only the 1/π differs
    d2 = np.sum((np.asarray(centres) - np.asarray(position, dtype=np.float64)) ** 2, axis=1)
    r2 = float(np.mean(d2))
    return math.pi * max(r2, 1e-12)
