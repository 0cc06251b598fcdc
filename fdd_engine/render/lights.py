"""Point lights, their falloff, and shadow rays.

A light is the origin of a `Light` object's CS; its radiant colour is colour × intensity. How that
arrives at a surface point is a small pluggable function of the squared distance (`Falloff`):
`none` (the default: the thesis's model has no distance term, so a scene looks the same whatever
its scale) or `inverse-square` (physical point light, as Mitsuba's `point` emitter; kept for the
cross-check).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState
from fdd_engine.render.shapes import Tracer
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["FALLOFFS", "Falloff", "PointLight", "inverse_square", "light_samples", "no_falloff",
           "point_lights"]

Falloff = Callable[[Array], Array]
"""Squared distance (N,) -> factor (N,) applied to the light's colour × intensity."""


def no_falloff(dist2: Array) -> Array:
    return np.ones_like(dist2)


def inverse_square(dist2: Array) -> Array:
    return 1.0 / np.maximum(dist2, 1e-12)


FALLOFFS: dict[str, Falloff] = {"none": no_falloff, "inverse-square": inverse_square}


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


@dataclass
class LightSample:
    """One light as seen from a batch of surface points."""

    direction: Array
    """Unit vectors from the points to the light (N, 3)."""
    radiance: Array
    """Arriving colour (N, 3), zero where shadowed."""


def light_samples(points: Array, normals: Array, lights: list[PointLight], tracer: Tracer | None,
                  falloff: Falloff = no_falloff, eps: float = 1e-6) -> list[LightSample]:
    """For every light: direction and arriving radiance at each point, with shadow rays if a tracer
    is given. The shadow ray starts a little off the surface (eps scaled to the scene's size) on the
    light's side, so a surface never shadows itself."""
    out = []
    for light in lights:
        to_l = light.position[None, :] - points
        dist2 = np.einsum("ij,ij->i", to_l, to_l)
        dist = np.sqrt(np.maximum(dist2, 1e-300))
        ldir = to_l / dist[:, None]
        rad = light.radiance[None, :] * falloff(dist2)[:, None]
        if tracer is not None and len(points):
            side = np.sign(np.einsum("ij,ij->i", normals, ldir))[:, None]
            off = eps * (1.0 + np.max(np.abs(points), axis=1))[:, None]
            origin = points + side * off * normals
            blocked = tracer.occluded(origin, light.position[None, :] - origin, 1.0 - 1e-9)
            rad = np.where(blocked[:, None], 0.0, rad)
        out.append(LightSample(ldir, rad))
    return out
