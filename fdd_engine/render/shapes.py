"""Analytic ray intersection for the primitives, vectorised over rays.

Each primitive is intersected in its own CS: rays are carried there by the inverse of the object's
world matrix without renormalising the direction, so the ray parameter t is the same in both spaces
and object matrices may scale or shear. Paths are intersected in the world as a chain of capsules
(thin tubes of constant world radius `TUBE_RADIUS`).

Texture coordinates follow Table 3.1, normalised to [0, 1]^2 (docs/render.md):
  sphere    (θ, φ): u = φ/2π, v = (θ + π/2)/π        θ latitude in [-π/2, π/2], φ = atan2(y, x)
  cylinder  (h, φ): u = φ/2π, v = z/height on the side (h = z/r); caps: u = φ/2π, v = ρ/r
  plane     (x, y): u = x/width + 1/2, v = y/depth + 1/2
  path tube (t):    u = curve parameter, v = 1/2
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import ObjectState
from fdd_engine.space import at
from fdd_engine.space.curves import path_for, sample
from fdd_lang import ir

Array = NDArray[np.float64]
IntArray = NDArray[np.intp]

__all__ = ["TUBE_RADIUS", "TUBE_SAMPLES", "Hit", "Primitive", "Tracer", "make_primitive"]

#: Radius (world metres) of the tube a path is rendered as.
TUBE_RADIUS = 0.02
#: Number of capsules a path is approximated by.
TUBE_SAMPLES = 48

_TWO_PI = 2.0 * np.pi
_CHUNK = 8  # segments per bounding sphere in the tube's first culling level


def _phi(x: Array, y: Array) -> Array:
    return np.mod(np.arctan2(y, x), _TWO_PI)


def _first_root(a: Array, b: Array, c: Array, tmin: float) -> Array:
    """Smallest root > tmin of a t² + 2b t + c = 0, inf where none."""
    disc = b * b - a * c
    ok = (disc >= 0) & (a > 0)
    sq = np.sqrt(np.where(ok, disc, 0.0))
    safe_a = np.where(ok, a, 1.0)
    t1 = (-b - sq) / safe_a
    t2 = (-b + sq) / safe_a
    t = np.where(t1 > tmin, t1, np.where(t2 > tmin, t2, np.inf))
    return np.where(ok, t, np.inf)


def _sphere_candidates(ro: Array, rd: Array, centre: Array, radius: Array) -> tuple[IntArray, IntArray]:
    """(ray, sphere) index pairs where unit ray i passes within radius[k] of centre[k], ahead of it."""
    ro_c = ro @ centre.T
    rd_c = rd @ centre.T
    ro_rd = np.einsum("ij,ij->i", ro, rd)
    oc2 = np.einsum("ij,ij->i", centre, centre)[None, :] - 2.0 * ro_c + np.einsum("ij,ij->i", ro, ro)[:, None]
    along = rd_c - ro_rd[:, None]
    cand = (oc2 - along * along <= radius[None, :] ** 2) & (along > -radius[None, :])
    ri, ki = np.nonzero(cand)
    return ri, ki


def _capsule(ro: Array, rd: Array, a: Array, b: Array, r: float) -> Array:
    """Entry distance of unit rays (M, 3) into capsules a-b (M, 3) of radius r; inf where missed.

    The body is the cylinder between the end spheres (a quadratic in t after projecting out the
    axis); the ends are spheres. Rays starting inside a capsule report no hit."""
    r2 = r * r
    ba = b - a
    oa = ro - a
    baba = np.einsum("ij,ij->i", ba, ba)
    bard = np.einsum("ij,ij->i", ba, rd)
    baoa = np.einsum("ij,ij->i", ba, oa)
    rdoa = np.einsum("ij,ij->i", rd, oa)
    oaoa = np.einsum("ij,ij->i", oa, oa)
    qa = baba - bard * bard
    qb = baba * rdoa - baoa * bard
    qc = baba * oaoa - baoa * baoa - r2 * baba
    h = qb * qb - qa * qc
    t = np.full(h.shape, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        body = (h >= 0) & (qa > 1e-300)
        tb = (-qb - np.sqrt(np.where(body, h, 0.0))) / np.where(body, qa, 1.0)
        y = baoa + tb * bard
        body &= (y > 0) & (y < baba)
        t = np.where(body, tb, t)
        for cap in (a, b):
            oc = ro - cap
            bb = np.einsum("ij,ij->i", rd, oc)
            cc = np.einsum("ij,ij->i", oc, oc) - r2
            hh = bb * bb - cc
            tc = -bb - np.sqrt(np.where(hh >= 0, hh, 0.0))
            t = np.where((hh >= 0) & (tc < t), tc, t)
    return t


@dataclass
class Primitive:
    """One drawable object of a frame, ready for ray queries."""

    index: int
    state: ObjectState
    world: Array
    inverse: Array

    def hit(self, o: Array, d: Array, tmin: float) -> tuple[Array, IntArray]:
        """(t (N,), aux (N,)) for world rays; t = inf where missed. aux is shape-specific."""
        oo = at.apply_points(self.inverse, o)
        dd = at.apply_directions(self.inverse, d)
        return self._hit_local(oo, dd, tmin)

    def surface(self, p_world: Array, aux: IntArray) -> tuple[Array, Array, Array]:
        """(world normal (N, 3) unit, local point (N, 3), uv (N, 2)) at world hit points."""
        local = at.apply_points(self.inverse, p_world)
        n_local, uv = self._surface_local(local, aux)
        n = n_local @ self.inverse[:3, :3]  # inverse-transpose applied to row vectors
        n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300)
        return n, local, uv

    def _hit_local(self, o: Array, d: Array, tmin: float) -> tuple[Array, IntArray]:
        raise NotImplementedError

    def _surface_local(self, p: Array, aux: IntArray) -> tuple[Array, Array]:
        raise NotImplementedError


@dataclass
class SpherePrim(Primitive):
    radius: float

    def _hit_local(self, o: Array, d: Array, tmin: float) -> tuple[Array, IntArray]:
        a = np.einsum("ij,ij->i", d, d)
        b = np.einsum("ij,ij->i", o, d)
        c = np.einsum("ij,ij->i", o, o) - self.radius**2
        return _first_root(a, b, c, tmin), np.zeros(len(a), dtype=np.intp)

    def _surface_local(self, p: Array, aux: IntArray) -> tuple[Array, Array]:
        r = self.radius
        theta = np.arcsin(np.clip(p[:, 2] / r, -1.0, 1.0))
        uv = np.stack([_phi(p[:, 0], p[:, 1]) / _TWO_PI, (theta + np.pi / 2) / np.pi], axis=-1)
        return p / r, uv


@dataclass
class CylinderPrim(Primitive):
    radius: float
    height: float

    def _hit_local(self, o: Array, d: Array, tmin: float) -> tuple[Array, IntArray]:
        r, h = self.radius, self.height
        a = d[:, 0] ** 2 + d[:, 1] ** 2
        b = o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1]
        c = o[:, 0] ** 2 + o[:, 1] ** 2 - r * r
        disc = b * b - a * c
        ok = (disc >= 0) & (a > 0)
        sq = np.sqrt(np.where(ok, disc, 0.0))
        sa = np.where(ok, a, 1.0)
        best = np.full(len(a), np.inf)
        aux = np.zeros(len(a), dtype=np.intp)  # 0 side, 1 bottom cap, 2 top cap
        for t in ((-b - sq) / sa, (-b + sq) / sa):
            z = o[:, 2] + t * d[:, 2]
            good = ok & (t > tmin) & (z >= 0) & (z <= h) & (t < best)
            best = np.where(good, t, best)
            aux = np.where(good, 0, aux)
        with np.errstate(divide="ignore", invalid="ignore"):
            for cap, zc in ((1, 0.0), (2, h)):
                t = (zc - o[:, 2]) / d[:, 2]
                x = o[:, 0] + t * d[:, 0]
                y = o[:, 1] + t * d[:, 1]
                good = np.isfinite(t) & (t > tmin) & (x * x + y * y <= r * r) & (t < best)
                best = np.where(good, t, best)
                aux = np.where(good, cap, aux)
        return best, aux

    def _surface_local(self, p: Array, aux: IntArray) -> tuple[Array, Array]:
        r, h = self.radius, self.height
        phi = _phi(p[:, 0], p[:, 1])
        side = aux == 0
        n = np.zeros_like(p)
        n[:, 0] = np.where(side, p[:, 0] / r, 0.0)
        n[:, 1] = np.where(side, p[:, 1] / r, 0.0)
        n[:, 2] = np.where(side, 0.0, np.where(aux == 1, -1.0, 1.0))
        rho = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2) / r
        v = np.where(side, p[:, 2] / h if h > 0 else 0.0, rho)
        return n, np.stack([phi / _TWO_PI, v], axis=-1)


@dataclass
class PlanePrim(Primitive):
    width: float
    depth: float

    def _hit_local(self, o: Array, d: Array, tmin: float) -> tuple[Array, IntArray]:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[:, 2] / d[:, 2]
            x = o[:, 0] + t * d[:, 0]
            y = o[:, 1] + t * d[:, 1]
        good = np.isfinite(t) & (t > tmin) & (np.abs(x) <= self.width / 2) & (np.abs(y) <= self.depth / 2)
        return np.where(good, t, np.inf), np.zeros(len(t), dtype=np.intp)

    def _surface_local(self, p: Array, aux: IntArray) -> tuple[Array, Array]:
        n = np.zeros_like(p)
        n[:, 2] = 1.0
        uv = np.stack([p[:, 0] / self.width + 0.5, p[:, 1] / self.depth + 0.5], axis=-1)
        return n, uv


@dataclass
class TubePrim(Primitive):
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
        for i in range(0, len(self.a), _CHUNK):
            pts = np.concatenate([self.a[i:i + _CHUNK], self.b[i:i + _CHUNK]])
            c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
            mids.append(c)
            halves.append(float(np.max(np.linalg.norm(pts - c, axis=1))) + self.radius)
        self.chunk_mid = np.array(mids)
        self.chunk_half = np.array(halves)

    def hit(self, o: Array, d: Array, tmin: float) -> tuple[Array, IntArray]:
        n = o.shape[0]
        best = np.full(n, np.inf)
        aux = np.zeros(n, dtype=np.intp)
        # bounding-sphere cull: most rays never come near a thin tube
        oc = o - self.centre
        dd = np.einsum("ij,ij->i", d, d)
        proj = np.einsum("ij,ij->i", oc, d) / dd
        dist2 = np.einsum("ij,ij->i", oc, oc) - proj * proj * dd
        near = np.nonzero(dist2 <= self.bound**2)[0]
        if near.size == 0:
            return best, aux
        scale = np.sqrt(dd[near])
        ro = o[near]
        rd = d[near] / scale[:, None]
        # two-level culling: bounding spheres of chunks of segments for all rays (matrix products),
        # then of single segments for the (ray, segment) pairs left
        ri, ci = _sphere_candidates(ro, rd, self.chunk_mid, self.chunk_half)
        if ri.size == 0:
            return best, aux
        ri = np.repeat(ri, _CHUNK)
        ki = (ci[:, None] * _CHUNK + np.arange(_CHUNK)[None, :]).reshape(-1)
        keep = ki < len(self.a)
        ri, ki = ri[keep], ki[keep]
        oc = self.seg_mid[ki] - ro[ri]
        along = np.einsum("ij,ij->i", oc, rd[ri])
        h2 = self.seg_half[ki] ** 2
        keep = (np.einsum("ij,ij->i", oc, oc) - along * along <= h2) & (along > -self.seg_half[ki])
        ri, ki = ri[keep], ki[keep]
        if ri.size == 0:
            return best, aux
        t = _capsule(ro[ri], rd[ri], self.a[ki], self.b[ki], self.radius) / scale[ri]
        t = np.where(t > tmin, t, np.inf)
        # closest candidate per ray: sort by (ray, t) and keep each ray's first
        order = np.lexsort((t, ri))
        ri, ki, t = ri[order], ki[order], t[order]
        first = np.ones(ri.size, dtype=bool)
        first[1:] = ri[1:] != ri[:-1]
        rows = near[ri[first]]
        best[rows] = t[first]
        aux[rows] = ki[first]
        return best, aux

    def surface(self, p_world: Array, aux: IntArray) -> tuple[Array, Array, Array]:
        a = self.a[aux]
        ab = self.b[aux] - a
        len2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        s = np.clip(np.einsum("ij,ij->i", p_world - a, ab) / len2, 0.0, 1.0)
        axis = a + s[:, None] * ab
        n = p_world - axis
        n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300)
        k = len(self.a)
        uv = np.stack([(aux + s) / k, np.full(len(s), 0.5)], axis=-1)
        return n, at.apply_points(self.inverse, p_world), uv


def make_primitive(index: int, state: ObjectState, tube_radius: float = TUBE_RADIUS) -> Primitive | None:
    """The ray-traceable form of an object, or None for objects that have no surface (lights, keys...)."""
    g = state.obj.geometry
    world = np.asarray(state.world, dtype=np.float64)
    try:
        inv = at.invert_general(world)
    except ValueError:
        return None  # a degenerate (flattened) object has no visible surface
    if isinstance(g, ir.Sphere):
        return SpherePrim(index, state, world, inv, radius=float(g.radius))
    if isinstance(g, ir.Cylinder):
        return CylinderPrim(index, state, world, inv, radius=float(g.radius), height=float(g.height))
    if isinstance(g, ir.Plane):
        return PlanePrim(index, state, world, inv, width=float(g.width), depth=float(g.depth))
    path = path_for(g)
    if path is not None:
        pts = at.apply_points(world, sample(path, TUBE_SAMPLES + 1))
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        bound = float(np.max(np.linalg.norm(pts - centre, axis=1))) + tube_radius
        return TubePrim(index, state, world, inv, a=pts[:-1].copy(), b=pts[1:].copy(), radius=tube_radius,
                        centre=centre, bound=bound)
    return None


@dataclass
class Hit:
    """Closest hits of a batch of rays. `prim` is -1 and `t` inf where a ray hit nothing."""

    t: Array
    prim: IntArray
    aux: IntArray

    @property
    def mask(self) -> NDArray[np.bool_]:
        return self.prim >= 0


class Tracer:
    """The primitives of one frame and the two queries a ray tracer needs."""

    def __init__(self, primitives: list[Primitive]) -> None:
        self.primitives = primitives

    @staticmethod
    def from_states(states: list[ObjectState] | tuple[ObjectState, ...],
                    tube_radius: float = TUBE_RADIUS) -> Tracer:
        prims: list[Primitive] = []
        for s in states:
            if not s.exists:
                continue
            p = make_primitive(len(prims), s, tube_radius)
            if p is not None:
                prims.append(p)
        return Tracer(prims)

    def intersect(self, o: Array, d: Array, tmin: float = 1e-9) -> Hit:
        n = o.shape[0]
        best = np.full(n, np.inf)
        prim = np.full(n, -1, dtype=np.intp)
        aux = np.zeros(n, dtype=np.intp)
        for p in self.primitives:
            t, a = p.hit(o, d, tmin)
            closer = t < best
            best = np.where(closer, t, best)
            prim = np.where(closer, p.index, prim)
            aux = np.where(closer, a, aux)
        return Hit(best, prim, aux)

    def occluded(self, o: Array, d: Array, tmax: Array | float, tmin: float = 1e-9) -> NDArray[np.bool_]:
        """True where something lies on the ray strictly between tmin and tmax (shadow rays)."""
        n = o.shape[0]
        blocked = np.zeros(n, dtype=bool)
        tmax = np.broadcast_to(np.asarray(tmax, dtype=np.float64), (n,))
        for p in self.primitives:
            todo = np.nonzero(~blocked)[0]
            if todo.size == 0:
                break
            t, _ = p.hit(o[todo], d[todo], tmin)
            blocked[todo[t < tmax[todo]]] = True
        return blocked
