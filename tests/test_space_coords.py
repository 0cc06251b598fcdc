"""Coords (points vs directions, O(n) expression with one matrix) and bounding boxes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.space import at, bbox
from fdd_engine.space.coords import Coords, apply
from fdd_engine.space.cs import CSTree

small = st.floats(min_value=-5, max_value=5, allow_nan=False)
vec = st.tuples(small, small, small)


def test_coords_validation_and_immutability() -> None:
    tree = CSTree()
    c = tree.add("c")
    single = Coords((1, 2, 3), c)
    assert single.values.shape == (1, 3) and len(single) == 1
    assert np.asarray(single).shape == (1, 3)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        Coords([(1, 2)], c)
    with pytest.raises(ValueError, match="finite"):
        Coords([(1, float("nan"), 0)], c)
    with pytest.raises(ValueError, match="one flag per coordinate"):
        Coords([(1, 2, 3)], c, [True, False])
    with pytest.raises(ValueError):
        single.values[0, 0] = 9.0
    assert Coords([], c).values.shape == (0, 3)
    # same CS: expressing is the identity and keeps the object
    assert single.express(c) is single


def test_express_uses_one_matrix_for_all_rows() -> None:
    tree = CSTree()
    root = tree.add("root")
    a = tree.add("a", root, at.compose(at.translation([1, 2, 3]), at.rotation([1, 1, 0], 0.7)))
    b = tree.add("b", root, at.compose(at.translation([-3, 0, 1]), at.rotation([0, 0, 1], -1.1)))
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(500, 3))
    mask = rng.random(500) < 0.3
    out = Coords(pts, a, mask).express(b)
    t = np.linalg.inv(b.t0) @ a.t0
    homog = np.hstack([pts, (~mask)[:, None].astype(float)])
    np.testing.assert_allclose(out.values, (homog @ t.T)[:, :3], atol=1e-12)
    np.testing.assert_array_equal(out.is_direction, mask)
    np.testing.assert_allclose(out.in_root(), Coords(pts, a, mask).in_root(), atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(vec, vec, small)
def test_direction_is_difference_of_points(p: tuple[float, ...], t: tuple[float, ...], ang: float) -> None:
    """(1.27): a direction transforms as T p - T 0, and so lengths survive rigid maps."""
    m = at.compose(at.translation(t), at.rotation([0.3, -1, 2], ang))
    d = apply(m, [p], True)[0]
    np.testing.assert_allclose(d, apply(m, [p])[0] - apply(m, [(0, 0, 0)])[0], atol=1e-9)
    assert math.isclose(np.linalg.norm(d), np.linalg.norm(p), rel_tol=1e-9, abs_tol=1e-9)


# ---------------------------------------------------------------- bounding boxes


def test_extent_basics() -> None:
    assert bbox.extent_of(np.zeros((0, 3))) is None
    e = bbox.extent_of([(1, 2, 3), (-1, 5, 0)])
    assert e == bbox.Extent((-1, 2, 0), (1, 5, 3))
    np.testing.assert_allclose(e.size, [2, 3, 3])
    np.testing.assert_allclose(e.center, [0, 3.5, 1.5])
    assert bbox.union(None, None) is None
    assert bbox.union(e, None) == e
    assert bbox.union(e, bbox.Extent((0, 0, 0), (4, 4, 4))) == bbox.Extent((-1, 0, 0), (4, 5, 4))
    with pytest.raises(ValueError, match="lo <= hi"):
        bbox.Extent((1, 0, 0), (0, 0, 0))


def test_corners_are_the_eight_box_vertices() -> None:
    c = bbox.corners(bbox.Extent((0, 0, 0), (1, 2, 3)))
    assert c.shape == (8, 3)
    assert {tuple(v) for v in c.tolist()} == {(x, y, z) for x in (0, 1) for y in (0, 2) for z in (0, 3)}


def test_transform_extent_rotated_box_grows() -> None:
    """The 8-corner transport of B.1.4.3: a unit square rotated by 45 deg bounds to width sqrt(2)."""
    e = bbox.Extent((0, 0, 0), (1, 1, 0))
    r = bbox.transform_extent(e, at.rotation([0, 0, 1], math.pi / 4))
    np.testing.assert_allclose(r.size, [math.sqrt(2), math.sqrt(2), 0], atol=1e-15)
    moved = bbox.transform_extent(e, at.translation([1, 2, 3]))
    assert moved.allclose(bbox.Extent((1, 2, 3), (2, 3, 3)))
    assert bbox.transform_extent(None, np.eye(4)) is None


@settings(max_examples=40, deadline=None)
@given(st.lists(vec, min_size=1, max_size=10), vec, vec.filter(lambda v: np.linalg.norm(v) > 0.1), small)
@pytest.mark.slow
def test_transported_box_contains_transported_points(
    pts: list[tuple[float, ...]], t: tuple[float, ...], axis: tuple[float, ...], ang: float
) -> None:
    m = at.compose(at.translation(t), at.rotation(axis, ang))
    box = bbox.transform_extent(bbox.extent_of(pts), m)
    assert bool(np.all(box.contains(at.apply_points(m, np.array(pts)), tol=1e-9)))


def test_compound_extent_in_parent() -> None:
    tree = CSTree()
    root = tree.add("root")
    placed = at.compose(at.translation([10, 0, 0]), at.rotation([0, 0, 1], math.pi / 2))
    child = tree.add("child", root, placed, coords=[(0, 0, 0), (2, 1, 0)])
    box = child.compound_extent_in_parent()
    assert box.allclose(bbox.Extent((9, 0, 0), (10, 2, 0)))
    assert root.compound_extent.allclose(box)
