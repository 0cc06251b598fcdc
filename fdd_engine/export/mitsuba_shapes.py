"""Our objects as Mitsuba nodes (docs/mitsuba.md, "Shapes"): lights as point emitters, drawable kinds
through their shape module's `mitsuba_nodes` (fdd_engine.shapes), with the helpers they share.

Each object's world matrix is used as to_world with the primitive's own size composed in (sphere:
`sphere`, cylinder: `cylinder` + two `disk` caps, plane: `rectangle`, path: `linearcurve`). Where W
would distort an analytic sphere or cylinder (non-uniform scale, shear, mirror), a tessellated PLY
mesh with the same (u, v) is written instead, so the export stays exact up to the tessellation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export.mitsuba_nodes import File, Node, matrix, point, rgb
from fdd_engine.export.mitsuba_resources import Resources
from fdd_engine.export.mitsuba_surface import SurfaceContext, UVMap, area_emitter, surface_bsdf
from fdd_engine.frame import ObjectState
from fdd_engine.shapes import shape_of
from fdd_engine.shapes.tube import TUBE_RADIUS, TUBE_SAMPLES
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["MESH_SEGMENTS", "TUBE_RADIUS", "TUBE_SAMPLES", "ShapeBuilder", "cylinder_is_analytic",
           "is_degenerate", "is_similarity", "scale", "translate"]

MESH_SEGMENTS = 128
"""Segments around a tessellated sphere or cylinder (half as many from pole to pole)."""



def scale(x: float, y: float, z: float) -> Array:
    return np.diag([x, y, z, 1.0])


def translate(x: float, y: float, z: float) -> Array:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def is_degenerate(lin: Array) -> bool:
    """A basis that flattens space (a zero or dependent axis): nothing visible to export."""
    norms = np.linalg.norm(lin, axis=0)
    if not np.all(norms > 0) or not np.all(np.isfinite(lin)):
        return True
    return abs(float(np.linalg.det(lin / norms))) < 1e-12


def is_similarity(lin: Array, tol: float = 1e-7) -> bool:
    """A rotation times a positive uniform scale."""
    g = lin.T @ lin
    s2 = float(np.trace(g)) / 3.0
    return s2 > 0 and float(np.linalg.det(lin)) > 0 and bool(np.all(np.abs(g - s2 * np.eye(3)) <= tol * s2))


def cylinder_is_analytic(lin: Array, tol: float = 1e-7) -> bool:
    """Mitsuba's cylinder keeps a circular cross-section: x, y columns orthogonal, equal length, z ⟂ both."""
    g = lin.T @ lin
    r2 = 0.5 * (g[0, 0] + g[1, 1])
    scale = max(r2, g[2, 2], 1e-300)
    off = (abs(g[0, 1]), abs(g[0, 2]), abs(g[1, 2]))
    return (float(np.linalg.det(lin)) > 0 and abs(g[0, 0] - g[1, 1]) <= tol * scale
            and all(o <= tol * scale for o in off))


# --------------------------------------------------------------------------- objects


@dataclass
class ShapeBuilder:
    resources: Resources
    ctx: SurfaceContext

    def dress(self, node: Node, s: ObjectState, uvmap: UVMap | None, stem: str) -> Node:
        """The node with the object's BSDF (textures baked through uvmap) and area emitter."""
        node["bsdf"] = surface_bsdf(s.surface, uvmap, self.ctx, stem)
        emitter = area_emitter(s.surface)
        if emitter is not None:
            node["emitter"] = emitter
        return node

    def mesh(self, stem: str, mesh: tuple[Array, Array, Array, NDArray[np.int64]], to_world: Array) -> Node:
        """A PLY mesh node (written to the scene's resources)."""
        pos, nrm, uv, faces = mesh
        path = self.resources.mesh(stem, pos, nrm, uv, faces)
        return {"type": "ply", "filename": File(path), "to_world": matrix(to_world), "face_normals": False}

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
        if isinstance(g, ir.Sphere | ir.Cylinder | ir.Plane) and is_degenerate(w[:3, :3]):
            self.ctx.note("degenerate (flattened) transform: not exported")
            return []
        return shape_of(g.kind).mitsuba_nodes(self, s, w)
