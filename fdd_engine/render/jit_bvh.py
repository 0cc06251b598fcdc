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


def build(centres: Array, r2: Array) -> tuple[Array, IntArray, IntArray]:
    """(node_f, node_i, order) over spheres (centres (N, 3), squared radii (N,)).

    Built a level at a time with numpy over all the nodes of the level (no Python per node: 10,000
    spheres have about 5,000 nodes): a node's sphere is centred on the bounding box of its spheres
    and holds them all, with a margin; a node with more than LEAF_SIZE spheres splits at the median
    of its centres along the axis where they spread most (ties by index, as a stable sort gives)."""
    n = len(r2)
    radii = np.sqrt(np.asarray(r2, dtype=np.float64))
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    cap = 2 * max(n, 1) + 1
    node_f = np.zeros((cap, 4), dtype=np.float64)
    node_i = np.zeros((cap, 4), dtype=np.int64)
    node_i[:, 2:] = -1
    order = np.arange(n, dtype=np.int64)
    made = 1
    # the nodes of one level, in order along `order`: first index, size, node id
    starts = np.zeros(1, dtype=np.int64)
    sizes = np.array([n], dtype=np.int64)
    ids = np.zeros(1, dtype=np.int64)
    if n == 0:
        return node_f[:1].copy(), node_i[:1].copy(), order
    while starts.size:
        before = np.cumsum(sizes) - sizes  # each node's offset into this level's elements
        seg = np.repeat(np.arange(starts.size), sizes)
        pos = np.arange(int(sizes.sum())) + np.repeat(starts - before, sizes)
        el = order[pos]
        c, rr = centres[el], radii[el]
        lo = np.minimum.reduceat(c - rr[:, None], before, axis=0)
        hi = np.maximum.reduceat(c + rr[:, None], before, axis=0)
        mid = 0.5 * (lo + hi)
        reach = np.maximum.reduceat(np.linalg.norm(c - mid[seg], axis=1) + rr, before)
        reach = reach * (1.0 + _MARGIN) + _MARGIN * (1.0 + np.max(np.abs(mid), axis=1))
        node_f[ids, :3] = mid
        node_f[ids, 3] = reach * reach
        node_i[ids, 0] = starts
        leaf = sizes <= LEAF_SIZE
        node_i[ids[leaf], 1] = sizes[leaf]
        inner = ~leaf
        if not inner.any():
            break
        spread = np.maximum.reduceat(c, before, axis=0) - np.minimum.reduceat(c, before, axis=0)
        axis = np.argmax(spread, axis=1)
        mine = inner[seg]
        key = c[np.flatnonzero(mine), axis[seg[mine]]]
        sort = np.lexsort((key, seg[mine]))  # by node, then along its axis; stable
        order[pos[mine]] = el[mine][sort]
        k = int(inner.sum())
        left = made + 2 * np.arange(k, dtype=np.int64)
        node_i[ids[inner], 2] = left
        node_i[ids[inner], 3] = left + 1
        made += 2 * k
        half = sizes[inner] // 2
        starts = np.column_stack([starts[inner], starts[inner] + half]).reshape(-1)
        sizes = np.column_stack([half, sizes[inner] - half]).reshape(-1)
        ids = np.column_stack([left, left + 1]).reshape(-1)
    return (np.ascontiguousarray(node_f[:made]), np.ascontiguousarray(node_i[:made]),
            np.ascontiguousarray(order))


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
