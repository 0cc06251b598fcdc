"""The bounded plane: a width × depth rectangle in z = 0 of its CS, centred (thesis Table 3.1).

Everything the engine knows about it: packed parameters, culling bound, wireframe outline, the ray
test and surface frame the render kernels compile, the Mitsuba export. Texture coordinates (x, y):
u = x/width + 1/2, v = y/depth + 1/2.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.shapes.segments import Segments
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.export.mitsuba_surface import UVMap
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KINDS", "intersect", "bounds", "mitsuba_nodes",
           "outline", "params", "surface"]

IR = ir.Plane
KINDS = ("plane",)
KERNEL_ID = 2
CONVEX = True
"""The solid is convex: a ray leaving it cannot meet it again (the shadow-ray shortcut)."""
EXAMPLES = (ir.Plane(6.0, 5.0),)
"""One geometry per kind, for the completeness test and the JIT warm-up."""
DIVISIONS = 4
_INF = np.inf


def params(g: ir.Plane) -> tuple[float, float]:
    """(PF_P0, PF_P1) of the packed row."""
    return float(g.width), float(g.depth)


def bounds(p: Array) -> tuple[Array, Array]:
    """Centres (n, 3) and radii (n,), in each object's CS, of spheres holding every point of the
    surfaces whose packed parameters are the rows of p (n, 2)."""
    return np.zeros((len(p), 3)), np.hypot(p[:, 0] / 2, p[:, 1] / 2)


def outline(g: ir.Plane) -> Segments:
    """The rectangle with a grid of interior lines, in the object's CS."""
    w, d = float(g.width), float(g.depth)
    xs = np.linspace(-w / 2, w / 2, DIVISIONS + 1)
    ys = np.linspace(-d / 2, d / 2, DIVISIONS + 1)
    a = [np.stack([xs, np.full_like(xs, -d / 2), np.zeros_like(xs)], -1),
         np.stack([np.full_like(ys, -w / 2), ys, np.zeros_like(ys)], -1)]
    b = [np.stack([xs, np.full_like(xs, d / 2), np.zeros_like(xs)], -1),
         np.stack([np.full_like(ys, w / 2), ys, np.zeros_like(ys)], -1)]
    return np.concatenate(a), np.concatenate(b)


@njit(**JIT_OPTS)
def intersect(w: float, d: float, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float,
              tmin: float) -> tuple[float, int]:
    """The hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none; aux 0."""
    t = -oz / dz
    x = ox + t * dx
    y = oy + t * dy
    if math.isfinite(t) and t > tmin and abs(x) <= w / 2 and abs(y) <= d / 2:
        return t, 0
    return _INF, 0


@njit(**JIT_OPTS)
def surface(w: float, d: float, aux: int, lx: float, ly: float, lz: float,
            need_uv: bool) -> tuple[float, float, float, float, float]:
    """Object-space normal (+z) and (u, v) at the object-space hit (lx, ly, lz)."""
    u = 0.0
    v = 0.0
    if need_uv:
        u = lx / w + 0.5
        v = ly / d + 0.5
    return 0.0, 0.0, 1.0, u, v


# --------------------------------------------------------------------------- Mitsuba


def uv_map(w: float, d: float) -> UVMap:
    from fdd_engine.export import mitsuba_surface as ms

    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        p = np.stack([(u - 0.5) * w, (v - 0.5) * d, np.zeros_like(u)], axis=-1)
        return p, np.stack([u, v], axis=-1)

    res = ms.TEXTURE_RES
    aspect = w / d if d > 0 else 1.0
    wi, hi = (res, max(1, round(res / aspect))) if aspect >= 1 else (max(1, round(res * aspect)), res)
    return ms.UVMap("plane", wi, hi, to_object, wrap="clamp")


def mitsuba_nodes(builder: ShapeBuilder, s: ObjectState, w: Array) -> list[tuple[str, Node]]:
    """`rectangle` ([-1,1]², normal +z), to_world = W·S(w/2, d/2, 1)."""
    from fdd_engine.export import mitsuba_build as msh
    from fdd_engine.export.mitsuba_nodes import matrix

    g = s.obj.geometry
    assert isinstance(g, ir.Plane)
    wd, dp = float(g.width), float(g.depth)
    node: Node = {"type": "rectangle", "to_world": matrix(w @ msh.scale(wd / 2, dp / 2, 1))}
    return [("", builder.dress(node, s, uv_map(wd, dp), s.obj.name))]
