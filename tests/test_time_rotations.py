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


@given(vec, vec)
@settings(max_examples=50)
@pytest.mark.slow
def test_right_jacobian_inverse_gives_the_body_velocity(phi, dphi):
    if np.linalg.norm(phi) > 3.0:
        phi = phi * (3.0 / np.linalg.norm(phi))
    dphi = dphi * 1e-3
    jinv = so3.right_jacobian_inv(phi[None])[0]
    # exp(phi + J^-1 w h) ~ exp(phi) exp(w h) for small h
    h = 1e-6
    lhs = so3.exp((phi + jinv @ dphi * h)[None])[0]
    rhs = so3.exp(phi[None])[0] @ so3.exp((dphi * h)[None])[0]
    np.testing.assert_allclose(lhs, rhs, atol=1e-12)


def test_identity_time_warp_and_eased_warp():
    s = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(time_warp(s, 1.0, 1.0), s)
    np.testing.assert_allclose(time_warp(s, 0.0, 0.0), 3 * s**2 - 2 * s**3)


@given(vec, vec, vec, vec, st.sampled_from(["C0", "C1"]))
@settings(max_examples=60)
@pytest.mark.slow
def test_interpolated_bases_stay_orthonormal_and_hit_both_ends(w0, w1, om0, om1, manner):
    r0, r1 = _random_rotation(w0), _random_rotation(w1)
    ends = PairEnds(1.0, 3.0, np.zeros(3), r0, np.ones(3), r1, np.zeros(3), om0, np.zeros(3), om1, manner)
    t = np.linspace(1.0, 3.0, 41)
    m = interpolate(ends, t)
    assert np.all(at.is_rigid(m, tol=1e-9))
    np.testing.assert_allclose(m[0, :3, :3], r0, atol=1e-9)
    np.testing.assert_allclose(m[-1, :3, :3], r1, atol=1e-9)


def test_c1_rotation_reproduces_both_end_angular_velocities():
    r0 = _random_rotation(np.array([0.3, -0.2, 0.5]))
    r1 = _random_rotation(np.array([-1.0, 0.7, 0.2]))
    om0, om1 = np.array([0.5, 0.0, -0.3]), np.array([0.0, 1.2, 0.4])
    ends = PairEnds(0.0, 2.0, np.zeros(3), r0, np.zeros(3), r1, np.zeros(3), om0, np.zeros(3), om1, "C1")
    h = 1e-6
    m = interpolate(ends, np.array([0.0, h, 2.0 - h, 2.0]))[:, :3, :3]
    np.testing.assert_allclose(so3.log((m[0].T @ m[1])[None])[0] / h, om0, atol=1e-5)
    np.testing.assert_allclose(so3.log((m[2].T @ m[3])[None])[0] / h, om1, atol=1e-5)
