"""Time-variate surfaces (thesis §2.3, B.2.3.5): the same track rule as ATs, applied to surface states.

Inside a state the surface is that state. Between two colour states the colours are interpolated
here (linear for C0; for C1 a Hermite with zero end slopes - smoothstep - which is C1 because a
surface is constant inside its states). When a texture or a picture is involved the pair is handed
to the renderer with the weight w of the second state (2.23-2.24), which blends per hit point as
(1 - w) a + w b. The listing in B.2.3.5 writes w = 1 - (t - ta)/(tb - ta), which contradicts its own
definition of w as the weight of the second state; we follow the definition: w goes from 0 at the
end of the first state to 1 at the start of the second.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fdd_engine.frame import SurfaceBlend
from fdd_lang import ir

__all__ = ["surface_at", "transition_weight"]


def transition_weight(sa: ir.SurfaceState, sb: ir.SurfaceState, t: float) -> float:
    """Weight of sb at t in the gap between sa and sb, with sa's interpolation manner."""
    gap = sb.ta - sa.tb
    s = 1.0 if gap <= 0 else min(max((t - sa.tb) / gap, 0.0), 1.0)
    if sa.interpolation == "C1":
        s = s * s * (3.0 - 2.0 * s)
    return float(s)


def _mix(a: ir.Vec3, b: ir.Vec3, w: float) -> ir.Vec3:
    v = (1.0 - w) * np.asarray(a, dtype=np.float64) + w * np.asarray(b, dtype=np.float64)
    return (float(v[0]), float(v[1]), float(v[2]))


def surface_at(track: tuple[ir.SurfaceState, ...], t: float) -> SurfaceBlend:
    """The surface at time t; the default surface for an empty track; the first state before it starts."""
    if not track:
        return SurfaceBlend(ir.DEFAULT_SURFACE)
    states = sorted(track, key=lambda s: (s.ta, s.tb))
    i = -1
    for k, s in enumerate(states):
        if s.ta <= t:
            i = k
    if i < 0:
        return SurfaceBlend(states[0])
    sa = states[i]
    if t <= sa.tb or i + 1 == len(states):
        return SurfaceBlend(sa)
    sb = states[i + 1]
    w = transition_weight(sa, sb, t)
    if sa.kind == "color" and sb.kind == "color":
        mixed = dataclasses.replace(
            sa, ta=t, tb=t, diffuse=_mix(sa.diffuse, sb.diffuse, w),
            specular=_mix(sa.specular, sb.specular, w), emission=_mix(sa.emission, sb.emission, w),
            exponent=(1.0 - w) * sa.exponent + w * sb.exponent)
        return SurfaceBlend(mixed)
    return SurfaceBlend(sa, sb, w)
