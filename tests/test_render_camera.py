"""Camera model: projection (3.11/3.12), pixel convention, primary rays."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.render import handmade as hm
from fdd_engine.render.camera import View, orthonormalise
from fdd_engine.render.errors import RenderError
from fdd_engine.render.phong import render_phong
from fdd_engine.render.wireframe import render_wireframe
from fdd_engine.space import at
from fdd_lang import ir


def _view(w: int = 64, h: int = 48, d: float = 2.0, m: float = 1.5) -> View:
    return View.make(np.eye(4), d, m, w, h)


def test_view_plane_centre_is_image_centre() -> None:
    v = _view()
    px = v.project(np.array([[5.0, 0.0, 0.0]]))[0]
    assert px == pytest.approx([32.0, 24.0])


def test_camera_y_maps_to_screen_left_and_z_up() -> None:
    v = _view()
    left = v.project(np.array([[0.0, 0.3, 0.0]]))[0]
    up = v.project(np.array([[0.0, 0.0, 0.3]]))[0]
    assert left[0] < 32.0 and left[1] == pytest.approx(24.0)
    assert up[1] < 24.0 and up[0] == pytest.approx(32.0)  # rows grow downward


def test_projection_formula_3_11() -> None:
    v = _view(d=2.0, m=1.5)
    p = np.array([[3.0, 0.4, -0.7]])
    k = 2.0 / (3.0 + 2.0)
    s = 1.5 * 48 / 2
    assert v.project(p)[0] == pytest.approx([32 - 0.4 * k * s, 24 + 0.7 * k * s])


def test_window_edges_and_field_of_view() -> None:
    v = _view(w=64, h=48, d=2.0, m=1.5)
    s1, s2 = v.half_extent
    assert s2 == pytest.approx(1 / 1.5) and s1 == pytest.approx((64 / 48) / 1.5)
    # the window's corners on the view plane land on the image corners
    assert v.project(np.array([[0.0, s1, s2]]))[0] == pytest.approx([0.0, 0.0])
    assert v.project(np.array([[0.0, -s1, -s2]]))[0] == pytest.approx([64.0, 48.0])
    # vertical field of view 2 atan(1/(m d))
    half_fov = np.arctan(1 / (1.5 * 2.0))
    top = np.array([[10.0, 0.0, (10.0 + 2.0) * np.tan(half_fov)]])  # seen from the eye at x = -2
    assert v.project(top)[0][1] == pytest.approx(0.0)


@pytest.mark.parametrize("pixel", [(0, 0), (10, 30), (63, 47)])
def test_primary_ray_through_a_pixel_centre_meets_what_projects_there(pixel: tuple[int, int]) -> None:
    """A glowing ball far smaller than a pixel, put on the line from the eye through pixel (col, row)'s
    centre: at one sample per pixel (the centre) that pixel alone sees it."""
    world = hm.look_at((1.0, -2.0, 0.5), (4.0, 1.0, 2.0))
    cam = hm.state("cam", ir.Camera(1.3, 0.8), world)
    v = View.from_state(cam, 64, 48)
    col, row = pixel
    y, z = v.pixel_to_plane(col + 0.5, row + 0.5)
    eye = np.array([-v.distance, 0.0, 0.0])
    along = np.array([v.distance, float(y), float(z)])
    centre = v.to_world((eye + 5.0 * along)[None, :])[0]
    radius = 0.2 * 5.0 * np.linalg.norm(along) / (v.distance * v.scale)  # a fifth of the pixel there
    glow = ir.SurfaceState(0.0, 0.0, diffuse=(0, 0, 0), emission=(1.0, 1.0, 1.0))
    f = hm.frame([hm.state("dot", ir.Sphere(radius), position=tuple(centre), surface=glow)], cam)
    img = render_phong(f, 64, 48)
    lit = np.argwhere(img[:, :, 0] > 0.5)
    assert lit.tolist() == [[row, col]]
    assert v.project(v.to_camera(centre[None, :]))[0] == pytest.approx([col + 0.5, row + 0.5])


def test_world_camera_round_trip_is_rigid() -> None:
    world = at.compose(at.translation((1, 2, 3)), at.rotation((1, 1, 0), 0.7))
    v = View.make(world, 1.0, 1.0, 10, 10)
    p = np.array([[0.3, -2.0, 5.0], [1.0, 1.0, 1.0]])
    assert v.to_world(v.to_camera(p)) == pytest.approx(p)
    assert v.eye_world == pytest.approx(at.apply_points(world, np.array([[-1.0, 0.0, 0.0]]))[0])


def test_scaled_camera_basis_is_orthonormalised() -> None:
    w = np.diag([3.0, 2.0, 0.5, 1.0])
    m = orthonormalise(w)
    assert np.allclose(m[:3, :3].T @ m[:3, :3], np.eye(3))


def test_bad_camera_parameters_are_rejected() -> None:
    with pytest.raises(ValueError, match="distance"):
        View.make(np.eye(4), 0.0, 1.0, 4, 4)
    with pytest.raises(ValueError, match="magnification"):
        View.make(np.eye(4), 1.0, -1.0, 4, 4)


def test_unusable_camera_is_a_render_error() -> None:
    flat = hm.state("cam", ir.Camera(1.0, 1.0), np.zeros((4, 4)))
    f = hm.frame([], flat)
    for render in (render_phong, render_wireframe):
        with pytest.raises(RenderError, match="camera 'cam'"):
            render(f, 8, 6)
