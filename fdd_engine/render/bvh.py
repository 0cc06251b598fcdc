"""A bounding-sphere hierarchy over the primitives' culling spheres, built with numpy; the C kernel
(kernel.c: cone_candidates, walk) queries it.

The fast kernel finds a pixel's candidate primitives, a ray's closest hit and a shadow ray's
blocker by walking this tree instead of looping over every primitive: O(log N) nodes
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

import numpy as np
from numpy.typing import NDArray

from fdd_engine.render.kernel import ext

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["LEAF_SIZE", "STACK", "build"]

LEAF_SIZE = 4
STACK: int = ext.LAYOUT["STACK"]
"""Traversal stack depth of the kernel (a deeper tree is an error there, not a crash): median
splits keep the tree's depth at about log2(N / LEAF_SIZE)."""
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
