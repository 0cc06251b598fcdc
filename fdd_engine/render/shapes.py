"""The drawable objects of a frame as the ray tracer sees them (jit_scene packs them for the kernels).

Each primitive is intersected in its own CS (jit_shapes): rays are carried there by the inverse of
the object's world matrix without renormalising the direction, so the ray parameter t is the same in
both spaces and object matrices may scale or shear. Paths are intersected in the world as a chain of
capsules (thin tubes of constant world radius `TUBE_RADIUS`).

Texture coordinates follow Table 3.1, normalised to [0, 1]^2 (docs/render.md):
  sphere    (θ, φ): u = φ/2π, v = (θ + π/2)/π        θ latitude in [-π/2, π/2], φ = atan2(y, x)
  cylinder  (h, φ): u = φ/2π, v = z/height on the side (h = z/r); caps: u = φ/2π, v = ρ/r
  plane     (x, y): u = x/width + 1/2, v = y/depth + 1/2
  path tube (t):    u = curve parameter, v = 1/2
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import ObjectState
from fdd_engine.space import at
from fdd_engine.space.curves import path_for, sample
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["TUBE_RADIUS", "TUBE_SAMPLES", "Primitive", "make_primitive", "primitives"]

#: Radius (world metres) of the tube a path is rendered as.
TUBE_RADIUS = 0.02
#: Number of capsules a path is approximated by.
TUBE_SAMPLES = 48

_CHUNK = 8  # segments per bounding sphere in the tube's first culling level


@dataclass
class Primitive:
    """One drawable object of a frame, ready for ray queries."""

    index: int
    state: ObjectState
    world: Array
    inverse: Array


@dataclass
class SpherePrim(Primitive):
    radius: float


@dataclass
class CylinderPrim(Primitive):
    radius: float
    height: float


@dataclass
class PlanePrim(Primitive):
    width: float
    depth: float


@dataclass
class TubePrim(Primitive):
    """A path as capsules between consecutive world-space samples of the curve."""

    a: Array
    """(K, 3) segment starts, world."""
    b: Array
    """(K, 3) segment ends, world."""
    radius: float
    centre: Array
    """Centre and radius of a sphere bounding the whole tube."""
    bound: float

    def __post_init__(self) -> None:
        self.seg_mid = 0.5 * (self.a + self.b)
        self.seg_half = 0.5 * np.linalg.norm(self.b - self.a, axis=1) + self.radius
        mids, halves = [], []
        for i in range(0, len(self.a), _CHUNK):
            pts = np.concatenate([self.a[i:i + _CHUNK], self.b[i:i + _CHUNK]])
            c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
            mids.append(c)
            halves.append(float(np.max(np.linalg.norm(pts - c, axis=1))) + self.radius)
        self.chunk_mid = np.array(mids)
        self.chunk_half = np.array(halves)


def make_primitive(index: int, state: ObjectState, tube_radius: float = TUBE_RADIUS) -> Primitive | None:
    """The ray-traceable form of an object, or None for objects that have no surface (lights, keys...)."""
    g = state.obj.geometry
    world = np.asarray(state.world, dtype=np.float64)
    try:
        inv = at.invert_general(world)
    except ValueError:
        return None  # a degenerate (flattened) object has no visible surface
    if isinstance(g, ir.Sphere):
        return SpherePrim(index, state, world, inv, radius=float(g.radius))
    if isinstance(g, ir.Cylinder):
        return CylinderPrim(index, state, world, inv, radius=float(g.radius), height=float(g.height))
    if isinstance(g, ir.Plane):
        return PlanePrim(index, state, world, inv, width=float(g.width), depth=float(g.depth))
    path = path_for(g)
    if path is not None:
        pts = at.apply_points(world, sample(path, TUBE_SAMPLES + 1))
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        bound = float(np.max(np.linalg.norm(pts - centre, axis=1))) + tube_radius
        return TubePrim(index, state, world, inv, a=pts[:-1].copy(), b=pts[1:].copy(), radius=tube_radius,
                        centre=centre, bound=bound)
    return None


def primitives(states: list[ObjectState] | tuple[ObjectState, ...],
               tube_radius: float = TUBE_RADIUS) -> list[Primitive]:
    """The ray-traceable objects of a frame, numbered in order (their index breaks ties)."""
    prims: list[Primitive] = []
    for s in states:
        if not s.exists:
            continue
        p = make_primitive(len(prims), s, tube_radius)
        if p is not None:
            prims.append(p)
    return prims
