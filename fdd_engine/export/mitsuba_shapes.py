"""Our primitives as Mitsuba shapes (docs/mitsuba.md, "Shapes").

Each object's world matrix is used as to_world with the primitive's own size composed in:
  sphere(r)        `sphere`, to_world = W·S(r)             (analytic: needs W a similarity, det > 0)
  cylinder(r, h)   `cylinder`, to_world = W·S(r, r, h)      (analytic: W's x, y columns orthogonal and of
                   equal length, z orthogonal to both) + two `disk` caps (Mitsuba's cylinder is open):
                   top W·T(0,0,h)·S(r,r,1), bottom W·S(r,r,1)·F with F = diag(1,-1,-1) (normal -z)
  plane(w, d)      `rectangle` ([-1,1]², normal +z), to_world = W·S(w/2, d/2, 1)
  path             `linearcurve` through TUBE_SAMPLES+1 world points of the curve, radius TUBE_RADIUS
Where W would distort an analytic sphere or cylinder (non-uniform scale, shear, mirror), a
tessellated PLY mesh with the same (u, v) is written instead, so the export stays exact up to the
tessellation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export.mitsuba_nodes import File, Node, matrix, point, rgb
from fdd_engine.export.mitsuba_resources import Resources
from fdd_engine.export.mitsuba_surface import TEXTURE_RES, SurfaceContext, UVMap, area_emitter, surface_bsdf
from fdd_engine.frame import ObjectState
from fdd_engine.render.shapes import TUBE_RADIUS, TUBE_SAMPLES
from fdd_engine.space.curves import path_for, sample
from fdd_lang import ir

Array = NDArray[np.float64]


MESH_SEGMENTS = 128
"""Segments around a tessellated sphere or cylinder (half as many from pole to pole)."""

_TWO_PI = 2.0 * math.pi
_FLIP = np.diag([1.0, -1.0, -1.0, 1.0])


def _scale(x: float, y: float, z: float) -> Array:
    return np.diag([x, y, z, 1.0])


def _translate(x: float, y: float, z: float) -> Array:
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


# --------------------------------------------------------------------------- uv maps (baking)


def sphere_uv(r: float) -> UVMap:
    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        phi, polar = _TWO_PI * u, math.pi * v
        p = r * np.stack([np.sin(polar) * np.cos(phi), np.sin(polar) * np.sin(phi), np.cos(polar)], axis=-1)
        return p, np.stack([u, 1.0 - v], axis=-1)  # ours: v = (latitude + π/2)/π, up

    return UVMap("sphere", TEXTURE_RES, TEXTURE_RES // 2, to_object)


def cylinder_side_uv(r: float, h: float) -> UVMap:
    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        phi = _TWO_PI * u
        p = np.stack([r * np.cos(phi), r * np.sin(phi), h * v], axis=-1)
        return p, np.stack([u, v], axis=-1)

    return UVMap("side", TEXTURE_RES, TEXTURE_RES // 2, to_object)


def cap_uv(r: float, z: float, bottom: bool) -> UVMap:
    """Mitsuba's disk: u = radius fraction, v = angle / 2π (in the disk's own, possibly flipped, frame)."""

    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        phi_d = _TWO_PI * v
        y = r * u * np.sin(phi_d)
        p = np.stack([r * u * np.cos(phi_d), -y if bottom else y, np.full_like(u, z)], axis=-1)
        ours_u = np.mod(1.0 - v, 1.0) if bottom else v
        return p, np.stack([ours_u, u], axis=-1)

    return UVMap("bottom" if bottom else "top", TEXTURE_RES // 4, TEXTURE_RES, to_object)


def plane_uv(w: float, d: float) -> UVMap:
    def to_object(u: Array, v: Array) -> tuple[Array, Array]:
        p = np.stack([(u - 0.5) * w, (v - 0.5) * d, np.zeros_like(u)], axis=-1)
        return p, np.stack([u, v], axis=-1)

    res = TEXTURE_RES
    aspect = w / d if d > 0 else 1.0
    wi, hi = (res, max(1, round(res / aspect))) if aspect >= 1 else (max(1, round(res * aspect)), res)
    return UVMap("plane", wi, hi, to_object, wrap="clamp")


# --------------------------------------------------------------------------- meshes


def sphere_mesh(n: int = MESH_SEGMENTS) -> tuple[Array, Array, Array, NDArray[np.int64]]:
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


def cylinder_mesh(n: int = MESH_SEGMENTS) -> tuple[Array, Array, Array, NDArray[np.int64]]:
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


# --------------------------------------------------------------------------- objects


@dataclass
class ShapeBuilder:
    resources: Resources
    ctx: SurfaceContext

    def _dress(self, node: Node, s: ObjectState, uvmap: UVMap | None, stem: str) -> Node:
        node["bsdf"] = surface_bsdf(s.surface, uvmap, self.ctx, stem)
        emitter = area_emitter(s.surface)
        if emitter is not None:
            node["emitter"] = emitter
        return node

    def _mesh(self, stem: str, mesh: tuple[Array, Array, Array, NDArray[np.int64]], to_world: Array) -> Node:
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
        if isinstance(g, ir.Sphere):
            r = float(g.radius)
            tw = w @ _scale(r, r, r)
            if is_similarity(tw[:3, :3]):
                node: Node = {"type": "sphere", "to_world": matrix(tw)}
            else:
                node = self._mesh(f"{name}-sphere", sphere_mesh(), tw)
            return [("", self._dress(node, s, sphere_uv(r), f"{name}"))]
        if isinstance(g, ir.Cylinder):
            r, h = float(g.radius), float(g.height)
            tw = w @ _scale(r, r, h)
            if cylinder_is_analytic(tw[:3, :3]):
                side: Node = {"type": "cylinder", "to_world": matrix(tw)}
            else:
                side = self._mesh(f"{name}-cylinder", cylinder_mesh(), tw)
            top = {"type": "disk", "to_world": matrix(w @ _translate(0, 0, h) @ _scale(r, r, 1))}
            bottom = {"type": "disk", "to_world": matrix(w @ _scale(r, r, 1) @ _FLIP)}
            return [("", self._dress(side, s, cylinder_side_uv(r, h), f"{name}-side")),
                    ("_top", self._dress(top, s, cap_uv(r, h, bottom=False), f"{name}-top")),
                    ("_bottom", self._dress(bottom, s, cap_uv(r, 0.0, bottom=True), f"{name}-bottom"))]
        if isinstance(g, ir.Plane):
            wd, dp = float(g.width), float(g.depth)
            node = {"type": "rectangle", "to_world": matrix(w @ _scale(wd / 2, dp / 2, 1))}
            return [("", self._dress(node, s, plane_uv(wd, dp), f"{name}"))]
        path = path_for(g)
        if path is not None:
            return self._curve(s, path, w)
        self.ctx.note(f"geometry kind '{g.kind}' has no Mitsuba form: not exported")
        return []

    def _curve(self, s: ObjectState, path: object, w: Array) -> list[tuple[str, Node]]:
        local = sample(path, TUBE_SAMPLES + 1)  # type: ignore[arg-type]
        pts = local @ w[:3, :3].T + w[:3, 3]
        if float(np.max(np.linalg.norm(pts - pts[0], axis=1))) <= 1e-12:
            self.ctx.note("path of zero length: not exported")
            return []
        filename = self.resources.curve(f"{s.obj.name}-curve", pts, TUBE_RADIUS)
        u = np.linspace(0.0, 1.0, TUBE_SAMPLES + 1)

        def to_object(uu: Array, vv: Array) -> tuple[Array, Array]:
            return local, np.stack([u, np.full_like(u, 0.5)], axis=-1)

        uvmap = UVMap("curve", TUBE_SAMPLES + 1, 1, to_object)
        node: Node = {"type": "linearcurve", "filename": File(filename)}
        node["bsdf"] = surface_bsdf(s.surface, uvmap, self.ctx, f"{s.obj.name}-curve")
        if area_emitter(s.surface) is not None:
            self.ctx.note("emission on paths is not exported (Mitsuba curves cannot carry area emitters)")
        return [("", node)]
