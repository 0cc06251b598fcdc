"""Curves: Hermite (2.22), clamped B-splines (B.1.2), parabola chains (3.5)-(3.10)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.space import curves
from fdd_engine.space.curves import BSplinePath, HermitePath, ParabolaPath
from fdd_lang import ir

coord = st.floats(min_value=-20, max_value=20, allow_nan=False)
point = st.tuples(coord, coord, coord)


def _fd(path: curves.Path, u: np.ndarray, h: float = 1e-6) -> np.ndarray:
    return (path.point(u + h) - path.point(u - h)) / (2 * h)


def _interior(n: int, segments: int) -> np.ndarray:
    """Parameters away from the ends and the segment joints, where central differences are valid."""
    u = np.linspace(0.0, 1.0, n)[1:-1]
    x = u * segments
    return u[np.abs(x - np.round(x)) > 1e-3]


# --------------------------------------------------------------------------- Hermite


def test_hermite_basis_values() -> None:
    h = curves.hermite_basis(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(h[0], [1, 0, 0, 0])
    np.testing.assert_allclose(h[1], [0.5, 0.125, 0.5, -0.125])
    np.testing.assert_allclose(h[2], [0, 0, 1, 0])


def test_hermite_basis_partition_and_derivative() -> None:
    s = np.linspace(0, 1, 101)
    h = curves.hermite_basis(s)
    np.testing.assert_allclose(h[:, 0] + h[:, 2], 1.0)
    dh = curves.hermite_basis_derivative(s[1:-1])
    fd = (curves.hermite_basis(s[1:-1] + 1e-6) - curves.hermite_basis(s[1:-1] - 1e-6)) / 2e-6
    np.testing.assert_allclose(dh, fd, atol=1e-7)
    # the f' weights have unit slope at their own end and zero at the other
    ends = curves.hermite_basis_derivative(np.array([0.0, 1.0]))
    np.testing.assert_allclose(ends, [[0, 1, 0, 0], [0, 0, 0, 1]])


def test_hermite_path_interpolates_points_and_tangents() -> None:
    pts = [(0, 0, 0), (1, 2, 0), (3, 1, 1), (4, 0, -1)]
    tans = [(1, 0, 0), (0, 1, 0), (1, 1, 1), (0, 0, 2)]
    path = HermitePath(pts, tans)
    m = len(pts) - 1
    u = np.arange(len(pts)) / m
    np.testing.assert_allclose(path.point(u), pts, atol=1e-14)
    # tangents are per-segment: d/du = m * tangent
    np.testing.assert_allclose(path.derivative(u), m * np.array(tans, dtype=float), atol=1e-12)
    ui = _interior(200, m)
    np.testing.assert_allclose(path.derivative(ui), _fd(path, ui), atol=1e-5)


def test_hermite_single_point_and_clamping() -> None:
    path = HermitePath([(1, 2, 3)], [(1, 0, 0)])
    np.testing.assert_allclose(path.point(np.array([0.0, 0.5, 2.0])), [[1, 2, 3]] * 3)
    np.testing.assert_allclose(path.derivative(np.array([0.3])), [[0, 0, 0]])
    two = HermitePath([(0, 0, 0), (1, 0, 0)], [(1, 0, 0), (1, 0, 0)])
    np.testing.assert_allclose(two.point(np.array([-1.0, 5.0])), [[0, 0, 0], [1, 0, 0]])
    assert two.point(0.5).shape == (3,)


def test_hermite_mismatched_tangents_refused() -> None:
    with pytest.raises(ValueError, match="one tangent per point"):
        HermitePath([(0, 0, 0), (1, 0, 0)], [(1, 0, 0)])


# --------------------------------------------------------------------------- B-spline


def test_uniform_clamped_knots() -> None:
    np.testing.assert_allclose(curves.uniform_clamped_knots(3, 4), [0, 0, 0, 0, 1, 1, 1, 1])
    np.testing.assert_allclose(curves.uniform_clamped_knots(2, 5), [0, 0, 0, 1 / 3, 2 / 3, 1, 1, 1])
    k = curves.uniform_clamped_knots(3, 7)
    assert len(k) == 7 + 3 + 1
    with pytest.raises(ValueError, match="at least 4 control points"):
        curves.uniform_clamped_knots(3, 3)


@pytest.mark.parametrize(("degree", "controls"), [(1, 2), (1, 5), (2, 3), (2, 6), (3, 4), (3, 9), (5, 8)])
def test_bspline_partition_of_unity_including_end(degree: int, controls: int) -> None:
    knots = curves.uniform_clamped_knots(degree, controls)
    t = np.linspace(0, 1, 257)  # includes t == 1, the B.1.2 end case
    b = curves.bspline_basis_all(degree, t, knots)
    assert b.shape == (257, controls)
    np.testing.assert_allclose(b.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(b >= -1e-15)
    # endpoint interpolation: only the first basis at 0, only the last at 1
    np.testing.assert_allclose(b[0], np.eye(controls)[0])
    np.testing.assert_allclose(b[-1], np.eye(controls)[-1])


def test_bspline_basis_scalar_matches_recursive_definition() -> None:
    knots = curves.uniform_clamped_knots(2, 5)

    def n_ref(i: int, n: int, t: float) -> float:  # the recursion of B.1.2, written out directly
        u = knots
        if t < u[i] or t > u[i + n + 1]:
            return 0.0
        if n == 0:
            return 1.0 if (u[i] <= t < u[i + 1]) or (t == 1 and u[i] < u[i + 1]) else 0.0
        a = (t - u[i]) / (u[i + n] - u[i]) * n_ref(i, n - 1, t) if u[i + n] > u[i] else 0.0
        b = 0.0
        if u[i + n + 1] > u[i + 1]:
            b = (u[i + n + 1] - t) / (u[i + n + 1] - u[i + 1]) * n_ref(i + 1, n - 1, t)
        return a + b

    for t in [0.0, 0.1, 1 / 3, 0.5, 0.9, 1.0]:
        for i in range(5):
            assert curves.bspline_basis(i, 2, t, knots) == pytest.approx(n_ref(i, 2, t), abs=1e-14)
    assert curves.bspline_basis(0, 2, np.array([0.0, 0.5]), knots).shape == (2,)
    with pytest.raises(ValueError, match="out of range"):
        curves.bspline_basis(5, 2, 0.5, knots)


def test_bspline_degree1_is_polyline() -> None:
    pts = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0)], dtype=float)
    path = BSplinePath(pts, 1)
    np.testing.assert_allclose(path.point(np.array([0.0, 0.25, 0.5, 0.75, 1.0])),
                               [[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [1, 0.5, 0], [1, 1, 0]])


def test_bspline_cubic_bezier_case() -> None:
    """With 4 controls and degree 3 the clamped B-spline is the Bezier cubic."""
    pts = np.array([(0, 0, 0), (1, 2, 0), (3, 2, 1), (4, 0, 0)], dtype=float)
    u = np.linspace(0, 1, 11)
    bern = np.stack([(1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u**2 * (1 - u), u**3], axis=1)
    np.testing.assert_allclose(BSplinePath(pts, 3).point(u), bern @ pts, atol=1e-13)


@settings(max_examples=40, deadline=None)
@given(st.lists(point, min_size=2, max_size=9), st.integers(min_value=1, max_value=4))
@pytest.mark.slow
def test_bspline_endpoints_and_derivative(pts: list[tuple[float, float, float]], degree: int) -> None:
    path = BSplinePath(pts, degree)
    assert path.degree == min(degree, len(pts) - 1)
    np.testing.assert_allclose(path.point(np.array([0.0, 1.0])), [pts[0], pts[-1]], atol=1e-12)
    # derivative vs finite differences away from knots (where higher derivatives jump)
    u = np.linspace(0.013, 0.987, 40)
    knots = path.knots
    u = u[np.min(np.abs(u[:, None] - knots[None, :]), axis=1) > 1e-3]
    scale = 1 + np.abs(np.array(pts)).max()
    np.testing.assert_allclose(path.derivative(u), _fd(path, u), atol=1e-5 * scale * len(pts) ** 2)


@pytest.mark.parametrize(("controls", "degree"), [(1, 3), (2, 1), (5, 2), (9, 3), (12, 5)])
def test_bspline_path_matches_full_basis_table(controls: int, degree: int) -> None:
    """The span-local evaluation equals sum_i N(i, p, u) P[i] with the full B.1.2 table."""
    pts = np.random.default_rng(controls).normal(size=(controls, 3))
    path = BSplinePath(pts, degree)
    u = np.linspace(0, 1, 301)
    full = curves.bspline_basis_all(path.degree, u, path.knots) @ pts
    np.testing.assert_allclose(path.point(u), full, atol=1e-12)


def test_bspline_low_point_count_lowers_degree() -> None:
    path = BSplinePath([(0, 0, 0), (2, 0, 0)], 3)
    assert path.degree == 1
    np.testing.assert_allclose(path.point(np.array([0.5])), [[1, 0, 0]])
    np.testing.assert_allclose(path.derivative(np.array([0.5])), [[2, 0, 0]])
    with pytest.raises(ValueError, match="degree must be >= 1"):
        BSplinePath([(0, 0, 0), (1, 0, 0)], 0)


# --------------------------------------------------------------------------- parabola chain


def test_parabola_hits_tips_at_chain_times() -> None:
    pts = np.array([(0, 0, 0), (4, 0, 0), (6, 3, 2), (6, 5, -1)], dtype=float)
    times = np.array([1.0, 0.5, 2.0])
    path = ParabolaPath(pts, times)
    u_tips = np.concatenate([[0.0], np.cumsum(times)]) / times.sum()
    np.testing.assert_allclose(path.point(u_tips), pts, atol=1e-12)


def test_parabola_is_physical_free_fall() -> None:
    pts = np.array([(0, 0, 0), (3, 1, 0), (5, 1, -4)], dtype=float)
    times = np.array([2.0, 1.0])
    path = ParabolaPath(pts, times)
    total = times.sum()
    for i, (a, b) in enumerate([(0.0, 2.0), (2.0, 3.0)]):
        tau = np.linspace(a + 0.01, b - 0.01, 50)
        u = tau / total
        vel = path.velocity(u)
        # constant horizontal velocity per arc equal to the horizontal displacement over the throw time
        expected_h = (pts[i + 1, :2] - pts[i, :2]) / times[i]
        np.testing.assert_allclose(vel[:, :2], np.broadcast_to(expected_h, (50, 2)), atol=1e-12)
        # vertical acceleration is G (second difference of z in chain time)
        h = 1e-3
        z = lambda t: path.point(t / total)[:, 2]  # noqa: E731
        acc = (z(tau + h) - 2 * z(tau) + z(tau - h)) / h**2
        np.testing.assert_allclose(acc, curves.G[2], atol=1e-3)
    u = _interior(300, 1)
    u = u[np.abs(u * total - 2.0) > 1e-3]
    np.testing.assert_allclose(path.derivative(u), _fd(path, u), atol=1e-5)


def test_parabola_symmetric_arc_apex() -> None:
    """A level throw of T seconds peaks at T/2 with height g T^2 / 8."""
    path = ParabolaPath([(0, 0, 0), (2, 0, 0)], [1.0])
    np.testing.assert_allclose(path.point(np.array([0.5]))[0], [1, 0, 9.81 / 8], atol=1e-12)


def test_parabola_bad_times_refused() -> None:
    with pytest.raises(ValueError, match="one throw time per arc"):
        ParabolaPath([(0, 0, 0), (1, 0, 0)], [1.0, 2.0])
    with pytest.raises(ValueError, match="positive"):
        ParabolaPath([(0, 0, 0), (1, 0, 0)], [0.0])
    with pytest.raises(ValueError, match="at least 2"):
        ParabolaPath([(0, 0, 0)], [])


# --------------------------------------------------------------------------- dispatch


def test_path_for_and_sample() -> None:
    h = curves.path_for(ir.HermiteCurve(points=((0, 0, 0), (1, 0, 0)), tangents=((1, 0, 0), (1, 0, 0))))
    b = curves.path_for(ir.BSplineCurve(points=((0, 0, 0), (1, 1, 0), (2, 0, 0)), degree=2))
    p = curves.path_for(ir.ParabolaChain(points=((0, 0, 0), (1, 0, 0)), times=(1.0,)))
    assert isinstance(h, HermitePath) and isinstance(b, BSplinePath) and isinstance(p, ParabolaPath)
    assert curves.path_for(ir.Sphere(radius=1.0)) is None
    assert curves.path_for(ir.Key()) is None
    for path in (h, b, p):
        assert isinstance(path, curves.Path)
        s = curves.sample(path, 17)
        assert s.shape == (17, 3)
        np.testing.assert_allclose(s[0], path.point(np.array([0.0]))[0])
        np.testing.assert_allclose(s[-1], path.point(np.array([1.0]))[0])
    with pytest.raises(ValueError, match="n >= 2"):
        curves.sample(h, 1)
