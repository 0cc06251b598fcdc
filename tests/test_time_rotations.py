"""SO(3) helpers and the pose interpolation built on them."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.space import at
from fdd_engine.time import rotations as so3
from fdd_engine.time.interpolate import PairEnds, interpolate, time_warp

vec = st.tuples(*[st.floats(-3.0, 3.0, allow_nan=False)] * 3).map(np.array)


def _random_rotation(w: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(w)
    if n == 0:
        return np.eye(3)
    return at.rotation(w, n)[:3, :3]


@given(vec)
@pytest.mark.slow
def test_exp_matches_the_axis_angle_rotation(w):
    np.testing.assert_allclose(so3.exp(w[None])[0], _random_rotation(w), atol=1e-12)


@given(vec)
@pytest.mark.slow
def test_log_inverts_exp_up_to_the_shortest_angle(w):
    r = _random_rotation(w)
    back = so3.exp(so3.log(r[None]))[0]
    np.testing.assert_allclose(back, r, atol=1e-9)
    assert np.linalg.norm(so3.log(r[None])[0]) <= np.pi + 1e-12


def test_log_near_zero_and_at_pi():
    tiny = np.array([1e-12, -2e-12, 3e-12])
    np.testing.assert_allclose(so3.log(so3.exp(tiny[None]))[0], tiny, atol=1e-20)
    half_turn = np.diag([1.0, -1.0, -1.0])
    w = so3.log(half_turn[None])[0]
    np.testing.assert_allclose(np.abs(w), [np.pi, 0, 0], atol=1e-12)


def test_log_is_exact_on_both_sides_of_the_switch_to_the_quaternion_route():
    """log uses the antisymmetric part unless cos(th) < -0.9 (th > 2.69): sweep the angle across
    that switch and up to just below a half turn, about a skew axis, in one batch."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    angles = np.concatenate((np.linspace(2.6, 2.8, 41), [np.arccos(-0.9)], np.pi - np.logspace(-9, -1, 9)))
    w = angles[:, None] * axis
    np.testing.assert_allclose(so3.log(so3.exp(w)), w, atol=1e-7)
    np.testing.assert_allclose(so3.log(so3.exp(w[:42])), w[:42], atol=1e-12)


@given(vec, vec)
@settings(max_examples=50)
@pytest.mark.slow
def test_right_jacobian_inverse_gives_the_body_velocity(phi, dphi):
    if np.linalg.norm(phi) > 3.0:
        phi = phi * (3.0 / np.linalg.norm(phi))
    dphi = dphi * 1e-3
    jinv_w = so3.right_jacobian_inv(phi[None], dphi[None])[0]
    # exp(phi + J^-1 w h) ~ exp(phi) exp(w h) for small h
    h = 1e-6
    lhs = so3.exp((phi + jinv_w * h)[None])[0]
    rhs = so3.exp(phi[None])[0] @ so3.exp((dphi * h)[None])[0]
    np.testing.assert_allclose(lhs, rhs, atol=1e-12)


def test_identity_time_warp_and_eased_warp():
    s = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(time_warp(s, 1.0, 1.0), s)
    np.testing.assert_allclose(time_warp(s, 0.0, 0.0), 3 * s**2 - 2 * s**3)


def _ends(t0: float, t1: float, members: list[tuple[np.ndarray, ...]], manner: str) -> PairEnds:
    """PairEnds of a group: per member (p0, r0, p1, r1, v0, w0, v1, w1)."""
    cols = [np.stack(c) for c in zip(*members, strict=True)]
    return PairEnds(t0, t1, *cols, manner)


@given(vec, vec, vec, vec, st.sampled_from(["C0", "C1"]))
@settings(max_examples=60)
@pytest.mark.slow
def test_interpolated_bases_stay_orthonormal_and_hit_both_ends(w0, w1, om0, om1, manner):
    """Two members with swapped ends in one group: each gets its own motion."""
    r0, r1 = _random_rotation(w0), _random_rotation(w1)
    z, one = np.zeros(3), np.ones(3)
    ends = _ends(1.0, 3.0, [(z, r0, one, r1, z, om0, z, om1), (one, r1, z, r0, z, om1, z, om0)], manner)
    t = np.linspace(1.0, 3.0, 41)
    m = interpolate(ends, t)
    assert m.shape == (2, 41, 4, 4)
    assert np.all(at.is_rigid(m, tol=1e-9))
    for g, (a, b) in enumerate(((r0, r1), (r1, r0))):
        np.testing.assert_allclose(m[g, 0, :3, :3], a, atol=1e-9)
        np.testing.assert_allclose(m[g, -1, :3, :3], b, atol=1e-9)
    np.testing.assert_allclose(m[0, [0, -1], :3, 3], [z, one], atol=1e-12)
    np.testing.assert_allclose(m[1, [0, -1], :3, 3], [one, z], atol=1e-12)


def test_c1_rotation_reproduces_both_end_angular_velocities():
    r0 = _random_rotation(np.array([0.3, -0.2, 0.5]))
    r1 = _random_rotation(np.array([-1.0, 0.7, 0.2]))
    om0, om1 = np.array([0.5, 0.0, -0.3]), np.array([0.0, 1.2, 0.4])
    z = np.zeros(3)
    ends = _ends(0.0, 2.0, [(z, r0, z, r1, z, om0, z, om1)], "C1")
    h = 1e-6
    m = interpolate(ends, np.array([0.0, h, 2.0 - h, 2.0]))[0, :, :3, :3]
    np.testing.assert_allclose(so3.log((m[0].T @ m[1])[None])[0] / h, om0, atol=1e-5)
    np.testing.assert_allclose(so3.log((m[2].T @ m[3])[None])[0] / h, om1, atol=1e-5)


def test_an_unknown_manner_raises():
    z, r = np.zeros(3), np.eye(3)
    with pytest.raises(ValueError, match="C2"):
        interpolate(_ends(0.0, 1.0, [(z, r, z, r, z, z, z, z)], "C2"), np.array([0.5]))
