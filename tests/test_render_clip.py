"""3D clipping (3.13-3.14): never wild screen coordinates, exact clipped ends."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.render.camera import View
from fdd_engine.render.clip import NEAR_FACTOR, clip_segments

D = 1.5
S1, S2 = 4 / 3, 1.0
VIEW = View.make(np.eye(4), D, 1.0, 64, 48)


def _clip(p0: list[list[float]], p1: list[list[float]]):
    return clip_segments(np.array(p0, float), np.array(p1, float), D, S1, S2)


def _screen_ok(c) -> None:
    assert np.all(np.isfinite(c.p0)) and np.all(np.isfinite(c.p1))
    for p in (c.p0[c.visible], c.p1[c.visible]):
        assert np.all(p[:, 0] >= -NEAR_FACTOR * D - 1e-9)
        px = VIEW.project(p)
        assert np.all(np.isfinite(px))
        assert np.all((px[:, 0] >= -1e-4) & (px[:, 0] <= 64 + 1e-4))
        assert np.all((px[:, 1] >= -1e-4) & (px[:, 1] <= 48 + 1e-4))


def test_segment_inside_is_unchanged() -> None:
    c = _clip([[2.0, -0.3, 0.1]], [[3.0, 0.4, -0.2]])
    assert c.visible[0]
    assert c.p0[0] == pytest.approx([2.0, -0.3, 0.1]) and c.p1[0] == pytest.approx([3.0, 0.4, -0.2])


def test_fully_behind_the_eye_is_invisible() -> None:
    c = _clip([[-5.0, 0.0, 0.0], [-2.0, 1.0, 1.0]], [[-3.0, 0.1, 0.0], [-1.6, -1.0, 0.0]])
    assert not np.any(c.visible)
    _screen_ok(c)


def test_segment_crossing_the_eye_plane_is_cut_at_the_near_limit() -> None:
    c = _clip([[-4.0, 0.01, 0.02]], [[5.0, 0.01, 0.02]])
    assert c.visible[0]
    assert c.p0[0][0] == pytest.approx(-NEAR_FACTOR * D)
    _screen_ok(c)


def test_segment_through_the_eye_itself_gives_finite_coordinates() -> None:
    c = _clip([[-D - 1.0, 0.0, 0.0]], [[3.0, 0.0, 0.0]])  # passes exactly through the eye
    _screen_ok(c)
    assert c.visible[0]


def test_line_parallel_to_view_plane_very_close_to_the_eye() -> None:
    # x = -d + 1e-9: just in front of the eye, long in y; behind the near limit so invisible
    c = _clip([[-D + 1e-9, -1e6, 0.0]], [[-D + 1e-9, 1e6, 0.0]])
    assert not c.visible[0]
    _screen_ok(c)
    # at the near limit it projects tenfold enlarged and must be cut to the window
    x = -NEAR_FACTOR * D + 1e-6
    c = _clip([[x, -1e6, 0.05]], [[x, 1e6, 0.05]])
    assert c.visible[0]
    _screen_ok(c)
    px = VIEW.project(np.stack([c.p0[0], c.p1[0]]))
    assert sorted(px[:, 0]) == pytest.approx([0.0, 64.0], abs=1e-4)


def test_clipped_ends_lie_on_the_segment_and_on_the_window_border() -> None:
    a, b = np.array([1.0, -3.0, 0.2]), np.array([2.0, 4.0, -0.1])
    c = _clip([a.tolist()], [b.tolist()])
    assert c.visible[0]
    for p in (c.p0[0], c.p1[0]):
        t = np.dot(p - a, b - a) / np.dot(b - a, b - a)
        assert a + t * (b - a) == pytest.approx(p, abs=1e-9)
    px = VIEW.project(np.stack([c.p0[0], c.p1[0]]))
    assert sorted(px[:, 0]) == pytest.approx([0.0, 64.0])


def test_non_finite_and_degenerate_segments() -> None:
    c = _clip([[np.nan, 0, 0], [np.inf, 0, 0], [2.0, 0.1, 0.1], [2.0, 9.0, 9.0]],
              [[1.0, 0, 0], [1.0, 0, 0], [2.0, 0.1, 0.1], [2.0, 9.0, 9.0]])
    assert c.visible.tolist() == [False, False, True, False]
    _screen_ok(c)


coord = st.floats(-50, 50, allow_nan=False)
point = st.tuples(coord, coord, coord)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(point, point), min_size=1, max_size=20))
@pytest.mark.slow
def test_random_segments_never_leave_the_window(segs) -> None:
    p0 = np.array([s[0] for s in segs], float)
    p1 = np.array([s[1] for s in segs], float)
    c = clip_segments(p0, p1, D, S1, S2)
    _screen_ok(c)
    # brute force: a visible sample point of the original segment implies a visible result
    t = np.linspace(0, 1, 201)
    for i in range(len(segs)):
        pts = p0[i] + t[:, None] * (p1[i] - p0[i])
        front = pts[:, 0] > -NEAR_FACTOR * D + 1e-6
        w = np.where(front, pts[:, 0] + D, 1.0)
        y, z = pts[:, 1] * D / w, pts[:, 2] * D / w
        inside = front & (np.abs(y) < S1 * 0.999) & (np.abs(z) < S2 * 0.999)
        if np.any(inside):
            assert c.visible[i]
