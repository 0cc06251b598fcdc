"""CS trees: the Runx example (fig. 1.5 / B.1.4.1), Table 1.2 recomputation, errors, shared arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fdd_engine.space import at
from fdd_engine.space.bbox import Extent
from fdd_engine.space.coords import Coords
from fdd_engine.space.cs import CS, CoordArray, CSTree, express

S = math.sqrt(2) / 2


def define(*args: float) -> np.ndarray:
    """The thesis's ATDesc.Define: 12 numbers, the four columns kept together."""
    c = np.asarray(args, dtype=float).reshape(4, 3)
    return at.from_basis(c[0], c[1], c[2], c[3])


def runx() -> tuple[CSTree, dict[str, CS]]:
    """The Runx procedure of B.1.4.1, transcribed: same parents, same Define parameters."""
    tree = CSTree()
    ab = tree.add("ab")
    b1 = tree.add("b1", ab, define(1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 2))
    b2 = tree.add("b2", b1, define(S, S, 0, -S, S, 0, 0, 0, 1, -1, 2, 0))
    a1 = tree.add("a1", ab, define(1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1))
    a2 = tree.add("a2", a1, define(0, 1, 0, -1, 0, 0, 0, 0, 1, 0, 2, 1), coords=[(0, 1, 0)])
    return tree, {"ab": ab, "b1": b1, "b2": b2, "a1": a1, "a2": a2}


def test_runx_example() -> None:
    _, cs = runx()
    out = cs["a2"].express(cs["b2"])
    assert out.cs is cs["b2"]
    np.testing.assert_allclose(out.values, [[math.sqrt(2), 0, 0]], atol=1e-15)
    # and the rotations are the ones the text names: pi/4 and pi/2 about B[2]
    np.testing.assert_allclose(cs["b2"].at[:3, :3], at.rotation([0, 0, 1], math.pi / 4)[:3, :3], atol=1e-15)
    np.testing.assert_allclose(cs["a2"].at[:3, :3], at.rotation([0, 0, 1], math.pi / 2)[:3, :3], atol=1e-15)
    # root coordinates: (0,1,0) in a2 -> (-1,2,1) in a1 -> (0,3,2) in ab
    np.testing.assert_allclose(cs["a2"].root_coords, [[0, 3, 2]], atol=1e-15)
    # round trip back
    back = out.express(cs["a2"])
    np.testing.assert_allclose(back.values, [[0, 1, 0]], atol=1e-15)


def test_runx_invariants() -> None:
    _, cs = runx()
    for n in cs.values():
        assert n.root is cs["ab"]
    assert cs["b2"].depth == 2 and cs["ab"].depth == 0
    np.testing.assert_allclose(cs["b2"].t0, cs["b1"].at @ cs["b2"].at)
    assert cs["a2"].local_extent == Extent((0, 1, 0), (0, 1, 0))
    assert cs["b2"].local_extent is None and cs["b2"].compound_extent is None
    # compound extents carry the point upwards, expressed in each ancestor
    assert cs["a1"].compound_extent.allclose(Extent((-1, 2, 1), (-1, 2, 1)))
    assert cs["ab"].compound_extent.allclose(Extent((0, 3, 2), (0, 3, 2)))


