"""A bounding-sphere hierarchy over the primitives' culling spheres, and its queries (numba).

The fast kernels find a pixel's candidate primitives (here), a ray's closest hit and a shadow ray's
blocker (jit_shapes) by walking this tree instead of looping over every primitive: O(log N) nodes
per query where the objects are spread out (a thousand spheres), instead of N. Each answer is
exactly the linear loop's: a node's sphere contains its children's (with a margin far above
round-off), so a subtree is
skipped only where every primitive in it would have been culled; candidate lists come out sorted
ascending, and closest hits break ties toward the lower primitive index, as the loops do.

Layout: node_f (M, 4) sphere centre and squared radius; node_i (M, 4) first, count (a leaf's slice
of `order`, count > 0), left, right (an inner node's children, count = 0); order (N,) primitive
indices. Node 0 is the root; an empty scene has one empty leaf.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_options import JIT_OPTS
from fdd_engine.shapes.layout import PF_CR2, PF_CX

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["LEAF_SIZE", "STACK", "build", "cone_candidates", "sphere_meets_cone", "sphere_meets_ray"]

LEAF_SIZE = 4
STACK = 64
"""Traversal stack depth: median splits keep the tree's depth at about log2(N / LEAF_SIZE)."""
_MARGIN = 1e-9


def _enclosing(centres: Array, radii: Array) -> tuple[Array, float]:
    """A sphere containing all the given spheres (centre of their bounding box), with a margin."""
    lo = np.min(centres - radii[:, None], axis=0)
    hi = np.max(centres + radii[:, None], axis=0)
    c = 0.5 * (lo + hi)
    r = float(np.max(np.linalg.norm(centres - c, axis=1) + radii))
    return c, r * (1.0 + _MARGIN) + _MARGIN * (1.0 + float(np.max(np.abs(c))))


def build(centres: Array, r2: Array) -> tuple[Array, IntArray, IntArray]:
    """(node_f, node_i, order) over spheres (centres (N, 3), squared radii (N,))."""
    n = len(r2)
    radii = np.sqrt(np.asarray(r2, dtype=np.float64))
    node_f: list[list[float]] = []
    node_i: list[list[int]] = []
    order: list[int] = []

    def node(idx: IntArray) -> int:
        m = len(node_f)
        if idx.size:
            c, r = _enclosing(centres[idx], radii[idx])
        else:
            c, r = np.zeros(3), 0.0
        node_f.append([float(c[0]), float(c[1]), float(c[2]), r * r])
        node_i.append([len(order), 0, -1, -1])
        if idx.size <= LEAF_SIZE:
            order.extend(int(k) for k in idx)
            node_i[m][1] = int(idx.size)
            return m
        spread = np.ptp(centres[idx], axis=0)
        axis = int(np.argmax(spread))
        half = idx.size // 2
        part = np.argpartition(centres[idx, axis], half)
        left = node(idx[part[:half]])
        right = node(idx[part[half:]])
        node_i[m][2], node_i[m][3] = left, right
        return m

    node(np.arange(n, dtype=np.int64))
    return (np.ascontiguousarray(np.array(node_f, dtype=np.float64).reshape(-1, 4)),
            np.ascontiguousarray(np.array(node_i, dtype=np.int64).reshape(-1, 4)),
            np.ascontiguousarray(np.array(order, dtype=np.int64)))


@njit(inline="always", **JIT_OPTS)
def sphere_meets_cone(cx: float, cy: float, cz: float, r2: float, ex: float, ey: float, ez: float, ax: float,
                      ay: float, az: float, cos_a: float, sin_a: float) -> bool:
    """The sphere (c, r²) meets the cone of half-angle α (cos_a, sin_a; α < π/2) around unit direction a
    from e: seen under half-angle β at angle θ from a, it does when θ <= α + β, that is cos θ >=
    cos(α + β) (a slack of 1e-12 covers round-off)."""
    cx, cy, cz = cx - ex, cy - ey, cz - ez
    oc2 = cx * cx + cy * cy + cz * cz
    if oc2 <= r2:
        return True
    s2 = r2 / oc2
    cos_ab = cos_a * math.sqrt(1.0 - s2) - sin_a * math.sqrt(s2)
    return cx * ax + cy * ay + cz * az >= math.sqrt(oc2) * (cos_ab - 1e-12)


@njit(inline="always", **JIT_OPTS)
def sphere_meets_ray(cx: float, cy: float, cz: float, r2: float, ox: float, oy: float, oz: float, dx: float,
                     dy: float, dz: float) -> bool:
    """The ray o + t·d, t > 0, may meet the sphere (c, r²): False only where it certainly misses."""
    cx, cy, cz = cx - ox, cy - oy, cz - oz
    oc2 = cx * cx + cy * cy + cz * cz
    if oc2 <= r2:
        return True  # starts inside
    along = cx * dx + cy * dy + cz * dz
    if along <= 0.0:
        return False  # starts outside, heading away
    dd = dx * dx + dy * dy + dz * dz
    return oc2 * dd - along * along <= r2 * dd


@njit(inline="always", **JIT_OPTS)
def cone_candidates(node_f: Array, node_i: IntArray, order: IntArray, pf: Array, cand: IntArray,
                    stack: IntArray, ex: float, ey: float, ez: float, ax: float, ay: float, az: float,
                    cos_a: float, sin_a: float) -> int:
    """The primitives whose culling sphere (pf's PF_CX, PF_CR2) meets the cone, ascending, into cand:
    the same list a loop over every primitive gives: the only ones a sample ray of the pixel can hit.
    Returns how many."""
    n = 0
    top = 0
    stack[0] = 0
    while top >= 0:
        m = stack[top]
        top -= 1
        if not sphere_meets_cone(node_f[m, 0], node_f[m, 1], node_f[m, 2], node_f[m, 3], ex, ey, ez, ax, ay,
                                 az, cos_a, sin_a):
            continue
        count = node_i[m, 1]
        if count > 0 or node_i[m, 2] < 0:
            first = node_i[m, 0]
            for j in range(first, first + count):
                k = order[j]
                if sphere_meets_cone(pf[k, PF_CX], pf[k, PF_CX + 1], pf[k, PF_CX + 2], pf[k, PF_CR2], ex, ey,
                                     ez, ax, ay, az, cos_a, sin_a):
                    # insertion into the ascending list
                    i = n
                    while i > 0 and cand[i - 1] > k:
                        cand[i] = cand[i - 1]
                        i -= 1
                    cand[i] = k
                    n += 1
            continue
        stack[top + 1] = node_i[m, 3]
        stack[top + 2] = node_i[m, 2]
        top += 2
    return n
