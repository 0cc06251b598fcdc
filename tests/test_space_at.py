"""Affine transforms: layout, composition, rigid inversion, the §1.2 base transformation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.space import at

finite = st.floats(min_value=-10, max_value=10, allow_nan=False)
vec3 = st.tuples(finite, finite, finite)
axis3 = vec3.filter(lambda v: math.hypot(*v) > 1e-3)
angle = st.floats(min_value=-7, max_value=7, allow_nan=False)


def test_identity_shapes() -> None:
    assert at.identity().shape == (4, 4)
    stack = at.identity(3)
    assert stack.shape == (3, 4, 4)
    np.testing.assert_array_equal(stack[2], np.eye(4))
    stack[0, 0, 0] = 5.0  # a real copy, not a broadcast view
    assert stack[1, 0, 0] == 1.0


def test_translation_moves_points_not_directions() -> None:
    t = at.translation([1.0, 2.0, 3.0])
    np.testing.assert_allclose(at.apply_points(t, [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]), [[1, 2, 3], [2, 3, 4]])
    np.testing.assert_allclose(at.apply_directions(t, [[1.0, 1.0, 1.0]]), [[1, 1, 1]])


def test_rotation_right_hand_rule() -> None:
    # quarter turn about +z takes x to y, y to -x
    r = at.rotation([0, 0, 1], math.pi / 2)
    out = at.apply_points(r, [[1, 0, 0], [0, 1, 0]])
    np.testing.assert_allclose(out, [[0, 1, 0], [-1, 0, 0]], atol=1e-15)
    # about +x takes y to z
    r = at.rotation([2, 0, 0], math.pi / 2)
    np.testing.assert_allclose(at.apply_points(r, [[0, 1, 0]]), [[0, 0, 1]], atol=1e-15)


def test_rotation_batched_matches_single() -> None:
    axes = np.array([[0, 0, 1], [1, 1, 0], [0.2, -1, 3]], dtype=float)
    angles = np.array([0.3, -1.0, 2.5])
    batch = at.rotation(axes, angles)
    assert batch.shape == (3, 4, 4)
    for i in range(3):
        np.testing.assert_allclose(batch[i], at.rotation(axes[i], angles[i]))
    # one axis, many angles
    assert at.rotation([0, 0, 1], angles).shape == (3, 4, 4)


def test_rotation_zero_axis_refused() -> None:
    with pytest.raises(ValueError, match="zero vector"):
        at.rotation([0, 0, 0], 1.0)


def test_bad_shapes_refused() -> None:
    with pytest.raises(ValueError, match=r"\(\.\.\., 4, 4\)"):
        at.invert(np.eye(3))
    with pytest.raises(ValueError, match="last dimension of 3"):
        at.translation([1.0, 2.0])


@settings(max_examples=60, deadline=None)
@given(axis3, angle, vec3)
def test_invert_rigid_is_inverse(axis: tuple[float, ...], a: float, t: tuple[float, ...]) -> None:
    m = at.compose(at.translation(t), at.rotation(axis, a))
    assert bool(at.is_rigid(m))
    np.testing.assert_allclose(at.compose(m, at.invert(m)), np.eye(4), atol=1e-12)
    np.testing.assert_allclose(at.invert(m), np.linalg.inv(m), atol=1e-12)


def test_invert_batched() -> None:
    m = at.compose(at.translation([[1, 2, 3], [0, -1, 5]]), at.rotation([[0, 0, 1], [1, 0, 0]], [0.5, 1.5]))
    inv = at.invert(m)
    np.testing.assert_allclose(m @ inv, at.identity(2), atol=1e-12)


def test_compose_order_rightmost_first() -> None:
    t = at.translation([1, 0, 0])
    r = at.rotation([0, 0, 1], math.pi / 2)
    # rotate first then translate: (1,0,0) -> (0,1,0) -> (1,1,0)
    np.testing.assert_allclose(at.apply_points(at.compose(t, r), [[1, 0, 0]]), [[1, 1, 0]], atol=1e-15)
    # translate first then rotate: (1,0,0) -> (2,0,0) -> (0,2,0)
    np.testing.assert_allclose(at.apply_points(at.compose(r, t), [[1, 0, 0]]), [[0, 2, 0]], atol=1e-15)
    np.testing.assert_array_equal(at.compose(), np.eye(4))


def test_is_rigid_rejects_scale_shear_reflection() -> None:
    assert bool(at.is_rigid(np.eye(4)))
    assert not bool(at.is_rigid(np.diag([2.0, 1.0, 1.0, 1.0])))
    assert not bool(at.is_rigid(np.diag([-1.0, 1.0, 1.0, 1.0])))  # det -1
    shear = np.eye(4)
    shear[0, 1] = 0.1
    assert not bool(at.is_rigid(shear))
    assert at.is_rigid(at.identity(4)).shape == (4,)


def test_from_basis_columns() -> None:
    m = at.from_basis([0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, 2, 1])
    np.testing.assert_array_equal(m[:3, 0], [0, 1, 0])
    np.testing.assert_array_equal(m[:3, 1], [-1, 0, 0])
    np.testing.assert_array_equal(m[:3, 3], [0, 2, 1])
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    # the basis vector (1,0,0) of the child is its column 0 in the parent
    np.testing.assert_allclose(at.apply_directions(m, [[1, 0, 0]]), [[0, 1, 0]])


def test_thesis_base_transformation_example() -> None:
    """§1.2: B'_B columns (1,1,0), (-2,3,1), (1,1,4); P_B = (3,8,2) => P_B' = (19/4, 1, 1/4)."""
    p = at.base_transform([(1, 1, 0), (-2, 3, 1), (1, 1, 4)], (3, 8, 2))
    np.testing.assert_allclose(p, [19 / 4, 1, 1 / 4], rtol=1e-14)
    # and back: P_B = B'_B P_B'
    back = 19 / 4 * np.array([1, 1, 0]) + 1 * np.array([-2, 3, 1]) + 1 / 4 * np.array([1, 1, 4])
    np.testing.assert_allclose(back, [3, 8, 2])


def test_base_transform_general_inverse_agrees() -> None:
    cols = [(1, 1, 0), (-2, 3, 1), (1, 1, 4)]
    m = at.from_basis(*cols, (0, 0, 0))
    pts = np.array([[3.0, 8.0, 2.0], [1.0, -1.0, 0.5]])
    np.testing.assert_allclose(at.apply_points(at.invert_general(m), pts), at.base_transform(cols, pts))


def test_base_transform_dependent_basis_refused() -> None:
    with pytest.raises(ValueError, match="linearly dependent"):
        at.base_transform([(1, 0, 0), (2, 0, 0), (0, 0, 1)], (1, 1, 1))


S = math.sqrt(2) / 2


def define(*args: float) -> np.ndarray:
    """The thesis's ATDesc.Define: 12 numbers, the four columns kept together."""
    c = np.asarray(args, dtype=float).reshape(4, 3)
    return at.from_basis(c[0], c[1], c[2], c[3])


