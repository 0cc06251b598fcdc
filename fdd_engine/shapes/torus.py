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

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.render.jit_textures import pymod
from fdd_engine.shapes.segments import Segments, closed, concat
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.export.mitsuba_build import ShapeBuilder
    from fdd_engine.export.mitsuba_nodes import Node
    from fdd_engine.export.mitsuba_surface import UVMap
    from fdd_engine.frame import ObjectState

Array = NDArray[np.float64]

__all__ = ["CONVEX", "EXAMPLES", "IR", "KERNEL_ID", "KINDS", "intersect", "bounds", "mesh",
           "mitsuba_nodes", "outline", "params", "surface"]

IR = ir.Torus
KINDS = ("torus",)
KERNEL_ID = 4
CONVEX = False
"""Not convex: a ray leaving it may meet it again (no shadow-ray shortcut)."""
EXAMPLES = (ir.Torus(0.9, 0.3),)
"""One geometry per kind, for the completeness test and the JIT warm-up."""
MERIDIANS = 16
"""Tube circles (constant φ) of the wireframe."""
PARALLELS = 4
"""Circles of constant ψ of the wireframe: outer and inner equator, top and bottom."""
CIRCLE_SEGMENTS = 24
RING_SEGMENTS = 64
MESH_AROUND, MESH_TUBE = 192, 96
"""Mitsuba mesh: quads around the axis and around the tube."""
_INF = np.inf
_TWO_PI = 2.0 * np.pi
_NEWTON_STEPS = 100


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


# --------------------------------------------------------------------------- the ray test


@njit(inline="always", **JIT_OPTS)
def _poly(deg: int, c3: float, c2: float, c1: float, c0: float, s: float) -> tuple[float, float]:
    """Value and slope at s of the monic quartic s⁴ + c3·s³ + c2·s² + c1·s + c0 (deg 4) or of its
    derivative 4s³ + 3c3·s² + 2c2·s + c1 (deg 3)."""
    if deg == 4:
        return (((s + c3) * s + c2) * s + c1) * s + c0, ((4.0 * s + 3.0 * c3) * s + 2.0 * c2) * s + c1
    return ((4.0 * s + 3.0 * c3) * s + 2.0 * c2) * s + c1, (12.0 * s + 6.0 * c3) * s + 2.0 * c2


@njit(inline="always", **JIT_OPTS)
def _root(deg: int, c3: float, c2: float, c1: float, c0: float, lo: float, hi: float, flo: float) -> float:
    """The root in [lo, hi] of `_poly` where f(lo) = flo and f(hi) have opposite signs: Newton steps
    kept inside the bracket, bisection where a step would leave it or not halve the error."""
    x = 0.5 * (lo + hi)
    step_before = hi - lo
    for _ in range(_NEWTON_STEPS):
        fx, dfx = _poly(deg, c3, c2, c1, c0, x)
        if fx == 0.0:
            return x
        if (fx < 0.0) == (flo < 0.0):
            lo, flo = x, fx
        else:
            hi = x
        nx = x - fx / dfx if dfx != 0.0 else lo - 1.0
        if nx <= lo or nx >= hi or abs(nx - x) > 0.5 * step_before:
            nx = 0.5 * (lo + hi)
        step_before = abs(nx - x)
        if step_before <= 1e-15 * (1.0 + abs(x)) or hi - lo <= 1e-15 * (1.0 + abs(x)):
            return nx
        x = nx
    return x


