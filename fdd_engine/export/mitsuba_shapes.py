"""Our objects as Mitsuba nodes (docs/mitsuba.md, "Shapes"): lights as point emitters, drawable kinds
through their shape module's `mitsuba_nodes` (fdd_engine.shapes), with the helpers they share.

Each object's world matrix is used as to_world with the primitive's own size composed in (sphere:
`sphere`, cylinder: `cylinder` + two `disk` caps, plane: `rectangle`, path: `linearcurve`). Where W
would distort an analytic sphere or cylinder (non-uniform scale, shear, mirror), a tessellated PLY
mesh with the same (u, v) is written instead, so the export stays exact up to the tessellation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export import mitsuba_build
from fdd_engine.export.mitsuba_build import (
    MESH_SEGMENTS,
    cylinder_is_analytic,
    is_degenerate,
    is_similarity,
    scale,
    translate,
)
from fdd_engine.export.mitsuba_nodes import Node, point, rgb
from fdd_engine.frame import ObjectState
from fdd_engine.shapes import shape_of
from fdd_engine.shapes.tube import TUBE_RADIUS, TUBE_SAMPLES
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["MESH_SEGMENTS", "TUBE_RADIUS", "TUBE_SAMPLES", "ShapeBuilder", "cylinder_is_analytic",
           "is_degenerate", "is_similarity", "scale", "translate"]

# --------------------------------------------------------------------------- objects


class ShapeBuilder(mitsuba_build.ShapeBuilder):
    """The builder with the one dispatch over kinds: lights here, drawables in their shape module."""

    def object_nodes(self, s: ObjectState) -> list[tuple[str, Node]]:
        """(id suffix, node) pairs for one existing object; [] for objects without a Mitsuba form."""
        g = s.obj.geometry
        w = np.asarray(s.world, dtype=np.float64).reshape(4, 4)
        name = s.obj.name
        self.ctx.where = f"object '{name}'"
        if isinstance(g, ir.Light):
            rad = np.clip(np.asarray(g.color, dtype=np.float64) * float(g.intensity), 0.0, None)
            return [("", {"type": "point", "position": point(w[:3, 3]), "intensity": rgb(rad)})]
        if isinstance(g, ir.Camera | ir.Key):
            return []
        if g.kind not in ir.PATH_KINDS and is_degenerate(w[:3, :3]):  # paths are tubes in the world
            self.ctx.note("degenerate (flattened) transform: not exported")
            return []
        return shape_of(g.kind).mitsuba_nodes(self, s, w)
