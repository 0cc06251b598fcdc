"""The sphere: centre at the origin of its CS, radius r (thesis Table 3.1).

Everything the engine knows about it: packed parameters, culling bound, wireframe outline, the ray
test and surface frame the render kernels compile, the Mitsuba export. Texture coordinates
(θ, φ): u = φ/2π, v = (θ + π/2)/π, θ = asin(z/r) the latitude, φ = atan2(y, x) in [0, 2π).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.render.jit_textures import pymod
from fdd_engine.shapes.segments import Segments, closed, concat, polyline
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.export.mitsuba_surface import UVMap
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KINDS", "intersect", "bounds", "mitsuba_nodes",
           "outline", "params", "surface"]

IR = ir.Sphere
KINDS = ("sphere",)
KERNEL_ID = 0
CONVEX = True
"""The solid is convex: a ray leaving it cannot meet it again (the shadow-ray shortcut)."""
EXAMPLES = (ir.Sphere(0.7),)
"""One geometry per kind, for the completeness test and the JIT warm-up."""
MERIDIANS = 12
PARALLELS = 7
RING_SEGMENTS = 48
_INF = np.inf
_TWO_PI = 2.0 * np.pi


def params(g: ir.Sphere) -> tuple[float, float]:
    """(PF_P0, PF_P1) of the packed row."""
    return float(g.radius), 0.0


def bounds(p: Array) -> tuple[Array, Array]:
    """Centres (n, 3) and radii (n,), in each object's CS, of spheres holding every point of the
    surfaces whose packed parameters are the rows of p (n, 2)."""
    return np.zeros((len(p), 3)), np.abs(p[:, 0])


def outline(g: ir.Sphere) -> Segments:
    """Meridians and parallels of (θ, φ), in the object's CS."""
    r = float(g.radius)
    parts = []
    theta = np.linspace(-np.pi / 2, np.pi / 2, 25)
    for k in range(MERIDIANS):
        phi = 2 * np.pi * k / MERIDIANS
        pts = r * np.stack([np.cos(phi) * np.cos(theta), np.sin(phi) * np.cos(theta), np.sin(theta)], -1)
        parts.append(polyline(pts))
    phi = np.linspace(0, 2 * np.pi, RING_SEGMENTS, endpoint=False)
    for j in range(1, PARALLELS + 1):
        th = -np.pi / 2 + np.pi * j / (PARALLELS + 1)
        ring = [np.cos(phi) * np.cos(th), np.sin(phi) * np.cos(th), np.full_like(phi, np.sin(th))]
        parts.append(closed(r * np.stack(ring, -1)))
    return concat(parts)


@njit(**JIT_OPTS)
def intersect(r: float, unused: float, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float,
              tmin: float) -> tuple[float, int]:
    """Closest hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none; aux 0."""
    a = dx * dx + dy * dy + dz * dz
    b = ox * dx + oy * dy + oz * dz
    c = ox * ox + oy * oy + oz * oz - r * r
    disc = b * b - a * c
    if not (disc >= 0.0 and a > 0.0):
        return _INF, 0
    sq = math.sqrt(disc)
    t1 = (-b - sq) / a
    if t1 > tmin:
        return t1, 0
    t2 = (-b + sq) / a
    if t2 > tmin:
        return t2, 0
    return _INF, 0


@njit(**JIT_OPTS)
def surface(r: float, unused: float, aux: int, lx: float, ly: float, lz: float,
            need_uv: bool) -> tuple[float, float, float, float, float]:
    """Object-space normal (not unit) and (u, v) at the object-space hit (lx, ly, lz)."""
    u = 0.0
    v = 0.0
    if need_uv:
        theta = math.asin(min(max(lz / r, -1.0), 1.0))
        u = pymod(math.atan2(ly, lx), _TWO_PI) / _TWO_PI
        v = (theta + np.pi / 2) / np.pi
    return lx / r, ly / r, lz / r, u, v


# --------------------------------------------------------------------------- Mitsuba


def uv_map(r: float) -> UVMap:
    """Mitsuba's sphere (u, v) (u = φ/2π, v = polar/π) on ours, for baking textures."""
    from fdd_engine.export import mitsuba_surface as ms

    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        phi, polar = _TWO_PI * u, math.pi * v
        p = r * np.stack([np.sin(polar) * np.cos(phi), np.sin(polar) * np.sin(phi), np.cos(polar)], axis=-1)
        return p, np.stack([u, 1.0 - v], axis=-1)  # ours: v = (latitude + π/2)/π, up

    return ms.UVMap("sphere", ms.TEXTURE_RES, ms.TEXTURE_RES // 2, to_object)


def mesh(n: int = 128) -> tuple[Array, Array, Array, NDArray[np.int64]]:
    """Unit sphere with Mitsuba's sphere (u, v) (u = φ/2π, v = polar/π), triangles wound outward."""
    nv = max(2, n // 2)
    u = np.linspace(0.0, 1.0, n + 1)
    v = np.linspace(0.0, 1.0, nv + 1)
    uu, vv = np.meshgrid(u, v)
    phi, polar = _TWO_PI * uu, math.pi * vv
    pos = np.stack([np.sin(polar) * np.cos(phi), np.sin(polar) * np.sin(phi), np.cos(polar)], axis=-1)
    idx = np.arange((nv + 1) * (n + 1)).reshape(nv + 1, n + 1)
    faces = []
    for i in range(nv):
        a, b, c, d = idx[i, :-1], idx[i + 1, :-1], idx[i + 1, 1:], idx[i, 1:]
        if i != nv - 1:
            faces.append(np.stack([a, b, c], axis=-1))
        if i != 0:
            faces.append(np.stack([a, c, d], axis=-1))
    uv = np.stack([uu, vv], axis=-1).reshape(-1, 2)
    return pos.reshape(-1, 3), pos.reshape(-1, 3), uv, np.concatenate(faces)


def mitsuba_nodes(builder: ShapeBuilder, s: ObjectState, w: Array) -> list[tuple[str, Node]]:
    """`sphere` with to_world = W·S(r) where W is a similarity (det > 0); else a tessellated mesh
    with the same (u, v)."""
    from fdd_engine.export import mitsuba_build as msh
    from fdd_engine.export.mitsuba_nodes import matrix

    g = s.obj.geometry
    assert isinstance(g, ir.Sphere)
    r = float(g.radius)
    tw = w @ msh.scale(r, r, r)
    if msh.is_similarity(tw[:3, :3]):
        node: Node = {"type": "sphere", "to_world": matrix(tw)}
    else:
        node = builder.mesh(f"{s.obj.name}-sphere", mesh(msh.MESH_SEGMENTS), tw)
    return [("", builder.dress(node, s, uv_map(r), s.obj.name))]
