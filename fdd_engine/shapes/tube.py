"""Paths (Hermite curves, B-splines, parabola chains) drawn as thin tubes of constant world radius.

A path is sampled at TUBE_SAMPLES + 1 points of its curve (fdd_engine.space.curves), carried to the
world, and drawn as the chain of capsules between consecutive samples, intersected in the world.
Everything the engine knows about it: the packed segments and their bounding spheres, the wireframe
outline, the ray test and surface frame the render kernels compile, the Mitsuba export (a
`linearcurve` through the same points). Texture coordinates: u = curve parameter, v = 1/2; the hit's
aux is the segment index.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.shapes.layout import PF_BR, PF_BX, PF_P0, PI_CHUNK0, PI_NCHUNK, PI_NSEG, PI_SEG0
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

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KINDS", "TUBE_RADIUS", "TUBE_SAMPLES", "Tube", "build",
           "hit", "mitsuba_nodes", "outline", "surface"]

IR = (ir.HermiteCurve, ir.BSplineCurve, ir.ParabolaChain)
KINDS = ("hermite", "bspline", "parabola")
KERNEL_ID = 3
CONVEX = False
"""Not convex: a ray leaving it may meet it again (no shadow-ray shortcut)."""
EXAMPLES = (ir.HermiteCurve(((0, -2, 0.2), (2, 0.5, 1.4)), ((2, 1, 1), (1, 2, -1))),
            ir.BSplineCurve(((0, -2, 0.2), (1, -1.5, 1.8), (2, -0.5, 0.4), (2, 0.5, 1.4))),
            ir.ParabolaChain(((0, -2, 0.2), (1, 0, 0.4)), (0.6,)))
"""One geometry per kind, for the completeness test and the JIT warm-up."""
#: Radius (world metres) of the tube a path is rendered as.
TUBE_RADIUS = 0.02
#: Number of capsules a path is approximated by.
TUBE_SAMPLES = 48
#: Segments of the wireframe polyline.
OUTLINE_SEGMENTS = 64
CHUNK = 8
"""Segments per bounding sphere in the tube's first culling level."""
_INF = np.inf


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


@njit(**JIT_OPTS)
def _capsule(ax: float, ay: float, az: float, bx: float, by: float, bz: float, r: float, ox: float,
             oy: float, oz: float, dx: float, dy: float, dz: float) -> float:
    """Entry distance of the unit ray o + t·d into the capsule a-b of radius r, or inf. The body is
    the cylinder between the end spheres (a quadratic in t after projecting out the axis); the ends
    are spheres. A ray starting inside reports no hit."""
    r2 = r * r
    bax, bay, baz = bx - ax, by - ay, bz - az
    oax, oay, oaz = ox - ax, oy - ay, oz - az
    baba = bax * bax + bay * bay + baz * baz
    bard = bax * dx + bay * dy + baz * dz
    baoa = bax * oax + bay * oay + baz * oaz
    rdoa = dx * oax + dy * oay + dz * oaz
    oaoa = oax * oax + oay * oay + oaz * oaz
    qa = baba - bard * bard
    qb = baba * rdoa - baoa * bard
    qc = baba * oaoa - baoa * baoa - r2 * baba
    h = qb * qb - qa * qc
    t = _INF
    if h >= 0.0 and qa > 1e-300:
        tb = (-qb - math.sqrt(h)) / qa
        y = baoa + tb * bard
        if y > 0.0 and y < baba:
            t = tb
    for end in range(2):
        cx, cy, cz = (ax, ay, az) if end == 0 else (bx, by, bz)
        ocx, ocy, ocz = ox - cx, oy - cy, oz - cz
        bb = dx * ocx + dy * ocy + dz * ocz
        cc = ocx * ocx + ocy * ocy + ocz * ocz - r2
        hh = bb * bb - cc
        if hh >= 0.0:
            tc = -bb - math.sqrt(hh)
            if tc < t:
                t = tc
    return t


