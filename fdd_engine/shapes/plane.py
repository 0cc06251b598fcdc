"""The bounded plane: a width × depth rectangle in z = 0 of its CS, centred (thesis Table 3.1).

Everything the engine knows about it: packed parameters, culling bound, wireframe outline, the ray
test and surface frame the render kernels compile, the Mitsuba export. Texture coordinates (x, y):
u = x/width + 1/2, v = y/depth + 1/2.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.shapes.layout import KIND_CODES
from fdd_engine.shapes.segments import Segments
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.export.mitsuba_surface import UVMap
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KERNEL_SOURCE", "KINDS", "bounds", "mitsuba_nodes",
           "outline", "params"]

IR = ir.Plane
KINDS = ("plane",)
KERNEL_ID = KIND_CODES["plane"]
"""Its kind code in the C kernel (render/kernel.c's dispatch switch, render/kernel.h)."""
KERNEL_SOURCE = Path(__file__).with_suffix(".c")
"""Its C math (plane.c: the ray test and surface frame), included by render/kernel.c."""
CONVEX = True
"""The solid is convex: a ray leaving it cannot meet it again (the shadow-ray shortcut)."""
EXAMPLES = (ir.Plane(6.0, 5.0),)
"""One geometry per kind, for the completeness test."""
DIVISIONS = 4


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