@njit(inline="always", **JIT_OPTS)
def _monotone_cuts(deg: int, c3: float, c2: float, c1: float, c0: float, lo: float, hi: float,
                   cuts: tuple[float, float, float]) -> tuple[float, float, float]:
    """The roots inside (lo, hi) of `_poly(deg)`'s derivative, ascending, inf-padded; for deg 3 (the
    quartic's derivative) from a quadratic, for deg 4 from the cubic via deg 3 (cuts: its own)."""
    if deg == 3:
        # 12s² + 6c3·s + 2c2 = 0, the stable way (no cancellation between -b and the root)
        a, b, c = 12.0, 6.0 * c3, 2.0 * c2
        disc = b * b - 4.0 * a * c
        if disc <= 0.0:
            return _INF, _INF, _INF
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        r1 = q / a
        r2 = c / q if q != 0.0 else r1
        if r1 > r2:
            r1, r2 = r2, r1
        out1 = r1 if lo < r1 < hi else _INF
        out2 = r2 if lo < r2 < hi else _INF
        if out1 == _INF:
            out1, out2 = out2, _INF
        return out1, out2, _INF
    # deg 4: the cubic derivative's roots, one per monotone piece of the cubic with a sign change
    f1 = f2 = f3 = _INF
    n = 0
    a = lo
    fa, _ = _poly(3, c3, c2, c1, c0, a)
    for i in range(3):
        b = cuts[i] if cuts[i] < hi else hi
        fb, _ = _poly(3, c3, c2, c1, c0, b)
        x = _INF
        if fa == 0.0 and a > lo:
            x = a
        elif (fa < 0.0) != (fb < 0.0) and fb != 0.0 and fa != 0.0:
            x = _root(3, c3, c2, c1, c0, a, b, fa)
        if x != _INF:
            if n == 0:
                f1 = x
            elif n == 1:
                f2 = x
            else:
                f3 = x
            n += 1
        a, fa = b, fb
        if b >= hi:
            break
    return f1, f2, f3


@njit(**JIT_OPTS)
def intersect(big: float, small: float, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float,
              tmin: float) -> tuple[float, int]:
    """Closest hit t > tmin of the ray o + t·d (object CS, d not unit), inf where none; aux 0."""
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    if not length > 0.0:
        return _INF, 0
    ux, uy, uz = dx / length, dy / length, dz / length
    # the bounding sphere |p| <= R + r: the interval of the (unit) ray inside it
    bound = big + small
    b = ox * ux + oy * uy + oz * uz
    c = ox * ox + oy * oy + oz * oz - bound * bound
    disc = b * b - c
    if not disc > 0.0:
        return _INF, 0
    sq = math.sqrt(disc)
    start = max(-b - sq, tmin * length)
    stop = -b + sq
    if not start < stop:
        return _INF, 0
    # the quartic in s = λ - start (λ the unit ray's parameter), from a start point on or in the sphere
    px, py, pz = ox + start * ux, oy + start * uy, oz + start * uz
    pd = px * ux + py * uy + pz * uz
    k = px * px + py * py + pz * pz + big * big - small * small
    r2 = 4.0 * big * big
    dxy = ux * ux + uy * uy
    c3 = 4.0 * pd
    c2 = 4.0 * pd * pd + 2.0 * k - r2 * dxy
    c1 = 4.0 * pd * k - 2.0 * r2 * (px * ux + py * uy)
    c0 = k * k - r2 * (px * px + py * py)
    hi = stop - start
    c_a, c_b, c_c = _monotone_cuts(3, c3, c2, c1, c0, 0.0, hi, (_INF, _INF, _INF))
    cuts = _monotone_cuts(4, c3, c2, c1, c0, 0.0, hi, (c_a, c_b, c_c))
    lo = 0.0
    flo, _ = _poly(4, c3, c2, c1, c0, lo)
    for i in range(4):
        top = cuts[i] if i < 3 and cuts[i] < hi else hi
        ftop, _ = _poly(4, c3, c2, c1, c0, top)
        if ftop == 0.0 and top > 0.0:
            return (start + top) / length, 0
        if (flo < 0.0) != (ftop < 0.0) and flo != 0.0:
            s = _root(4, c3, c2, c1, c0, lo, top, flo)
            return (start + s) / length, 0
        lo, flo = top, ftop
        if top >= hi:
            break
    return _INF, 0


@njit(**JIT_OPTS)
def surface(big: float, small: float, aux: int, lx: float, ly: float, lz: float,
            need_uv: bool) -> tuple[float, float, float, float, float]:
    """Object-space normal (not unit: from the tube's centre circle to the point) and (u, v) at the
    object-space hit (lx, ly, lz)."""
    rho = math.sqrt(lx * lx + ly * ly)
    f = 1.0 - big / rho if rho > 0.0 else 0.0
    mx, my, mz = lx * f, ly * f, lz
    u = 0.0
    v = 0.0
    if need_uv:
        u = pymod(math.atan2(ly, lx), _TWO_PI) / _TWO_PI
        v = pymod(math.atan2(lz, rho - big), _TWO_PI) / _TWO_PI
    return mx, my, mz, u, v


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