@njit(**JIT_OPTS)
def _near(cx: float, cy: float, cz: float, half: float, ox: float, oy: float, oz: float, dx: float,
          dy: float, dz: float) -> bool:
    """Unit ray passes within `half` of the centre, not entirely behind it (culling)."""
    vx, vy, vz = cx - ox, cy - oy, cz - oz
    along = vx * dx + vy * dy + vz * dz
    return vx * vx + vy * vy + vz * vz - along * along <= half * half and along > -half


@njit(inline="always", **JIT_OPTS)
def hit(pi: IntArray, pf: Array, seg: Array, chunk: Array, k: int, ox: float, oy: float, oz: float,
        dx: float, dy: float, dz: float, tmin: float, tmax: float, any_hit: bool,
        reference: bool) -> tuple[float, int]:
    """Tube k along one world ray: closest (or, with any_hit, some) hit in (tmin, tmax) and its
    segment. The reference variant tests every capsule; the fast one skips those whose bounding
    spheres (the tube's, a chunk's, a segment's) the ray misses."""
    best = _INF
    aux = 0
    cx, cy, cz, bound = pf[k, PF_BX], pf[k, PF_BX + 1], pf[k, PF_BX + 2], pf[k, PF_BR]
    ocx, ocy, ocz = ox - cx, oy - cy, oz - cz
    dd = dx * dx + dy * dy + dz * dz
    proj = (ocx * dx + ocy * dy + ocz * dz) / dd
    dist2 = ocx * ocx + ocy * ocy + ocz * ocz - proj * proj * dd
    if not reference and not dist2 <= bound * bound:
        return best, aux
    scale = math.sqrt(dd)
    ux, uy, uz = dx / scale, dy / scale, dz / scale
    s0, ns, c0, nc = pi[k, PI_SEG0], pi[k, PI_NSEG], pi[k, PI_CHUNK0], pi[k, PI_NCHUNK]
    r = pf[k, PF_P0]
    for c in range(nc):
        if not reference and not _near(chunk[c0 + c, 0], chunk[c0 + c, 1], chunk[c0 + c, 2],
                                       chunk[c0 + c, 3], ox, oy, oz, ux, uy, uz):
            continue
        for j in range(c * CHUNK, min((c + 1) * CHUNK, ns)):
            s = s0 + j
            if not reference and not _near(seg[s, 6], seg[s, 7], seg[s, 8], seg[s, 9], ox, oy, oz, ux, uy,
                                           uz):
                continue
            t = _capsule(seg[s, 0], seg[s, 1], seg[s, 2], seg[s, 3], seg[s, 4], seg[s, 5], r, ox, oy, oz,
                         ux, uy, uz) / scale
            if t > tmin and t < best:
                best = t
                aux = j
                if any_hit and not reference and t < tmax:
                    return best, aux
    return best, aux


@njit(inline="always", **JIT_OPTS)
def surface(pi: IntArray, seg: Array, k: int, aux: int, px: float, py: float,
            pz: float) -> tuple[float, float, float, float, float]:
    """Unit world normal and (u, v) at the world hit p on segment aux of tube k."""
    s = pi[k, PI_SEG0] + aux
    ax, ay, az = seg[s, 0], seg[s, 1], seg[s, 2]
    abx, aby, abz = seg[s, 3] - ax, seg[s, 4] - ay, seg[s, 5] - az
    len2 = max(abx * abx + aby * aby + abz * abz, 1e-300)
    f = ((px - ax) * abx + (py - ay) * aby + (pz - az) * abz) / len2
    f = min(max(f, 0.0), 1.0)
    nx, ny, nz = px - (ax + f * abx), py - (ay + f * aby), pz - (az + f * abz)
    norm = max(math.sqrt(nx * nx + ny * ny + nz * nz), 1e-300)
    return nx / norm, ny / norm, nz / norm, (aux + f) / pi[k, PI_NSEG], 0.5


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
