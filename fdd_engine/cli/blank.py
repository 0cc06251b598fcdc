"""Why a rendered frame is empty: a black (or one-colour) image is never silent.

`fddc render --time -5` of a scene whose objects start at 0 wrote an all-black PNG and exited 0.
`why_blank` names the likeliest reason from the evaluated frame (no object exists yet or any more,
no light and no ambient or emission for a Phong render); `is_blank` says whether an image is one
colour. The render still succeeds (exit 0): the warning goes to stderr.
"""

from __future__ import annotations

import numpy as np

from fdd_engine.frame import FrameState
from fdd_lang import ir

__all__ = ["SHAPES", "is_blank", "why_blank"]

SHAPES = (ir.Sphere, ir.Cylinder, ir.Plane, ir.HermiteCurve, ir.BSplineCurve, ir.ParabolaChain)


def is_blank(image: np.ndarray) -> bool:
    """True when every pixel has the same value (all black, or one flat colour) within 1e-6.

    A spread of at least 1e-6 among a sample of the pixels (every 97th) is one in the whole image, so
    most images are answered from the sample: the whole image's spread along its pixel axis cost
    0.65 s at 3840x2160, a fifth of the render."""
    a = np.asarray(image)
    if a.size == 0:
        return True
    rows = a.reshape(-1, a.shape[-1]) if a.ndim == 3 else a.reshape(-1, 1)  # a pixel a row
    if rows.shape[0] > _SAMPLE_STRIDE and _spread(rows[::_SAMPLE_STRIDE]) >= _FLAT:
        return False
    return bool(_spread(rows) < _FLAT)


#: Values closer than this are one colour; every _SAMPLE_STRIDE-th pixel row is tried first.
_FLAT = 1e-6
_SAMPLE_STRIDE = 97


def _spread(rows: np.ndarray) -> float:
    return float(np.ptp(rows, axis=0).max())


def why_blank(scene: ir.Scene, frame: FrameState, shading: str) -> str:
    """The reason frame's image shows nothing, as a clause for a warning."""
    t = frame.time
    shapes = [o for o in scene.objects if isinstance(o.geometry, SHAPES)]
    if not shapes:
        return "the scene has no visible object (no sphere, cylinder, plane or path)"
    states = [s for s in frame.objects if isinstance(s.obj.geometry, SHAPES)]
    if not any(s.exists for s in states):
        starts = [o.track[0].ta for o in shapes if o.track]
        ends = [o.track[-1].tb for o in shapes if o.track]
        if starts and t < min(starts):
            return f"no object exists at t = {t:g}: the first state starts at {min(starts):g}"
        if ends and t > max(ends) and not scene.settings.cyclic:
            return f"no object exists at t = {t:g} (the last state is at {max(ends):g})"
        return f"no object exists at t = {t:g} (their parents or the objects they refer to do not)"
    if shading == "phong":
        lit = any(s.exists and isinstance(s.obj.geometry, ir.Light) and s.obj.geometry.intensity > 0
                  for s in frame.objects)
        glow = any(s.exists and (max(s.surface.a.emission) > 0 or
                                 (s.surface.b is not None and max(s.surface.b.emission) > 0))
                   for s in states)
        if not lit and not glow and max(frame.ambient) <= 0:
            return (f"no light exists at t = {t:g} and there is no ambient light or emission "
                    "(a Phong render is black)")
    return f"no object is in the camera's view at t = {t:g}"
