"""Wireframe: primitives drawn where they project, keys, lights, floor, traces, safe clipping."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.render import handmade as hm
from fdd_engine.render.camera import View
from fdd_engine.render.raster import line_coverage
from fdd_engine.render.wireframe import (
    FLOOR_COLOUR,
    KEY_AXIS,
    KEY_COLOUR,
    LIGHT_COLOUR,
    TRACE_COLOUR,
    WireframeOptions,
    render_wireframe,
)
from fdd_engine.space import at
from fdd_lang import ir

W, H = 64, 48


def _px(frame, p) -> np.ndarray:
    v = View.from_state(frame.camera, W, H)
    return v.project(v.to_camera(np.asarray([p], float)))[0]


def _near(img: np.ndarray, xy: np.ndarray, r: int = 1) -> np.ndarray:
    c, rr = int(xy[0]), int(xy[1])
    return img[max(rr - r, 0):rr + r + 1, max(c - r, 0):c + r + 1].reshape(-1, 3)


def _has_colour(pixels: np.ndarray, colour: tuple[float, float, float]) -> bool:
    """Some pixel shows `colour` at some coverage (on black, a partly covered pixel is k·colour)."""
    c = np.asarray(colour)
    strong = pixels[pixels.max(axis=1) > 0.05]
    if len(strong) == 0:
        return False
    k = strong @ c / (c @ c)
    return bool(np.any(np.abs(strong - k[:, None] * c).max(axis=1) < 1e-5))


def test_sphere_wireframe_draws_its_projected_outline() -> None:
    cam = hm.camera_state((-10, 0, 0), (0, 0, 0), distance=2.0, magnification=4.0)
    f = hm.frame([hm.state("s", ir.Sphere(1.0))], cam)
    img = render_wireframe(f, W, H)
    radius_px = 2.0 * np.tan(np.arcsin(0.1)) * (4.0 * H / 2)  # silhouette on the view plane, in pixels
    centre = np.array([W / 2, H / 2])
    for ang in np.linspace(0, 2 * np.pi, 12, endpoint=False):
        d = np.array([np.cos(ang), np.sin(ang)])
        on = _near(img, centre + radius_px * d)
        off = _near(img, centre + (radius_px + 4) * d)
        assert on.max() > 0.3, ang
        assert off.max() == 0.0, ang


def test_lines_are_antialiased_coverage() -> None:
    cov = line_coverage(np.array([[0.0, 10.5]]), np.array([[64.0, 10.5]]), W, H)
    assert cov[10] == pytest.approx(np.ones(W))  # on the row centres: full coverage
    assert cov.sum() == pytest.approx(W)
    cov = line_coverage(np.array([[0.0, 10.75]]), np.array([[64.0, 10.75]]), W, H)
    assert cov[10, 5] == pytest.approx(0.75) and cov[11, 5] == pytest.approx(0.25)
    steep = line_coverage(np.array([[20.5, 0.0]]), np.array([[20.5, 48.0]]), W, H)
    assert steep[:, 20] == pytest.approx(np.ones(H))
    a, b = np.array([[-1e300, np.nan], [1e9, -1e9]]), np.array([[1e300, 3.0], [-1e9, 1e9]])
    wild = line_coverage(a, b, W, H)
    assert np.all(np.isfinite(wild)) and wild.max() <= 1.0


def test_camera_among_the_objects_never_produces_garbage() -> None:
    # eye inside a big sphere, right above a floor grid whose lines pass under and behind the eye
    cam = hm.camera_state((0.3, 0.2, 0.05), (3, 1, 0.0), distance=0.5, magnification=1.0)
    objs = [hm.state("s", ir.Sphere(2.0)), hm.state("p", ir.Plane(10, 10)),
            hm.state("c", ir.Cylinder(0.3, 2.0), position=(0.3, 0.2, -1))]
    img = render_wireframe(hm.frame(objs, cam), W, H, WireframeOptions(floor=True))
    assert np.all(np.isfinite(img)) and img.min() >= 0.0 and img.max() <= 1.0
    assert (img.max(axis=2) > 0).mean() > 0.02


def _top() -> object:
    """Looking straight down from 10 m: 1 m on the floor is 16 pixels."""
    return hm.camera_state((0, 0, 10), (0, 0, 0), distance=2.0, magnification=4.0, up=(0, 1, 0))


def test_floor_grid_is_optional() -> None:
    cam = _top()
    f = hm.frame([], cam)
    bare = render_wireframe(f, W, H)
    floor = render_wireframe(f, W, H, WireframeOptions(floor=True))
    assert bare.max() == 0.0
    assert _has_colour(_near(floor, _px(f, (0.0, 0.0, 0.0))), FLOOR_COLOUR)
    # grid lines at whole metres: (1, 0.5) is on one, (0.5, 0.5) on none
    assert _near(floor, _px(f, (1.0, 0.5, 0.0)), 0).max() > 0.1
    assert _near(floor, _px(f, (0.5, 0.5, 0.0)), 0).max() == 0.0


def test_key_is_drawn_as_its_cs_axes() -> None:
    cam = hm.camera_state((-6, -4, 3), (0, 0, 0))
    key = hm.state("k", ir.Key(), at.compose(at.translation((0.5, 0.5, 1.0)), at.rotation((0, 0, 1), 0.4)))
    f = hm.frame([key], cam)
    img = render_wireframe(f, W, H)
    tip = at.apply_points(key.world, np.array([[KEY_AXIS / 2, 0, 0], [0, 0, KEY_AXIS / 2]]))
    for p in tip:
        near = _near(img, _px(f, p))
        assert _has_colour(near, KEY_COLOUR)
    # the vertical to the floor (the world's xy-plane) half way down
    assert _near(img, _px(f, (0.5, 0.5, 0.5))).max() > 0.3


def test_light_star_and_active_camera() -> None:
    cam = hm.camera_state((-6, -4, 3), (0, 0, 0))
    other = hm.camera_state((2, 2, 1), (0, 0, 0), name="other")
    light = hm.state("l", ir.Light(), position=(0.5, -0.5, 1.0))
    f = hm.frame([light, other, cam], cam)
    img = render_wireframe(f, W, H)
    centre = _near(img, _px(f, (0.5, -0.5, 1.0)))
    assert _has_colour(centre, LIGHT_COLOUR)
    assert _near(img, _px(f, other.world[:3, 3]), 2).max() > 0.3  # the other camera's frustum


def test_traces_from_a_polyline_or_a_callable() -> None:
    cam = _top()
    f = hm.frame([], cam, settings=ir.Settings(duration=2.0))
    line = np.array([[0, 0, 0], [1, 1, 0.0]])
    img = render_wireframe(f, W, H, WireframeOptions(traces={"a": line}))
    near = _near(img, _px(f, (0.5, 0.5, 0.0)))
    assert _has_colour(near, TRACE_COLOUR)

    def circle(times: np.ndarray) -> np.ndarray:
        a = 0.5 * np.pi * times  # half a turn over the duration [0, 2]
        return np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1)

    img = render_wireframe(f, W, H, WireframeOptions(traces={"c": circle}))
    assert _near(img, _px(f, (0.0, 1.0, 0.0))).max() > 0.3
    assert _near(img, _px(f, (0.0, -1.0, 0.0)), 0).max() == 0.0


def test_hidden_objects_are_not_drawn() -> None:
    cam = hm.camera_state((-6, 0, 0), (0, 0, 0))
    f = hm.frame([hm.state("s", ir.Sphere(1.0), exists=False)], cam)
    assert render_wireframe(f, W, H).max() == 0.0


def test_paths_are_drawn_as_polylines() -> None:
    cam = hm.camera_state((-6, -4, 3), (0, 0, 0))
    curve = ir.BSplineCurve(((0, 0, 0), (1, 0, 1), (2, 0, 0)), degree=2)
    f = hm.frame([hm.state("b", curve)], cam)
    img = render_wireframe(f, W, H)
    assert _near(img, _px(f, (1.0, 0.0, 0.5))).max() > 0.3  # the apex of the quadratic


def test_light_outside_the_view_draws_nothing() -> None:
    cam = hm.camera_state((-6, 0, 0), (0, 0, 0))
    for pos in ((0, 40, 0), (0, 0, -40), (-10, 0, 0), (-6, 0, 0)):  # left, below, behind, at the eye
        f = hm.frame([hm.state("l", ir.Light(), position=pos)], cam)
        assert render_wireframe(f, W, H).max() == 0.0, pos
