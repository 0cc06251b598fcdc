"""The capped cylinder: axis +z from z = 0 to z = height, radius r (thesis Table 3.1).

Everything the engine knows about it: packed parameters, culling bound, wireframe outline, the ray
test and surface frame the render kernels compile, the Mitsuba export. Texture coordinates on the
side (h, φ): u = φ/2π, v = z/height; on the caps u = φ/2π, v = ρ/r. The hit's aux is 0 on the
side, 1 on the bottom cap, 2 on the top cap.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.shapes.layout import KIND_CODES
from fdd_engine.shapes.segments import Segments, closed, concat
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.export.mitsuba_surface import UVMap
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KERNEL_SOURCE", "KINDS", "bounds", "mitsuba_nodes",
           "outline", "params"]

IR = ir.Cylinder
KINDS = ("cylinder",)
KERNEL_ID = KIND_CODES["cylinder"]
"""Its kind code in the C kernel (render/kernel.c's dispatch switch, render/kernel.h)."""
KERNEL_SOURCE = Path(__file__).with_suffix(".c")
"""Its C math (cylinder.c: the ray test and surface frame), included by render/kernel.c."""
CONVEX = True
"""The solid is convex: a ray leaving it cannot meet it again (the shadow-ray shortcut)."""
EXAMPLES = (ir.Cylinder(0.4, 1.1),)
"""One geometry per kind, for the completeness test."""
RING_SEGMENTS = 48
LINES = 12
_TWO_PI = 2.0 * np.pi
_FLIP = np.diag([1.0, -1.0, -1.0, 1.0])


def params(g: ir.Cylinder) -> tuple[float, float]:
    """(PF_P0, PF_P1) of the packed row."""
    return float(g.radius), float(g.height)


def bounds(p: Array) -> tuple[Array, Array]:
    """Centres (n, 3) and radii (n,), in each object's CS, of spheres holding every point of the
    surfaces whose packed parameters are the rows of p (n, 2)."""
    r, h = p[:, 0], p[:, 1]
    return np.column_stack([np.zeros_like(h), np.zeros_like(h), h / 2]), np.hypot(r, h / 2)


def outline(g: ir.Cylinder) -> Segments:
    """Rings at both ends and lines along the axis, in the object's CS."""
    r, h = float(g.radius), float(g.height)
    phi = np.linspace(0, 2 * np.pi, RING_SEGMENTS, endpoint=False)
    ring = np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros_like(phi)], -1)
    parts = [closed(ring), closed(ring + (0.0, 0.0, h))]
    phl = 2 * np.pi * np.arange(LINES) / LINES
    base = np.stack([r * np.cos(phl), r * np.sin(phl), np.zeros_like(phl)], -1)
    parts.append((base, base + (0.0, 0.0, h)))
    return concat(parts)


# --------------------------------------------------------------------------- Mitsuba


def side_uv(r: float, h: float) -> UVMap:
    from fdd_engine.export import mitsuba_surface as ms

    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        phi = _TWO_PI * u
        p = np.stack([r * np.cos(phi), r * np.sin(phi), h * v], axis=-1)
        return p, np.stack([u, v], axis=-1)

    return ms.UVMap("side", ms.TEXTURE_RES, ms.TEXTURE_RES // 2, to_object)


def cap_uv(r: float, z: float, bottom: bool) -> UVMap:
    """Mitsuba's disk: u = radius fraction, v = angle / 2π (in the disk's own, possibly flipped, frame)."""
    from fdd_engine.export import mitsuba_surface as ms

    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        phi_d = _TWO_PI * v
        y = r * u * np.sin(phi_d)
        p = np.stack([r * u * np.cos(phi_d), -y if bottom else y, np.full_like(u, z)], axis=-1)
        ours_u = np.mod(1.0 - v, 1.0) if bottom else v
        return p, np.stack([ours_u, u], axis=-1)

    return ms.UVMap("bottom" if bottom else "top", ms.TEXTURE_RES // 4, ms.TEXTURE_RES, to_object)


def mesh(n: int = 128) -> tuple[Array, Array, Array, NDArray[np.int64]]:
    """Unit open cylinder z in [0, 1] with Mitsuba's cylinder (u, v) (u = φ/2π, v = z)."""
    u = np.linspace(0.0, 1.0, n + 1)
    uu, vv = np.meshgrid(u, np.array([0.0, 1.0]))
    phi = _TWO_PI * uu
    pos = np.stack([np.cos(phi), np.sin(phi), vv], axis=-1).reshape(-1, 3)
    nrm = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=-1).reshape(-1, 3)
    idx = np.arange(2 * (n + 1)).reshape(2, n + 1)
    a, b, c, d = idx[0, :-1], idx[0, 1:], idx[1, 1:], idx[1, :-1]
    faces = np.concatenate([np.stack([a, b, c], axis=-1), np.stack([a, c, d], axis=-1)])
    return pos, nrm, np.stack([uu, vv], axis=-1).reshape(-1, 2), faces


def mitsuba_nodes(builder: ShapeBuilder, s: ObjectState, w: Array) -> list[tuple[str, Node]]:
    """`cylinder`, to_world = W·S(r, r, h) where that keeps a circular cross-section (else a mesh),
    and two `disk` caps (Mitsuba's cylinder is open): top W·T(0,0,h)·S(r,r,1), bottom W·S(r,r,1)·F
    with F = diag(1,-1,-1) (normal -z)."""
    from fdd_engine.export import mitsuba_build as msh
    from fdd_engine.export.mitsuba_nodes import matrix

    g = s.obj.geometry
    assert isinstance(g, ir.Cylinder)
    name = s.obj.name
    r, h = float(g.radius), float(g.height)
    tw = w @ msh.scale(r, r, h)
    if msh.cylinder_is_analytic(tw[:3, :3]):
        side: Node = {"type": "cylinder", "to_world": matrix(tw)}
    else:
        side = builder.mesh(f"{name}-cylinder", mesh(msh.MESH_SEGMENTS), tw)
    top = {"type": "disk", "to_world": matrix(w @ msh.translate(0, 0, h) @ msh.scale(r, r, 1))}
    bottom = {"type": "disk", "to_world": matrix(w @ msh.scale(r, r, 1) @ _FLIP)}
    return [("", builder.dress(side, s, side_uv(r, h), f"{name}-side")),
            ("_top", builder.dress(top, s, cap_uv(r, h, bottom=False), f"{name}-top")),
            ("_bottom", builder.dress(bottom, s, cap_uv(r, 0.0, bottom=True), f"{name}-bottom"))]