def test_thesis_coordinate_example_runx() -> None:
    """§1.5 / B.1.4.1 (figure 1.5, the Runx procedure): ab is the root; b1 = Define(1,0,0, 0,1,0,
    0,0,1, 0,0,2) under ab, b2 = Define(S,S,0, -S,S,0, 0,0,1, -1,2,0) under b1, a1 = Define(1,0,0,
    0,1,0, 0,0,1, 1,1,1) under ab, a2 = Define(0,1,0, -1,0,0, 0,0,1, 0,2,1) under a1. The point
    (0,1,0) of a2 expressed in b2 is (sqrt 2, 0, 0): T = T0(b2)^-1 T0(a2) with T0 the chain to ab (1.26)."""
    b1 = define(1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 2)
    b2 = define(S, S, 0, -S, S, 0, 0, 0, 1, -1, 2, 0)
    a1 = define(1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1)
    a2 = define(0, 1, 0, -1, 0, 0, 0, 0, 1, 0, 2, 1)
    t = at.compose(at.invert(at.compose(b1, b2)), a1, a2)
    np.testing.assert_allclose(at.apply_points(t, [[0, 1, 0]]), [[math.sqrt(2), 0, 0]], atol=1e-15)
    # the rotations the text names: pi/4 and pi/2 about B[2]
    np.testing.assert_allclose(b2[:3, :3], at.rotation([0, 0, 1], math.pi / 4)[:3, :3], atol=1e-15)
    np.testing.assert_allclose(a2[:3, :3], at.rotation([0, 0, 1], math.pi / 2)[:3, :3], atol=1e-15)
    # root coordinates: (0,1,0) in a2 -> (-1,2,1) in a1 -> (0,3,2) in ab; and back again
    np.testing.assert_allclose(at.apply_points(a2, [[0, 1, 0]]), [[-1, 2, 1]], atol=1e-15)
    np.testing.assert_allclose(at.apply_points(at.compose(a1, a2), [[0, 1, 0]]), [[0, 3, 2]], atol=1e-15)
    np.testing.assert_allclose(at.apply_points(at.invert(t), [[math.sqrt(2), 0, 0]]), [[0, 1, 0]], atol=1e-15)


def test_points_and_directions_transform_differently() -> None:
    """(1.27): a point gets R p + t, a direction T p - T 0 = R p."""
    m = at.compose(at.translation([5, 0, 0]), at.rotation([0, 0, 1], math.pi / 2))
    np.testing.assert_allclose(at.apply_points(m, [[1, 0, 0]]), [[5, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(at.apply_directions(m, [[1, 0, 0]]), [[0, 1, 0]], atol=1e-15)
    diff = at.apply_points(m, [[1, 0, 0]]) - at.apply_points(m, [[0, 0, 0]])
    np.testing.assert_allclose(at.apply_directions(m, [[1, 0, 0]]), diff, atol=1e-15)
