"""Paths (Hermite curves, B-splines, parabola chains) drawn as thin tubes of constant world radius.

A path is sampled at TUBE_SAMPLES + 1 points of its curve (fdd_engine.space.curves), carried to the
world, and drawn as the chain of capsules between consecutive samples, intersected in the world.
Everything the engine knows about it: the packed segments and their bounding spheres, the wireframe
outline, the ray test and surface frame (in KERNEL_SOURCE, C), the Mitsuba export (a
`linearcurve` through the same points). Texture coordinates: u = curve parameter, v = 1/2; the hit's
aux is the segment index.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.shapes.layout import KIND_CODES, TUBE_CHUNK
from fdd_engine.shapes.segments import Segments, polyline
from fdd_engine.space import at
from fdd_engine.space.curves import path_for, sample
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KERNEL_SOURCE", "KINDS", "TUBE_RADIUS", "TUBE_SAMPLES",
           "Tube", "build", "mitsuba_nodes", "outline"]

IR = (ir.HermiteCurve, ir.BSplineCurve, ir.ParabolaChain)
KINDS = ("hermite", "bspline", "parabola")
KERNEL_ID = KIND_CODES["tube"]
"""Its kind code in the C kernel (render/kernel.c's dispatch switch, render/kernel.h)."""
KERNEL_SOURCE = Path(__file__).with_suffix(".c")
"""Its C math (tube.c: the ray test and surface frame), included by render/kernel.c."""
CONVEX = False
"""Not convex: a ray leaving it may meet it again (no shadow-ray shortcut)."""
EXAMPLES = (ir.HermiteCurve(((0, -2, 0.2), (2, 0.5, 1.4)), ((2, 1, 1), (1, 2, -1))),
            ir.BSplineCurve(((0, -2, 0.2), (1, -1.5, 1.8), (2, -0.5, 0.4), (2, 0.5, 1.4))),
            ir.ParabolaChain(((0, -2, 0.2), (1, 0, 0.4)), (0.6,)))
"""One geometry per kind, for the completeness test."""
#: Radius (world metres) of the tube a path is rendered as.
TUBE_RADIUS = 0.02
#: Number of capsules a path is approximated by.
TUBE_SAMPLES = 48
#: Segments of the wireframe polyline.
OUTLINE_SEGMENTS = 64
CHUNK = TUBE_CHUNK
"""Segments per bounding sphere in the tube's first culling level (the kernel's)."""


@dataclass
class Tube:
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
        for i in range(0, len(self.a), CHUNK):
            pts = np.concatenate([self.a[i:i + CHUNK], self.b[i:i + CHUNK]])
            c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
            mids.append(c)
            halves.append(float(np.max(np.linalg.norm(pts - c, axis=1))) + self.radius)
        self.chunk_mid = np.array(mids)
        self.chunk_half = np.array(halves)


def build(g: ir.Geometry, world: Array, tube_radius: float = TUBE_RADIUS) -> Tube:
    """The tube of path g under the world matrix."""
    path = path_for(g)
    if path is None:
        raise TypeError(f"geometry kind '{g.kind}' is not a path")
    pts = at.apply_points(world, sample(path, TUBE_SAMPLES + 1))
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    bound = float(np.max(np.linalg.norm(pts - centre, axis=1))) + tube_radius
    return Tube(a=pts[:-1].copy(), b=pts[1:].copy(), radius=tube_radius, centre=centre, bound=bound)


def outline(g: ir.Geometry) -> Segments:
    """The curve as a polyline, in the object's CS."""
    path = path_for(g)
    if path is None:
        raise TypeError(f"geometry kind '{g.kind}' is not a path")
    return polyline(sample(path, OUTLINE_SEGMENTS + 1))


# --------------------------------------------------------------------------- Mitsuba


def mitsuba_nodes(builder: ShapeBuilder, s: ObjectState, w: Array) -> list[tuple[str, Node]]:
    """`linearcurve` through the TUBE_SAMPLES + 1 world points of the curve, radius TUBE_RADIUS."""
    from fdd_engine.export.mitsuba_nodes import File
    from fdd_engine.export.mitsuba_surface import UVMap, area_emitter, surface_bsdf

    path = path_for(s.obj.geometry)
    assert path is not None
    local = sample(path, TUBE_SAMPLES + 1)
    pts = local @ w[:3, :3].T + w[:3, 3]
    if float(np.max(np.linalg.norm(pts - pts[0], axis=1))) <= 1e-12:
        builder.ctx.note("path of zero length: not exported")
        return []
    filename = builder.resources.curve(f"{s.obj.name}-curve", pts, TUBE_RADIUS)
    u = np.linspace(0.0, 1.0, TUBE_SAMPLES + 1)

    def to_object(uu: Array, vv: Array) -> tuple[Array, Array]:
        return local, np.stack([u, np.full_like(u, 0.5)], axis=-1)

    uvmap = UVMap("curve", TUBE_SAMPLES + 1, 1, to_object)
    node: Node = {"type": "linearcurve", "filename": File(filename)}
    node["bsdf"] = surface_bsdf(s.surface, uvmap, builder.ctx, f"{s.obj.name}-curve")
    if area_emitter(s.surface) is not None:
        builder.ctx.note("emission on paths is not exported (Mitsuba curves cannot carry area emitters)")
    return [("", node)]
