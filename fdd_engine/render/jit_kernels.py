"""The render kernel (numba): sampling, Phong shading (module phong), shadows; image rows in parallel.

The only implementation of the Phong ray tracer. Every kernel takes a `reference` flag: the fast
variant (production) skips work that cannot change a pixel (docs/render.md, "Shortcuts"), the
reference variant (tests) does all of it, so the shortcuts are checked against the same math
rather than against a second copy of it. Ray tests are in jit_shapes.py, array layouts in
jit_scene.py.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from fdd_engine.render.jit_bvh import STACK, cone_candidates
from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.render.jit_scene import SF_KD, SF_KE, SF_KS, SF_N, SF_SCALE, ST_PICTURE, ST_TEXTURE
from fdd_engine.render.jit_shapes import closest_bvh, intersect, occluded, surface
from fdd_engine.render.jit_textures import picture, procedural
from fdd_engine.shapes.layout import PF_W, PI_CONVEX, PI_STATE_A, PI_STATE_B

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

_OPTS = JIT_OPTS
SHADOW_EPS = 1e-6
SHADOW_TMAX = 1.0 - 1e-9
_MASK = np.uint64(0xFFFFFFFF)
_M1 = np.uint64(0x7FEB352D)
_M2 = np.uint64(0x846CA68B)
_S15 = np.uint64(15)
_S16 = np.uint64(16)
_KY = np.uint64(0x9E3779B1)
_KX = np.uint64(0x85EBCA77)
_KK = np.uint64(0xC2B2AE3D)


# --------------------------------------------------------------------------- sampling
# spp = 1 samples the pixel centre. Otherwise a pixel's samples are stratified on an nx x ny grid
# (nx = ceil(sqrt(spp)), ny = ceil(spp / nx)), sample k in cell (k mod nx, k div nx), and jittered
# inside their cell by a hash of (pixel column, pixel row, sample index, seed): a pixel gets the same
# samples whatever the thread or row order, so renders are deterministic.


@njit(**_OPTS)
def _hash_u32(x: np.uint64) -> np.uint64:
    """A 32-bit integer mix (lowbias32): decorrelates neighbouring pixel and sample indices."""
    x = x & _MASK
    x ^= x >> _S16
    x = (x * _M1) & _MASK
    x ^= x >> _S15
    x = (x * _M2) & _MASK
    x ^= x >> _S16
    return x


@njit(**_OPTS)
def uniform(ix: int, iy: int, k: int, salt: np.uint64) -> float:
    """The jitter in (0, 1) of sample k of pixel (ix, iy) on one axis; `salt` is phong.salt(axis, seed)."""
    key = (np.uint64(iy) * _KY) ^ (np.uint64(ix) * _KX) ^ (np.uint64(k) * _KK) ^ salt
    return (np.float64(_hash_u32(_hash_u32(key))) + 0.5) / 4294967296.0


# --------------------------------------------------------------------------- shading (phong.py)


@njit(inline="always", **_OPTS)
def _diffuse_of(si: IntArray, sf: Array, pixels: Array, meta: IntArray, st: int, u: float, v: float,
                x: float, y: float, z: float) -> tuple[float, float, float]:
    kind = si[st, 0]
    if kind == ST_TEXTURE:
        return procedural(si[st, 1], u, v, x, y, z, sf[st, SF_SCALE])
    if kind == ST_PICTURE:
        return picture(pixels, meta, si[st, 1], u, v, sf[st, SF_SCALE])
    return sf[st, SF_KD], sf[st, SF_KD + 1], sf[st, SF_KD + 2]


@njit(inline="always", **_OPTS)
def _colour(sf: Array, st: int, kd: tuple[float, float, float], amb: Array, diff: tuple[float, float, float],
            spec: tuple[float, float, float]) -> tuple[float, float, float]:
    return (sf[st, SF_KE] + kd[0] * (amb[0] + diff[0]) + sf[st, SF_KS] * spec[0],
            sf[st, SF_KE + 1] + kd[1] * (amb[1] + diff[1]) + sf[st, SF_KS + 1] * spec[1],
            sf[st, SF_KE + 2] + kd[2] * (amb[2] + diff[2]) + sf[st, SF_KS + 2] * spec[2])


@njit(inline="always", **_OPTS)
def _needs_spec(sf: Array, st: int) -> bool:
    """False where ks = 0 and n >= 0: then ks·Σ rad·rvⁿ is exactly 0 and pow can be skipped."""
    return sf[st, SF_KS] != 0.0 or sf[st, SF_KS + 1] != 0.0 or sf[st, SF_KS + 2] != 0.0 or sf[st, SF_N] < 0.0


@njit(inline="always", **_OPTS)
def shade(pi: IntArray, pf: Array, seg: Array, chunk: Array, node_f: Array, node_i: IntArray,
          order: IntArray, stack: IntArray, si: IntArray, sf: Array, pixels: Array,
          meta: IntArray, lights: Array, amb: Array, shadows: bool, falloff: int, last: IntArray,
          t: float, k: int, aux: int, ox: float, oy: float, oz: float, dx: float, dy: float,
          dz: float, reference: bool) -> tuple[float, float, float]:
    """The Phong colour (module phong) of one unit ray whose closest hit (t, primitive k >= 0, aux) is
    known. The reference variant evaluates every term of every light; the fast one skips terms that
    are exactly zero (and the shadow rays they would need)."""
    px, py, pz = ox + t * dx, oy + t * dy, oz + t * dz
    nx, ny, nz, lx, ly, lz, u, v = surface(pi, pf, seg, k, aux, px, py, pz)
    vx, vy, vz = -dx, -dy, -dz
    if nx * vx + ny * vy + nz * vz < 0.0:  # two-sided: the normal faces the viewer
        nx, ny, nz = -nx, -ny, -nz
    sa, sb = pi[k, PI_STATE_A], pi[k, PI_STATE_B]
    spec_a = reference or _needs_spec(sf, sa)
    spec_b = sb >= 0 and (reference or _needs_spec(sf, sb))
    na = sf[sa, SF_N]
    nb = sf[sb, SF_N] if sb >= 0 else 0.0
    # a shadowed light adds 0·rvⁿ = 0 to the sums, except where rvⁿ is inf (n < 0, rv = 0)
    dark_adds_nothing = not reference and na >= 0.0 and nb >= 0.0
    # a light behind the surface (N·L <= 0) gives max(N·L, 0) = 0 and rv = 0, so it adds nothing
    # either (no shadow ray needed) unless a state that uses its specular term has n <= 0 (0⁰ = 1)
    back_adds_nothing = not reference and (not spec_a or na > 0.0) and (not spec_b or nb > 0.0)
    convex = pi[k, PI_CONVEX] != 0
    dr = dg = db = 0.0
    ar = ag = ab = 0.0
    br = bgr = bb = 0.0
    off = SHADOW_EPS * (1.0 + max(abs(px), abs(py), abs(pz)))
    for li in range(lights.shape[0]):
        qx, qy, qz = lights[li, 0], lights[li, 1], lights[li, 2]
        tx, ty, tz = qx - px, qy - py, qz - pz
        dist2 = tx * tx + ty * ty + tz * tz
        dist = math.sqrt(max(dist2, 1e-300))
        ldx, ldy, ldz = tx / dist, ty / dist, tz / dist
        ndl = nx * ldx + ny * ldy + nz * ldz
        if ndl <= 0.0 and back_adds_nothing:
            continue
        f = 1.0 if falloff == 0 else 1.0 / max(dist2, 1e-12)
        rr, rg, rb = lights[li, 3] * f, lights[li, 4] * f, lights[li, 5] * f
        if shadows:
            side = 1.0 if ndl > 0.0 else (-1.0 if ndl < 0.0 else 0.0)
            so = side * off
            sx, sy, sz = px + so * nx, py + so * ny, pz + so * nz
            # a ray leaving a convex primitive toward the light's side cannot meet it again
            skip = k if (convex and ndl > 0.0 and not reference) else -1
            if occluded(pi, pf, seg, chunk, node_f, node_i, order, stack, last, li, skip, sx, sy, sz,
                        qx - sx, qy - sy, qz - sz, SHADOW_TMAX, reference):
                if dark_adds_nothing:
                    continue
                rr = rg = rb = 0.0
        m = max(ndl, 0.0)
        dr += rr * m
        dg += rg * m
        db += rb * m
        rv = 0.0
        if ndl > 0.0:
            rv = max((2.0 * ndl * nx - ldx) * vx + (2.0 * ndl * ny - ldy) * vy + (2.0 * ndl * nz - ldz) * vz,
                     0.0)
        if spec_a:
            e = rv**na
            ar += rr * e
            ag += rg * e
            ab += rb * e
        if spec_b:
            e = rv**nb
            br += rr * e
            bgr += rg * e
            bb += rb * e
    diff = (dr, dg, db)
    kd = _diffuse_of(si, sf, pixels, meta, sa, u, v, lx, ly, lz)
    ca = _colour(sf, sa, kd, amb, diff, (ar, ag, ab))
    if sb < 0:
        return ca
    kd = _diffuse_of(si, sf, pixels, meta, sb, u, v, lx, ly, lz)
    cb = _colour(sf, sb, kd, amb, diff, (br, bgr, bb))
    w = pf[k, PF_W]
    return ((1.0 - w) * ca[0] + w * cb[0], (1.0 - w) * ca[1] + w * cb[1], (1.0 - w) * ca[2] + w * cb[2])


@njit(**_OPTS)
def render_row(image: NDArray[np.float32], row: int, cam: Array, spp: int, nx: int, ny: int,
               salt_x: np.uint64, salt_y: np.uint64, pi: IntArray, pf: Array, seg: Array, chunk: Array,
               node_f: Array, node_i: IntArray, order: IntArray, si: IntArray, sf: Array, pixels: Array,
               meta: IntArray, lights: Array, amb: Array, bg: Array, shadows: bool, falloff: int,
               reference: bool) -> None:
    """Fill image row `row` with the box-filter mean of `spp` samples per pixel. One compiled
    function that both kernels below call, so a row comes out the same whichever ran it.
    reference: no per-pixel candidate lists, no hierarchy, no culling, every shading term (tests)."""
    width = image.shape[1]
    ex, ey, ez = cam[0], cam[1], cam[2]
    dist, scale, hw, hh = cam[12], cam[13], cam[14], cam[15]
    # half-angle of a pixel's cone of sample rays, doubled for safety: sin θ <= δ / distance for a
    # view-plane offset δ (at most half the pixel diagonal), and the plane is >= distance away
    alpha = 2.0 * (0.5 * math.sqrt(2.0) / scale) / dist + 1e-6
    cos_a, sin_a = math.cos(alpha), math.sin(alpha)
    n_prim = pi.shape[0]
    cand = np.arange(n_prim)
    last = np.full(lights.shape[0], -1, dtype=np.int64)
    stack = np.empty(STACK, dtype=np.int64)
    # a pixel's samples go through three short loops (directions, hits, shading) rather than one
    # long one: independent iterations of a short loop overlap in the CPU, long chains do not
    ray = np.empty((spp, 3))
    hit_t = np.empty(spp)
    hit_k = np.empty(spp, dtype=np.int64)
    hit_aux = np.empty(spp, dtype=np.int64)
    for col in range(width):
        ncand = n_prim
        listed = spp >= 4 and alpha < 1.0 and not reference  # several samples share the pixel's list
        if listed:
            y = (hw - (col + 0.5)) / scale
            z = (hh - (row + 0.5)) / scale
            norm = math.sqrt(dist * dist + y * y + z * z)
            cx, cy, cz = dist / norm, y / norm, z / norm
            ncand = cone_candidates(node_f, node_i, order, pf, cand, stack, ex, ey, ez,
                                    cx * cam[3] + cy * cam[4] + cz * cam[5],
                                    cx * cam[6] + cy * cam[7] + cz * cam[8],
                                    cx * cam[9] + cy * cam[10] + cz * cam[11], cos_a, sin_a)
            if ncand == 0:  # no sample ray can hit anything: every sample is the background
                sr = sg = sb = 0.0
                for _ in range(spp):  # the same sum as below, without generating the rays
                    sr += bg[0]
                    sg += bg[1]
                    sb += bg[2]
                image[row, col, 0] = sr / spp
                image[row, col, 1] = sg / spp
                image[row, col, 2] = sb / spp
                continue
        # the sample's stratum (k mod nx, k div nx), counted instead of divided
        sx = 0
        sy = 0
        for k in range(spp):
            if spp == 1:
                fx = fy = 0.5
            else:
                fx = (sx + uniform(col, row, k, salt_x)) / nx
                fy = (sy + uniform(col, row, k, salt_y)) / ny
                sx += 1
                if sx == nx:
                    sx = 0
                    sy += 1
            y = (hw - (col + fx)) / scale
            z = (hh - (row + fy)) / scale
            norm = math.sqrt(dist * dist + y * y + z * z)
            cx, cy, cz = dist / norm, y / norm, z / norm
            ray[k, 0] = cx * cam[3] + cy * cam[4] + cz * cam[5]
            ray[k, 1] = cx * cam[6] + cy * cam[7] + cz * cam[8]
            ray[k, 2] = cx * cam[9] + cy * cam[10] + cz * cam[11]
        for k in range(spp):
            if listed or reference:
                t, prim, aux = intersect(pi, pf, seg, chunk, cand, ncand, ex, ey, ez, ray[k, 0], ray[k, 1],
                                         ray[k, 2], reference)
            else:
                t, prim, aux = closest_bvh(pi, pf, seg, chunk, node_f, node_i, order, stack, ex, ey, ez,
                                           ray[k, 0], ray[k, 1], ray[k, 2])
            hit_t[k] = t
            hit_k[k] = prim
            hit_aux[k] = aux
        sr = sg = sb = 0.0
        for k in range(spp):
            if hit_k[k] >= 0:
                r, g, b = shade(pi, pf, seg, chunk, node_f, node_i, order, stack, si, sf, pixels, meta,
                                lights, amb, shadows, falloff,
                                last, hit_t[k], hit_k[k], hit_aux[k], ex, ey, ez, ray[k, 0], ray[k, 1],
                                ray[k, 2], reference)
            else:
                r, g, b = bg[0], bg[1], bg[2]
            sr += r
            sg += g
            sb += b
        image[row, col, 0] = sr / spp
        image[row, col, 1] = sg / spp
        image[row, col, 2] = sb / spp


@njit(**{**_OPTS, "parallel": True})
def render_kernel(image: NDArray[np.float32], cam: Array, spp: int, nx: int, ny: int, salt_x: np.uint64,
                  salt_y: np.uint64, pi: IntArray, pf: Array, seg: Array, chunk: Array, node_f: Array,
                  node_i: IntArray, order: IntArray, si: IntArray, sf: Array, pixels: Array, meta: IntArray,
                  lights: Array, amb: Array, bg: Array, shadows: bool, falloff: int, reference: bool,
                  stride: int) -> None:
    """Fill image (H, W, 3), rows in parallel over Numba's threads: iteration i draws row
    (i * stride) mod H, a permutation when stride and H are coprime (jit.row_stride)."""
    height = image.shape[0]
    for i in prange(height):
        row = (i * stride) % height
        render_row(image, row, cam, spp, nx, ny, salt_x, salt_y, pi, pf, seg, chunk, node_f, node_i, order,
                   si, sf, pixels, meta,
                   lights, amb, bg, shadows, falloff, reference)


@njit(**_OPTS)
def render_kernel_serial(image: NDArray[np.float32], cam: Array, spp: int, nx: int, ny: int,
                         salt_x: np.uint64, salt_y: np.uint64, pi: IntArray, pf: Array, seg: Array,
                         chunk: Array, node_f: Array, node_i: IntArray, order: IntArray, si: IntArray,
                         sf: Array, pixels: Array, meta: IntArray, lights: Array, amb: Array, bg: Array,
                         shadows: bool, falloff: int, reference: bool) -> None:
    """render_kernel on the calling thread only. A film worker renders with it: it never enters the
    OpenMP runtime, so a process forked from one that has (the film's parent) can run it safely."""
    for row in range(image.shape[0]):
        render_row(image, row, cam, spp, nx, ny, salt_x, salt_y, pi, pf, seg, chunk, node_f, node_i, order,
                   si, sf, pixels, meta,
                   lights, amb, bg, shadows, falloff, reference)
