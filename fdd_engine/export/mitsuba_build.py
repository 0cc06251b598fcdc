"""What every shape module's Mitsuba export shares (fdd_engine/shapes/*.py `mitsuba_nodes`): the
node builder with its resources and surface context, and the matrix tests that choose between an
analytic Mitsuba primitive and a tessellated mesh. It knows no kind: `mitsuba_shapes` dispatches."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export.mitsuba_nodes import File, Node, matrix
from fdd_engine.export.mitsuba_resources import Resources
from fdd_engine.export.mitsuba_surface import SurfaceContext, UVMap, area_emitter, surface_bsdf
from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["MESH_SEGMENTS", "ShapeBuilder", "cylinder_is_analytic", "is_degenerate", "is_similarity",
           "scale", "translate"]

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