def test_points_and_directions_transform_differently() -> None:
    tree = CSTree()
    root = tree.add("root")
    c = tree.add("c", root, at.compose(at.translation([5, 0, 0]), at.rotation([0, 0, 1], math.pi / 2)))
    p = Coords.points([(1, 0, 0)], c).express(root)
    d = Coords.directions([(1, 0, 0)], c).express(root)
    np.testing.assert_allclose(p.values, [[5, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(d.values, [[0, 1, 0]], atol=1e-15)
    assert bool(d.is_direction[0]) and not bool(p.is_direction[0])
    # (1.27): a direction is T p - T 0
    t = c.t0
    np.testing.assert_allclose(d.values[0], (t @ [1, 0, 0, 1])[:3] - (t @ [0, 0, 0, 1])[:3], atol=1e-15)
    # mixed rows in one array, one call
    mixed = Coords([(1, 0, 0), (1, 0, 0)], c, [False, True]).express(root)
    np.testing.assert_allclose(mixed.values, [[5, 1, 0], [0, 1, 0]], atol=1e-15)
    # directions do not count towards extents
    dirs = tree.add("dirs", root, coords=[(100, 0, 0), (1, 1, 1)], is_direction=[True, False])
    assert dirs.local_extent == Extent((1, 1, 1), (1, 1, 1))
    np.testing.assert_allclose(dirs.root_coords, [[100, 0, 0], [1, 1, 1]])


def test_express_refuses_different_trees() -> None:
    tree = CSTree()
    a = tree.add("a", coords=[(1, 2, 3)])
    b = tree.add("b")
    with pytest.raises(ValueError, match=r"different trees \(roots 'a' and 'b'\)"):
        a.express(b)
    b.set_parent(a)  # now one tree: allowed
    np.testing.assert_allclose(a.express(b).values, [[1, 2, 3]])
    b.set_parent(None)
    with pytest.raises(ValueError, match="different trees"):
        express(a.local, b)


def test_cycle_refused_and_tree_unchanged() -> None:
    _, cs = runx()
    with pytest.raises(ValueError, match="ancestor of 'b2'.*cycle"):
        cs["b1"].set_parent(cs["b2"])
    with pytest.raises(ValueError, match="same CS.*cycle"):
        cs["a1"].set_parent(cs["a1"])
    assert cs["b1"].parent is cs["ab"] and cs["b2"].parent is cs["b1"]
    assert cs["b1"] in cs["ab"].children


def test_bad_at_refused() -> None:
    tree = CSTree()
    c = tree.add("c")
    with pytest.raises(ValueError, match="singular"):
        c.set_at(np.diag([1.0, 0.0, 1.0, 1.0]))
    bad = np.eye(4)
    bad[3, 0] = 1.0
    with pytest.raises(ValueError, match="last row"):
        c.set_at(bad)
    with pytest.raises(ValueError, match="4x4"):
        tree.add("d", at=np.eye(3))
    with pytest.raises(ValueError, match="already exists"):
        tree.add("c")


def test_table_1_2_at_change_counts() -> None:
    tree, cs = runx()
    tree.reset_counters()
    cs["a1"].set_at(at.translation([0, 0, 1]))
    # {C,D} for a1 and its child a2, {F} for ab only
    for name in ("a1", "a2"):
        assert cs[name].recomputed == {"C": 1, "D": 1}
    assert cs["ab"].recomputed == {"F": 1}
    assert not cs["b1"].recomputed and not cs["b2"].recomputed
    np.testing.assert_allclose(cs["a2"].root_coords, [[-1, 2, 2]], atol=1e-15)
    assert cs["ab"].compound_extent.allclose(Extent((-1, 2, 2), (-1, 2, 2)))


def test_table_1_2_parent_change_counts() -> None:
    tree, cs = runx()
    tree.reset_counters()
    cs["a2"].set_parent(cs["b2"])  # old ancestors a1, ab; new b2, b1, ab
    assert cs["a2"].recomputed == {"B": 1, "C": 1, "D": 1}
    for name in ("a1", "b2", "b1", "ab"):
        assert cs[name].recomputed == {"F": 1}, name
    assert cs["a1"].compound_extent is None
    # a2 kept its local AT, so its point moved with the new parent chain
    expected = (cs["b2"].t0 @ cs["a2"].at @ [0, 1, 0, 1])[:3]
    np.testing.assert_allclose(cs["a2"].root_coords[0], expected, atol=1e-14)


def test_table_1_2_coordinate_reference_and_shared_arrays() -> None:
    """Figure 1.6: one array placed by two CS under different parents (and different trees)."""
    tree = CSTree()
    r1 = tree.add("r1")
    r2 = tree.add("r2", at=at.translation([0, 10, 0]))
    shared = CoordArray([(1, 0, 0), (0, 1, 0)])
    c1 = tree.add("c1", r1, at.translation([5, 0, 0]), coords=shared)
    c2 = tree.add("c2", r2, at.rotation([0, 0, 1], math.pi), coords=shared)
    assert set(shared.users) == {c1, c2}
    tree.reset_counters()
    shared.set([(2, 0, 0), (0, 0, 3)])
    for c in (c1, c2):
        assert c.recomputed == {"A": 1, "D": 1, "E": 1, "F": 1}
    for r in (r1, r2):
        assert r.recomputed == {"F": 1}
    np.testing.assert_allclose(c1.root_coords, [[7, 0, 0], [5, 0, 3]], atol=1e-14)
    # T0 includes the root's own AT: root coordinates are in the vectorspace base the root is placed in
    np.testing.assert_allclose(c2.root_coords, [[-2, 10, 0], [0, 10, 3]], atol=1e-14)
    assert r1.compound_extent.allclose(Extent((5, 0, 0), (7, 0, 3)))
    # changing c2's reference: {D,E,F} locally, {F} for r2; c1 untouched
    tree.reset_counters()
    c2.set_coords(CoordArray([(1, 1, 1)]))
    assert c2.recomputed == {"D": 1, "E": 1, "F": 1}
    assert r2.recomputed == {"F": 1}
    assert not c1.recomputed and not r1.recomputed
    assert shared.users == (c1,)
    c2.share_coords(c1)
    np.testing.assert_allclose(c2.local.values, shared.values)


def test_shared_array_user_inside_another_users_subtree() -> None:
    """F must be recomputed deepest first when sharing CS are nested."""
    tree = CSTree()
    arr = CoordArray([(0, 0, 0)])
    top = tree.add("top", coords=arr)
    mid = tree.add("mid", top, at.translation([1, 0, 0]))
    low = tree.add("low", mid, at.translation([1, 0, 0]), coords=arr)
    tree.reset_counters()
    arr.set([(0, 0, 1)])
    assert top.recomputed["F"] == 1 and mid.recomputed["F"] == 1 and low.recomputed["F"] == 1
    assert top.compound_extent.allclose(Extent((0, 0, 1), (2, 0, 1)))


def test_coord_array_set_keeps_or_resets_flags() -> None:
    arr = CoordArray([(1, 0, 0), (0, 1, 0)], [True, False])
    arr.set([(2, 0, 0), (0, 2, 0)])
    assert arr.is_direction.tolist() == [True, False]
    arr.set([(1, 1, 1)])
    assert arr.is_direction.tolist() == [False]
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        arr.set([(1, 2)])
    with pytest.raises(ValueError):
        arr.values[0, 0] = 5.0  # read-only: edits must go through set() so invariants follow


def test_remove_subtree() -> None:
    tree, cs = runx()
    tree.remove(cs["a1"])
    assert "a1" not in tree and "a2" not in tree
    assert cs["ab"].children == (cs["b1"],)
    assert cs["ab"].compound_extent is None
    assert {n.name for n in tree.roots} == {"ab"}


def test_non_rigid_at_uses_general_inverse() -> None:
    tree = CSTree()
    root = tree.add("root")
    sheared = define(2, 0, 0, 1, 1, 0, 0, 0, 3, 1, 0, 0)
    c = tree.add("c", root, sheared, coords=[(1, 1, 1)])
    other = tree.add("o", root, at.rotation([1, 0, 0], 0.3))
    back = c.express(other).express(c)
    np.testing.assert_allclose(back.values, [[1, 1, 1]], atol=1e-12)
    # §1.2 via a CS: the sheared base as a child of the root
    base = tree.add("base", root, define(1, 1, 0, -2, 3, 1, 1, 1, 4, 0, 0, 0))
    np.testing.assert_allclose(Coords.points([(3, 8, 2)], root).express(base).values, [[19 / 4, 1, 1 / 4]])
