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

from fdd_engine.render.jit_bvh import sphere_meets_ray
from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.shapes import cylinder, plane, sphere, torus, tube
from fdd_engine.shapes.layout import PF_CR2, PF_CX, PF_EYE, PF_NRM, PF_P0, PF_P1, PI_KIND, PI_NEEDS_UV

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

_OPTS = JIT_OPTS
_INF = np.inf
TMIN = 1e-9
# kernel ids of the shapes (fdd_engine.shapes: each module's KERNEL_ID)
SPHERE, CYLINDER, PLANE, TORUS, TUBE = (sphere.KERNEL_ID, cylinder.KERNEL_ID, plane.KERNEL_ID,
                                       torus.KERNEL_ID, tube.KERNEL_ID)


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
        return tube.hit(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, tmin, tmax, any_hit, reference)
    if from_eye and not reference:
        lx, ly, lz = pf[k, PF_EYE], pf[k, PF_EYE + 1], pf[k, PF_EYE + 2]
    else:
        lx, ly, lz = _to_local_point(pf, k, ox, oy, oz)
    ex, ey, ez = _to_local_dir(pf, k, dx, dy, dz)
    p0, p1 = pf[k, PF_P0], pf[k, PF_P1]
    if kind == SPHERE:
        return sphere.intersect(p0, p1, lx, ly, lz, ex, ey, ez, tmin)
    if kind == CYLINDER:
        return cylinder.intersect(p0, p1, lx, ly, lz, ex, ey, ez, tmin)
    if kind == PLANE:
        return plane.intersect(p0, p1, lx, ly, lz, ex, ey, ez, tmin)
    if kind == TORUS:
        return torus.intersect(p0, p1, lx, ly, lz, ex, ey, ez, tmin)
    raise ValueError("unknown primitive kernel id (fdd_engine.shapes)")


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
def _walk(pi: IntArray, pf: Array, seg: Array, chunk: Array, node_f: Array, node_i: IntArray, order: IntArray,
          stack: IntArray, ox: float, oy: float, oz: float, dx: float, dy: float, dz: float, tmax: float,
          shadow: bool, skip: int, first: int) -> tuple[float, int, int]:
    """The one walk of the hierarchy (jit_bvh): a subtree whose sphere the ray misses holds no hit.
    shadow=False: the closest hit from the eye, t < tmax, ties to the lower primitive index as in a
    loop over every primitive; shadow=True: the first blocker met, t < tmax, primitives `skip` and
    `first` left out (the caller tried or ruled them out). (t, primitive or -1, aux)."""
    best = tmax
    prim = -1
    aux = 0
    top = 0
    stack[0] = 0
    while top >= 0:
        m = stack[top]
        top -= 1
        if not sphere_meets_ray(node_f[m, 0], node_f[m, 1], node_f[m, 2], node_f[m, 3], ox, oy, oz, dx, dy,
                                dz):
            continue
        count = node_i[m, 1]
        if count > 0 or node_i[m, 2] < 0:
            for j in range(node_i[m, 0], node_i[m, 0] + count):
                k = order[j]
                if shadow:
                    if k == skip or k == first:
                        continue
                    t, a = hit_prim(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, TMIN, tmax, True, False,
                                    False)
                    if t < tmax:
                        return t, k, a
                else:
                    t, a = hit_prim(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, TMIN, tmax, False, True,
                                    False)
                    if t < best or (t == best and prim >= 0 and k < prim):
                        best = t
                        prim = k
                        aux = a
            continue
        stack[top + 1] = node_i[m, 3]
        stack[top + 2] = node_i[m, 2]
        top += 2
    return best, prim, aux


@njit(inline="always", **_OPTS)
def occluded(pi: IntArray, pf: Array, seg: Array, chunk: Array, node_f: Array, node_i: IntArray,
             order: IntArray, stack: IntArray, last: IntArray, li: int, skip: int, ox: float, oy: float,
             oz: float, dx: float, dy: float, dz: float, tmax: float, reference: bool) -> bool:
    """A shadow ray to light li: something strictly between TMIN and tmax. The answer does not
    depend on the order of the tests, so the fast variant tries the primitive that blocked light li
    last time (last[li]) first, then the others through the hierarchy (jit_bvh), and `skip` (a convex
    primitive the ray leaves, which it cannot meet again) not at all; the reference variant takes
    every primitive's closest hit in order."""
    if reference:
        for k in range(pi.shape[0]):
            t, _ = hit_prim(pi, pf, seg, chunk, k, ox, oy, oz, dx, dy, dz, TMIN, tmax, False, False, True)
            if t < tmax:
                return True
        return False
    first = last[li]
    if first >= 0 and first != skip:
        t, _ = hit_prim(pi, pf, seg, chunk, first, ox, oy, oz, dx, dy, dz, TMIN, tmax, True, False, False)
        if t < tmax:
            return True
    _, k, _ = _walk(pi, pf, seg, chunk, node_f, node_i, order, stack, ox, oy, oz, dx, dy, dz, tmax, True,
                    skip, first)
    if k >= 0:
        last[li] = k
        return True
    return False


@njit(inline="always", **_OPTS)
def closest_bvh(pi: IntArray, pf: Array, seg: Array, chunk: Array, node_f: Array, node_i: IntArray,
                order: IntArray, stack: IntArray, ox: float, oy: float, oz: float, dx: float, dy: float,
                dz: float) -> tuple[float, int, int]:
    """`intersect` over every primitive from the eye, through the hierarchy (the fast variant where a
    pixel has no candidate list): the same hit, ties to the lower primitive index as in the loop."""
    return _walk(pi, pf, seg, chunk, node_f, node_i, order, stack, ox, oy, oz, dx, dy, dz, _INF, False, -1,
                 -1)


@njit(inline="always", **_OPTS)
def surface(pi: IntArray, pf: Array, seg: Array, k: int, aux: int, px: float, py: float,
            pz: float) -> tuple[float, float, float, float, float, float, float, float]:
    """At a world hit on primitive k: unit world normal, object-space point, (u, v)."""
    kind = pi[k, PI_KIND]
    need_uv = pi[k, PI_NEEDS_UV] != 0
    lx, ly, lz = _to_local_point(pf, k, px, py, pz)
    if kind == TUBE:
        nx, ny, nz, u, v = tube.surface(pi, seg, k, aux, px, py, pz)
        return nx, ny, nz, lx, ly, lz, u, v
    p0, p1 = pf[k, PF_P0], pf[k, PF_P1]
    if kind == SPHERE:
        mx, my, mz, u, v = sphere.surface(p0, p1, aux, lx, ly, lz, need_uv)
    elif kind == CYLINDER:
        mx, my, mz, u, v = cylinder.surface(p0, p1, aux, lx, ly, lz, need_uv)
    elif kind == PLANE:
        _, _, _, u, v = plane.surface(p0, p1, aux, lx, ly, lz, need_uv)
        # a plane's world normal is constant: stored once (jit_scene.flatten)
        return pf[k, PF_NRM], pf[k, PF_NRM + 1], pf[k, PF_NRM + 2], lx, ly, lz, u, v
    elif kind == TORUS:
        mx, my, mz, u, v = torus.surface(p0, p1, aux, lx, ly, lz, need_uv)
    else:
        raise ValueError("unknown primitive kernel id (fdd_engine.shapes)")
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
