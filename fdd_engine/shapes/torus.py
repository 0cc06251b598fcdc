"""The ring torus: around the z axis of its CS, centred on the origin, ring radius R, tube radius r,
0 < r < R (fdd_lang checks it: a horn or spindle torus would pass through the axis).

Everything the engine knows about it: packed parameters, culling bound, wireframe outline, the ray
test and surface frame the render kernels compile, the Mitsuba export (Mitsuba 3 has no torus: a
triangle mesh). The surface is f(p) = (|p|² + R² − r²)² − 4R²(x² + y²) = 0. Texture coordinates:
u = φ/2π around the axis, φ = atan2(y, x) in [0, 2π); v = ψ/2π around the tube, ψ = atan2(z, ρ − R)
in [0, 2π) (ρ = √(x² + y²)), 0 on the outer equator, ¼ on top.

The ray test solves the quartic f(o + s·d̂) = 0 (d̂ unit) on the part of the ray inside the bounding
sphere of radius R + r, with s measured from where the ray enters it so that every coefficient stays
of the torus's size. The quartic's critical points (the roots of its cubic derivative, found the
same way from the cubic's own critical points, a quadratic's roots) cut that interval into pieces
where f is monotone; the first piece whose ends differ in sign holds the first hit, found by
bisection safeguarded Newton. No closed-form quartic formula, whose cancellations lose digits
for grazing rays.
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

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KERNEL_SOURCE", "KINDS", "bounds", "mesh",
           "mitsuba_nodes", "outline", "params"]

IR = ir.Torus
KINDS = ("torus",)
KERNEL_ID = KIND_CODES["torus"]
"""Its kind code in the C kernel (render/kernel.c's dispatch switch, render/kernel.h)."""
KERNEL_SOURCE = Path(__file__).with_suffix(".c")
"""Its C math (torus.c: the ray test and surface frame), included by render/kernel.c."""
CONVEX = False
"""Not convex: a ray leaving it may meet it again (no shadow-ray shortcut)."""
EXAMPLES = (ir.Torus(0.9, 0.3),)
"""One geometry per kind, for the completeness test."""
MERIDIANS = 16
"""Tube circles (constant φ) of the wireframe."""
PARALLELS = 4
"""Circles of constant ψ of the wireframe: outer and inner equator, top and bottom."""
CIRCLE_SEGMENTS = 24
RING_SEGMENTS = 64
MESH_AROUND, MESH_TUBE = 192, 96
"""Mitsuba mesh: quads around the axis and around the tube."""
_TWO_PI = 2.0 * np.pi


def params(g: ir.Torus) -> tuple[float, float]:
    """(PF_P0, PF_P1) of the packed row."""
    return float(g.radius), float(g.tube)


def bounds(p: Array) -> tuple[Array, Array]:
    """Centres (n, 3) and radii (n,), in each object's CS, of spheres holding every point of the
    surfaces whose packed parameters are the rows of p (n, 2)."""
    return np.zeros((len(p), 3)), p[:, 0] + p[:, 1]


def point(big: float, small: float, u: Array, v: Array) -> Array:
    """The surface point at (u, v), object CS (shape (..., 3))."""
    phi, psi = _TWO_PI * u, _TWO_PI * v
    ring = big + small * np.cos(psi)
    return np.stack([ring * np.cos(phi), ring * np.sin(phi), small * np.sin(psi)], axis=-1)


def outline(g: ir.Torus) -> Segments:
    """Meridians (tube circles at fixed φ) and parallels (circles at fixed ψ), in the object's CS."""
    big, small = float(g.radius), float(g.tube)
    parts = []
    v = np.arange(CIRCLE_SEGMENTS) / CIRCLE_SEGMENTS
    for k in range(MERIDIANS):
        parts.append(closed(point(big, small, np.full_like(v, k / MERIDIANS), v)))
    u = np.arange(RING_SEGMENTS) / RING_SEGMENTS
    for j in range(PARALLELS):
        parts.append(closed(point(big, small, u, np.full_like(u, j / PARALLELS))))
    return concat(parts)


# --------------------------------------------------------------------------- Mitsuba


def uv_map(big: float, small: float) -> UVMap:
    """The mesh carries our (u, v) as its own: a texture is baked on it unchanged."""
    from fdd_engine.export import mitsuba_surface as ms

    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        return point(big, small, u, v), np.stack([u, v], axis=-1)

    ratio = max(1, round(big / small))
    return ms.UVMap("torus", ms.TEXTURE_RES, max(8, ms.TEXTURE_RES // ratio), to_object)


def mesh(big: float, small: float, around: int = MESH_AROUND,
         tube: int = MESH_TUBE) -> tuple[Array, Array, Array, NDArray[np.int64]]:
    """The torus as triangles, object CS: positions, unit normals, our (u, v), faces wound outward.
    The seams at u = 1 and v = 1 repeat their vertices so that (u, v) does not wrap inside a face."""
    uu, vv = np.meshgrid(np.linspace(0.0, 1.0, around + 1), np.linspace(0.0, 1.0, tube + 1))
    pos = point(big, small, uu, vv)
    phi, psi = _TWO_PI * uu, _TWO_PI * vv
    nrm = np.stack([np.cos(psi) * np.cos(phi), np.cos(psi) * np.sin(phi), np.sin(psi)], axis=-1)
    idx = np.arange((tube + 1) * (around + 1)).reshape(tube + 1, around + 1)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
    faces = np.concatenate([np.stack([a, b, c], axis=-1).reshape(-1, 3),
                            np.stack([a, c, d], axis=-1).reshape(-1, 3)])
    uv = np.stack([uu, vv], axis=-1).reshape(-1, 2)
    return pos.reshape(-1, 3), nrm.reshape(-1, 3), uv, faces


def mitsuba_nodes(builder: ShapeBuilder, s: ObjectState, w: Array) -> list[tuple[str, Node]]:
    """A PLY triangle mesh of the torus (Mitsuba 3 has no torus shape), to_world = W."""
    g = s.obj.geometry
    assert isinstance(g, ir.Torus)
    big, small = float(g.radius), float(g.tube)
    node = builder.mesh(f"{s.obj.name}-torus", mesh(big, small), w)
    return [("", builder.dress(node, s, uv_map(big, small), s.obj.name))]
