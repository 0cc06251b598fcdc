"""Property tests: random CS trees under random edits keep every cached invariant equal to a naive
recomputation by matrix chains, and Table 1.2's recomputation counts touch exactly what it names."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.space import at
from fdd_engine.space.bbox import Extent, transform_extent, union
from fdd_engine.space.coords import apply
from fdd_engine.space.cs import CS, INVARIANTS, CoordArray, CSTree

small = st.floats(min_value=-5, max_value=5, allow_nan=False, allow_infinity=False)
vec = st.tuples(small, small, small)


@st.composite
def transforms(draw: st.DrawFn) -> np.ndarray:
    axis = draw(vec.filter(lambda v: np.linalg.norm(v) > 0.1))
    m = at.compose(at.translation(draw(vec)), at.rotation(axis, draw(small)))
    if draw(st.booleans()):  # some non-rigid frames: positive scale per axis
        scale = draw(st.tuples(*[st.floats(min_value=0.5, max_value=2.0)] * 3))
        m = m @ np.diag([*scale, 1.0])
    return m


rows = st.lists(vec, min_size=0, max_size=4)


# ---------------------------------------------------------------- naive references


def naive_t0(n: CS) -> np.ndarray:
    chain = [n, *n.ancestors()]
    m = np.eye(4)
    for c in reversed(chain):
        m = m @ c.at
    return m


def naive_root(n: CS) -> CS:
    while n.parent is not None:
        n = n.parent
    return n


def naive_compound(n: CS) -> Extent | None:
    pts = n.coord_array.values[~n.coord_array.is_direction]
    local = Extent(pts.min(0), pts.max(0)) if len(pts) else None
    return union(local, *(transform_extent(naive_compound(c), c.at) for c in n.children))


def same_extent(a: Extent | None, b: Extent | None) -> bool:
    return (a is None and b is None) or (a is not None and a.allclose(b, atol=1e-7))


def check_invariants(tree: CSTree) -> None:
    for n in tree:
        assert n.root is naive_root(n)
        np.testing.assert_allclose(n.t0, naive_t0(n), atol=1e-9)
        np.testing.assert_allclose(n.root_coords, apply(naive_t0(n), n.coord_array.values,
                                                        n.coord_array.is_direction), atol=1e-8)
        assert same_extent(n.compound_extent, naive_compound(n)), n.name
        # the compound box really bounds every descendant point
        if n.compound_extent is not None:
            for d in n.subtree():
                if len(d.local):
                    inside = d.express(n)
                    pts = inside.values[~inside.is_direction]
                    assert bool(np.all(n.compound_extent.contains(pts, tol=1e-7)))
        assert all(c.parent is n for c in n.children)


def snapshot(tree: CSTree) -> dict[str, Counter[str]]:
    return {n.name: Counter(n.recomputed) for n in tree}


def touched(tree: CSTree, before: dict[str, Counter[str]]) -> dict[str, dict[str, int]]:
    """Per invariant: which CS were recomputed during the edit, and how often."""
    out: dict[str, dict[str, int]] = {k: {} for k in INVARIANTS}
    for n in tree:
        diff = n.recomputed - before[n.name]
        for k, v in diff.items():
            out[k][n.name] = v
    return out


def once(nodes: object) -> dict[str, int]:
    return {n.name: 1 for n in nodes}  # type: ignore[attr-defined]


# ---------------------------------------------------------------- the property


@settings(max_examples=60, deadline=None)
@given(st.data())
@pytest.mark.slow
def test_random_trees_and_edits(data: st.DataObject) -> None:
    size = data.draw(st.integers(min_value=1, max_value=7), label="size")
    tree = CSTree()
    arrays = [CoordArray(data.draw(rows)) for _ in range(data.draw(st.integers(1, 3)))]
    nodes: list[CS] = []
    for i in range(size):
        parent = data.draw(st.sampled_from([None, *nodes]))
        arr = data.draw(st.sampled_from(arrays))
        nodes.append(tree.add(f"n{i}", parent, data.draw(transforms()), coords=arr))
    check_invariants(tree)

    for _ in range(data.draw(st.integers(min_value=1, max_value=6), label="edits")):
        kind = data.draw(st.sampled_from(["at", "parent", "coords", "ref"]))
        x = data.draw(st.sampled_from(nodes))
        before = snapshot(tree)
        if kind == "at":
            x.set_at(data.draw(transforms()))
            expect = {"C": once(x.subtree()), "D": once(x.subtree()), "F": once(x.ancestors())}
        elif kind == "parent":
            p = data.draw(st.sampled_from([None, *nodes]))
            if p is not None and (p is x or x in p.ancestors()):
                try:
                    x.set_parent(p)
                except ValueError as e:
                    assert "cycle" in str(e)
                else:
                    raise AssertionError("cycle accepted")
                expect = {}
            elif p is x.parent:
                x.set_parent(p)
                expect = {}
            else:
                old = list(x.ancestors())
                x.set_parent(p)
                sub = once(x.subtree())
                expect = {"B": sub, "C": sub, "D": sub, "F": once({*old, *x.ancestors()})}
        elif kind == "coords":
            arr = data.draw(st.sampled_from(arrays))
            arr.set(data.draw(rows))
            users = arr.users
            f_nodes = {m for u in users for m in (u, *u.ancestors())}
            expect = {"A": once(users), "D": once(users), "E": once(users), "F": once(f_nodes)}
        else:
            arr = data.draw(st.sampled_from(arrays))
            if arr is x.coord_array:
                x.set_coords(arr)
                expect = {}
            else:
                x.set_coords(arr)
                expect = {"D": once([x]), "E": once([x]), "F": once([x, *x.ancestors()])}
        got = touched(tree, before)
        for k in INVARIANTS:
            assert got[k] == expect.get(k, {}), (kind, k, got[k], expect.get(k, {}))
        check_invariants(tree)
