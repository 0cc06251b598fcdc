"""The sphere: centre at the origin of its CS, radius r (thesis Table 3.1).

Everything the engine knows about it: packed parameters, culling bound, wireframe outline, the ray
test and surface frame the render kernels compile, the Mitsuba export. Texture coordinates
(θ, φ): u = φ/2π, v = (θ + π/2)/π, θ = asin(z/r) the latitude, φ = atan2(y, x) in [0, 2π).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.shapes.layout import KIND_CODES
from fdd_engine.shapes.segments import Segments, closed, concat, polyline
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.export.mitsuba_surface import UVMap
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KERNEL_SOURCE", "KINDS", "bounds", "mitsuba_nodes",
           "outline", "params"]

IR = ir.Sphere
KINDS = ("sphere",)
KERNEL_ID = KIND_CODES["sphere"]
"""Its kind code in the C kernel (render/kernel.c's dispatch switch, render/kernel.h)."""
KERNEL_SOURCE = Path(__file__).with_suffix(".c")
"""Its C math (sphere.c: the ray test and surface frame), included by render/kernel.c."""
CONVEX = True
"""The solid is convex: a ray leaving it cannot meet it again (the shadow-ray shortcut)."""
EXAMPLES = (ir.Sphere(0.7),)
"""One geometry per kind, for the completeness test."""
MERIDIANS = 12
PARALLELS = 7
RING_SEGMENTS = 48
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
