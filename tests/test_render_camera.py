"""Camera model: projection (3.11/3.12), pixel convention, primary rays, supersampling offsets."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.render import handmade as hm
from fdd_engine.render.camera import View, orthonormalise, sample_offsets
from fdd_engine.render.materials import RenderError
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


def test_primary_ray_through_pixel_centre_projects_back() -> None:
    world = hm.look_at((1.0, -2.0, 0.5), (4.0, 1.0, 2.0))
    v = View.make(world, 1.3, 0.8, 64, 48)
    px, py = np.array([0.5, 10.5, 63.5]), np.array([0.5, 30.5, 47.5])
    o, d = v.primary_rays(px, py)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.allclose(o, v.eye_world)
    p = o + 7.0 * d
    assert v.project(v.to_camera(p)) == pytest.approx(np.stack([px, py], -1))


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


def test_sample_offsets_single_sample_is_the_centre() -> None:
    ox, oy = sample_offsets(np.arange(5), np.zeros(5), 1)
    assert np.all(ox == 0.5) and np.all(oy == 0.5)


def test_sample_offsets_are_stratified_and_deterministic() -> None:
    ix, iy = np.arange(100) % 10, np.arange(100) // 10
    ox, oy = sample_offsets(ix, iy, 4)
    ox2, oy2 = sample_offsets(ix, iy, 4)
    assert np.array_equal(ox, ox2) and np.array_equal(oy, oy2)
    assert np.all((ox >= 0) & (ox < 1) & (oy >= 0) & (oy < 1))
    # 2 x 2 strata: sample k lies in cell (k % 2, k // 2)
    for k in range(4):
        assert np.all((ox[:, k] >= (k % 2) / 2) & (ox[:, k] < (k % 2 + 1) / 2))
        assert np.all((oy[:, k] >= (k // 2) / 2) & (oy[:, k] < (k // 2 + 1) / 2))
    # jitter differs between pixels and between seeds
    assert len(np.unique(ox[:, 0])) > 90
    assert not np.array_equal(ox, sample_offsets(ix, iy, 4, seed=1)[0])
    # a pixel's samples do not depend on which other pixels are in the batch
    sx, _ = sample_offsets(ix[37:38], iy[37:38], 4)
    assert np.array_equal(sx[0], ox[37])


def test_unusable_camera_is_a_render_error() -> None:
    flat = hm.state("cam", ir.Camera(1.0, 1.0), np.zeros((4, 4)))
    f = hm.frame([], flat)
    for render in (render_phong, render_wireframe):
        with pytest.raises(RenderError, match="camera 'cam'"):
            render(f, 8, 6)
