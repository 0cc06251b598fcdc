"""Ray-primitive tests of the render kernel, one ray at a time (numba).

Closest hits take the first primitive on a tie. The fast variant adds culling steps that cannot
change an answer (docs/render.md, "Shortcuts"): world culling spheres with a margin, per-pixel
candidate lists, the eye's stored local position, any-hit shadow queries in a cheaper order; the
reference variant (reference=True) has none of them. Array layouts are those of jit_scene.py.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_scene import (
    CYLINDER,
    PF_BR,
    PF_BX,
    PF_CR2,
    PF_CX,
    PF_EYE,
    PF_NRM,
    PF_P0,
    PF_P1,
    PI_CHUNK0,
    PI_KIND,
    PI_NCHUNK,
    PI_NEEDS_UV,
    PI_NSEG,
    PI_SEG0,
    SPHERE,
    TUBE,
)
from fdd_engine.render.jit_textures import JIT_OPTS, pymod

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

_OPTS = JIT_OPTS
_INF = np.inf
_TWO_PI = 2.0 * np.pi
_CHUNK = 8
"""Segments per chunk of a tube's first culling level (shapes._CHUNK)."""
TMIN = 1e-9


@njit(inline="always", **_OPTS)
def _to_local_point(pf: Array, k: int, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (x * pf[k, 0] + y * pf[k, 1] + z * pf[k, 2] + pf[k, 3],
            x * pf[k, 4] + y * pf[k, 5] + z * pf[k, 6] + pf[k, 7],
            x * pf[k, 8] + y * pf[k, 9] + z * pf[k, 10] + pf[k, 11])


@njit(inline="always", **_OPTS)
def _to_local_dir(pf: Array, k: int, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (x * pf[k, 0] + y * pf[k, 1] + z * pf[k, 2],
            x * pf[k, 4] + y * pf[k, 5] + z * pf[k, 6],
            x * pf[k, 8] + y * pf[k, 9] + z * pf[k, 10])


@njit(**_OPTS)
def _sphere(r: float, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float,
            tmin: float) -> float:
    a = dx * dx + dy * dy + dz * dz
    b = ox * dx + oy * dy + oz * dz
    c = ox * ox + oy * oy + oz * oz - r * r
    disc = b * b - a * c
    if not (disc >= 0.0 and a > 0.0):
        return _INF
    sq = math.sqrt(disc)
    t1 = (-b - sq) / a
    if t1 > tmin:
        return t1
    t2 = (-b + sq) / a
    if t2 > tmin:
        return t2
    return _INF


@njit(**_OPTS)
def _cylinder(r: float, h: float, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float,
              tmin: float) -> tuple[float, int]:
    """Closest hit of the capped cylinder: (t, 0 side | 1 bottom cap | 2 top cap)."""
    best = _INF
    aux = 0
    a = dx * dx + dy * dy
    b = ox * dx + oy * dy
    c = ox * ox + oy * oy - r * r
    disc = b * b - a * c
    if disc >= 0.0 and a > 0.0:
        sq = math.sqrt(disc)
        for sgn in (-1.0, 1.0):
            t = (-b + sgn * sq) / a
            z = oz + t * dz
            if t > tmin and z >= 0.0 and z <= h and t < best:
                best = t
                aux = 0
    rr = r * r
    for cap in (1, 2):
        zc = 0.0 if cap == 1 else h
        t = (zc - oz) / dz
        x = ox + t * dx
        y = oy + t * dy
        if math.isfinite(t) and t > tmin and x * x + y * y <= rr and t < best:
            best = t
            aux = cap
    return best, aux


@njit(**_OPTS)
def _plane(w: float, d: float, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float,
           tmin: float) -> float:
    t = -oz / dz
    x = ox + t * dx
    y = oy + t * dy
    if math.isfinite(t) and t > tmin and abs(x) <= w / 2 and abs(y) <= d / 2:
        return t
    return _INF


@njit(**_OPTS)
def _capsule(ax: float, ay: float, az: float, bx: float, by: float, bz: float, r: float, ox: float,
             oy: float, oz: float, dx: float, dy: float, dz: float) -> float:
    """shapes._capsule for one unit ray and the capsule a-b: entry distance or inf."""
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


@njit(**_OPTS)
def _near(cx: float, cy: float, cz: float, half: float, ox: float, oy: float, oz: float, dx: float,
          dy: float, dz: float) -> bool:
    """Unit ray passes within `half` of the centre, not entirely behind it (culling)."""
    vx, vy, vz = cx - ox, cy - oy, cz - oz
    along = vx * dx + vy * dy + vz * dz
    return vx * vx + vy * vy + vz * vz - along * along <= half * half and along > -half


@njit(inline="always", **_OPTS)
def _tube(pi: IntArray, pf: Array, seg: Array, chunk: Array, k: int, ox: float, oy: float, oz: float,
          dx: float, dy: float, dz: float, tmin: float, tmax: float, any_hit: bool,
          reference: bool) -> tuple[float, int]:
    """A path's tube along one world ray: closest (or, with any_hit, some) hit in (tmin, tmax).
    The reference variant tests every capsule; the fast one skips those whose bounding spheres
    (the tube's, a chunk's, a segment's) the ray misses."""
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
        for j in range(c * _CHUNK, min((c + 1) * _CHUNK, ns)):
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


@njit(inline="always", **_OPTS)
def _culled(pf: Array, k: int, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float) -> bool:
    """True when the ray (t > 0) certainly misses primitive k's culling sphere, so its test can be
    skipped without changing any result (the sphere has a margin far above round-off)."""
    cx, cy, cz = pf[k, PF_CX] - ox, pf[k, PF_CX + 1] - oy, pf[k, PF_CX + 2] - oz
    r2 = pf[k, PF_CR2]
    oc2 = cx * cx + cy * cy + cz * cz
    if oc2 <= r2:
        return False  # the ray starts inside
    along = cx * dx + cy * dy + cz * dz
    if along <= 0.0:
        return True  # starts outside, heading away
    dd = dx * dx + dy * dy + dz * dz
    return oc2 * dd - along * along > r2 * dd


@njit(inline="always", **_OPTS)
def hit_prim(pi: IntArray, pf: Array, seg: Array, chunk: Array, k: int, ox: float, oy: float, oz: float,
             dx: float, dy: float, dz: float, tmin: float, tmax: float, any_hit: bool,
             from_eye: bool, reference: bool) -> tuple[float, int]:
    """Primitive k's hit along a world ray: (t, aux), t = inf where missed. from_eye: the ray starts
    at the eye, whose local position is stored (PF_EYE). reference: no culling, no stored eye."""
    if not reference and _culled(pf, k, ox, oy, oz, dx, dy, dz):
        return _INF, 0
    kind = pi[k, PI_KIND]
    if kind == TUBE:
        return _tube(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, tmin, tmax, any_hit, reference)
    if from_eye and not reference:
        lx, ly, lz = pf[k, PF_EYE], pf[k, PF_EYE + 1], pf[k, PF_EYE + 2]
    else:
        lx, ly, lz = _to_local_point(pf, k, ox, oy, oz)
    ex, ey, ez = _to_local_dir(pf, k, dx, dy, dz)
    if kind == SPHERE:
        return _sphere(pf[k, PF_P0], lx, ly, lz, ex, ey, ez, tmin), 0
    if kind == CYLINDER:
        return _cylinder(pf[k, PF_P0], pf[k, PF_P1], lx, ly, lz, ex, ey, ez, tmin)
    return _plane(pf[k, PF_P0], pf[k, PF_P1], lx, ly, lz, ex, ey, ez, tmin), 0


@njit(inline="always", **_OPTS)
def intersect(pi: IntArray, pf: Array, seg: Array, chunk: Array, cand: IntArray, ncand: int, ox: float,
              oy: float, oz: float, dx: float, dy: float, dz: float,
              reference: bool) -> tuple[float, int, int]:
    """Closest hit of one ray from the eye over the candidate primitives cand[:ncand] (ascending, so
    the first primitive wins a tie): (t, primitive or -1, aux)."""
    best = _INF
    prim = -1
    aux = 0
    for j in range(ncand):
        k = cand[j]
        t, a = hit_prim(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, TMIN, _INF, False, True, reference)
        if t < best:
            best = t
            prim = k
            aux = a
    return best, prim, aux


@njit(inline="always", **_OPTS)
def occluded(pi: IntArray, pf: Array, seg: Array, chunk: Array, last: IntArray, li: int, skip: int,
             ox: float, oy: float, oz: float, dx: float, dy: float, dz: float, tmax: float,
             reference: bool) -> bool:
    """A shadow ray to light li: something strictly between TMIN and tmax. The answer does not
    depend on the order of the tests, so the fast variant tries the primitive that blocked light li
    last time (last[li]) first, and `skip` (a convex primitive the ray leaves, which it cannot meet
    again) not at all; the reference variant takes every primitive's closest hit in order."""
    if reference:
        for k in range(pi.shape[0]):
            t, _ = hit_prim(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, TMIN, tmax, False, False, True)
            if t < tmax:
                return True
        return False
    first = last[li]
    for j in range(-1, pi.shape[0]):
        k = first if j < 0 else j
        if k < 0 or k == skip or (j >= 0 and k == first):
            continue
        t, _ = hit_prim(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, TMIN, tmax, True, False, False)
        if t < tmax:
            last[li] = k
            return True
    return False


@njit(inline="always", **_OPTS)
def pixel_candidates(pf: Array, cand: IntArray, ex: float, ey: float, ez: float, ax: float, ay: float,
                     az: float, cos_a: float, sin_a: float) -> int:
    """Primitives whose culling sphere meets the cone of half-angle α (cos_a, sin_a; α < π/2) around
    unit direction a from the eye: the only ones a sample ray of the pixel can hit. A sphere seen
    under half-angle β at angle θ from a meets the cone when θ <= α + β, that is cos θ >= cos(α + β)
    (a slack of 1e-12 covers round-off). Writes them, ascending, to cand; returns how many."""
    n = 0
    for k in range(pf.shape[0]):
        cx, cy, cz = pf[k, PF_CX] - ex, pf[k, PF_CX + 1] - ey, pf[k, PF_CX + 2] - ez
        r2 = pf[k, PF_CR2]
        oc2 = cx * cx + cy * cy + cz * cz
        keep = oc2 <= r2
        if not keep:
            s2 = r2 / oc2
            cos_ab = cos_a * math.sqrt(1.0 - s2) - sin_a * math.sqrt(s2)
            keep = cx * ax + cy * ay + cz * az >= math.sqrt(oc2) * (cos_ab - 1e-12)
        if keep:
            cand[n] = k
            n += 1
    return n


@njit(**_OPTS)
def _phi(x: float, y: float) -> float:
    return pymod(math.atan2(y, x), _TWO_PI)


@njit(inline="always", **_OPTS)
def surface(pi: IntArray, pf: Array, seg: Array, k: int, aux: int, px: float, py: float,
            pz: float) -> tuple[float, float, float, float, float, float, float, float]:
    """Primitive.surface at a world hit: unit world normal, object-space point, (u, v)."""
    kind = pi[k, PI_KIND]
    need_uv = pi[k, PI_NEEDS_UV] != 0
    lx, ly, lz = _to_local_point(pf, k, px, py, pz)
    u = 0.0
    v = 0.0
    if kind == TUBE:
        s = pi[k, PI_SEG0] + aux
        ax, ay, az = seg[s, 0], seg[s, 1], seg[s, 2]
        abx, aby, abz = seg[s, 3] - ax, seg[s, 4] - ay, seg[s, 5] - az
        len2 = max(abx * abx + aby * aby + abz * abz, 1e-300)
        f = ((px - ax) * abx + (py - ay) * aby + (pz - az) * abz) / len2
        f = min(max(f, 0.0), 1.0)
        nx, ny, nz = px - (ax + f * abx), py - (ay + f * aby), pz - (az + f * abz)
        norm = max(math.sqrt(nx * nx + ny * ny + nz * nz), 1e-300)
        u = (aux + f) / pi[k, PI_NSEG]
        return nx / norm, ny / norm, nz / norm, lx, ly, lz, u, 0.5
    p0, p1 = pf[k, PF_P0], pf[k, PF_P1]
    if kind == SPHERE:
        mx, my, mz = lx / p0, ly / p0, lz / p0
        if need_uv:
            theta = math.asin(min(max(lz / p0, -1.0), 1.0))
            u = _phi(lx, ly) / _TWO_PI
            v = (theta + np.pi / 2) / np.pi
    elif kind == CYLINDER:
        if aux == 0:
            mx, my, mz = lx / p0, ly / p0, 0.0
        else:
            mx, my, mz = 0.0, 0.0, (-1.0 if aux == 1 else 1.0)
        if need_uv:
            u = _phi(lx, ly) / _TWO_PI
            if aux == 0:
                v = lz / p1 if p1 > 0 else 0.0
            else:
                v = math.sqrt(lx * lx + ly * ly) / p0
    else:
        if need_uv:
            u = lx / p0 + 0.5
            v = ly / p1 + 0.5
        return pf[k, PF_NRM], pf[k, PF_NRM + 1], pf[k, PF_NRM + 2], lx, ly, lz, u, v
    # inverse transpose: n_world = n_local @ inverse[:3, :3]
    nx = mx * pf[k, 0] + my * pf[k, 4] + mz * pf[k, 8]
    ny = mx * pf[k, 1] + my * pf[k, 5] + mz * pf[k, 9]
    nz = mx * pf[k, 2] + my * pf[k, 6] + mz * pf[k, 10]
    norm = max(math.sqrt(nx * nx + ny * ny + nz * nz), 1e-300)
    return nx / norm, ny / norm, nz / norm, lx, ly, lz, u, v


@njit(**_OPTS)
def closest_hits(pi: IntArray, pf: Array, seg: Array, chunk: Array, o: Array, d: Array, reference: bool,
                 t_out: Array, k_out: IntArray, aux_out: IntArray) -> None:
    """Closest hit (t, primitive or -1, aux) of every world ray o[i] + t·d[i], t > TMIN, with the
    kernels' own tests: ray queries outside a render (tests, picking)."""
    for i in range(o.shape[0]):
        best = _INF
        prim = -1
        aux = 0
        for k in range(pi.shape[0]):
            t, a = hit_prim(pi, pf, seg, chunk, k, o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2],
                            TMIN, _INF, False, False, reference)
            if t < best:
                best = t
                prim = k
                aux = a
        t_out[i] = best
        k_out[i] = prim
        aux_out[i] = aux


@njit(**_OPTS)
def surfaces(pi: IntArray, pf: Array, seg: Array, k: IntArray, aux: IntArray, p: Array, out: Array) -> None:
    """`surface` at world hits p[i] on primitives k[i]: out[i] = unit world normal (3), object-space
    point (3), (u, v)."""
    for i in range(p.shape[0]):
        r = surface(pi, pf, seg, k[i], aux[i], p[i, 0], p[i, 1], p[i, 2])
        for c in range(8):
            out[i, c] = r[c]
