"""The Phong ray tracer: what the image must show, analytically; every test runs on both variants
of the kernels (fast and reference)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fdd_engine.frame import FrameState, SurfaceBlend
from fdd_engine.render import handmade as hm
from fdd_engine.render import phong
from fdd_engine.render.camera import View
from fdd_engine.render.errors import RenderError
from fdd_engine.render.image import read_image, write_image
from fdd_engine.render.phong import BACKGROUND, PhongOptions
from fdd_engine.render.textures import DARK, LIGHT
from fdd_lang import ir
from fdd_lang.span import Span

W, H = 64, 48
_variant = ["fast"]


@pytest.fixture(autouse=True, params=phong.VARIANTS)
def variant(request: pytest.FixtureRequest) -> str:
    _variant[0] = request.param
    return request.param


def render_phong(frame: FrameState, w: int, h: int, options: PhongOptions | None = None) -> np.ndarray:
    opts = dataclasses.replace(options or PhongOptions(), variant=_variant[0])
    return phong.render_phong(frame, w, h, opts)


def colour(rgb, **kw) -> ir.SurfaceState:
    return ir.SurfaceState(0.0, 0.0, diffuse=rgb, **kw)


def pixel_of(frame, world_point) -> tuple[int, int]:
    view = View.from_state(frame.camera, W, H)
    px = view.project(view.to_camera(np.asarray([world_point], float)))[0]
    return int(px[0]), int(px[1])  # (col, row) of the pixel containing the projection


def top_camera():
    return hm.camera_state((0, 0, 10), (0, 0, 0), distance=2.0, magnification=1.0, up=(0, 1, 0))


def test_object_appears_where_the_camera_sees_it(tmp_path) -> None:
    cam = hm.camera_state((-6, -1, 2), (0, 0, 0), distance=1.5)
    sphere = hm.state("s", ir.Sphere(0.6), position=(0.5, 0.8, 0.2), surface=colour((0.9, 0.1, 0.1)))
    light = hm.state("l", ir.Light((1, 1, 1), 1.0), position=(-5, -2, 6))
    f = hm.frame([sphere, light], cam, ambient=(0.1, 0.1, 0.1))
    write_image(tmp_path / "a.png", render_phong(f, W, H))
    img = read_image(tmp_path / "a.png")
    c, r = pixel_of(f, (0.5, 0.8, 0.2))
    assert img[r, c, 0] > 0.3 and img[r, c, 0] > 3 * img[r, c, 1]
    assert img[0, 0] == pytest.approx(BACKGROUND, abs=1e-3)
    assert img[r, W - 1] == pytest.approx(BACKGROUND, abs=1e-3) or c > W - 8


def test_phong_terms_at_a_known_point() -> None:
    kd, ks, amb, li = np.array([0.5, 0.3, 0.2]), np.array([0.2, 0.2, 0.2]), 0.1, 0.7
    plane = hm.state("p", ir.Plane(4, 4), surface=colour(tuple(kd), specular=tuple(ks), exponent=10.0))
    light = hm.state("l", ir.Light((1, 1, 1), li), position=(0, 0, 5))
    f = hm.frame([plane, light], top_camera(), ambient=(amb, amb, amb))
    img = render_phong(f, W + 1, H + 1)  # odd size: a pixel centre on the optical axis
    centre = img[H // 2, W // 2]
    # N = L = V = R = +z at the centre: kd·A + kd·Li + ks·Li
    assert centre == pytest.approx(kd * amb + kd * li + ks * li, abs=1e-3)


def test_shadow_of_a_sphere_on_a_plane() -> None:
    plane = hm.state("p", ir.Plane(8, 8), surface=colour((0.8, 0.8, 0.8)))
    sphere = hm.state("s", ir.Sphere(0.5), position=(0, 0, 1), surface=colour((0.2, 0.2, 0.9)))
    light = hm.state("l", ir.Light((1, 1, 1), 1.0), position=(2, 0, 5))
    cam = hm.camera_state((0, -7, 3), (0, 0, 0.3), distance=1.5)
    f = hm.frame([plane, sphere, light], cam, ambient=(0.05, 0.05, 0.05))
    img = render_phong(f, W, H)
    shadow_at = (-0.5, 0.0, 0.0)  # light -> sphere centre continued to z = 0
    lit_at = (1.5, 0.0, 0.0)
    cs, rs = pixel_of(f, shadow_at)
    cl, rl = pixel_of(f, lit_at)
    assert img[rs, cs].mean() < 0.3 * img[rl, cl].mean()
    unshadowed = render_phong(f, W, H, PhongOptions(shadows=False))
    assert unshadowed[rs, cs].mean() > 0.5 * unshadowed[rl, cl].mean()


def test_chessboard_texture_alternates_on_the_plane() -> None:
    board = ir.SurfaceState(0, 0, kind="texture", texture="chessboard")
    f = hm.frame([hm.state("p", ir.Plane(2, 2), surface=board)], top_camera(), ambient=(1, 1, 1))
    img = render_phong(f, W, H)
    # squares are 2/8 = 0.25 m; sample the centres of a row of squares
    values = []
    for k in range(8):
        c, r = pixel_of(f, (-0.875 + 0.25 * k, 0.125, 0.0))
        values.append(img[r, c, 0])
    expected = [LIGHT[0] if (k + 4) % 2 == 0 else DARK[0] for k in range(8)]
    assert values == pytest.approx(expected, abs=1e-6)


def test_blend_half_way_between_two_surface_states() -> None:
    a, b = colour((0.8, 0.0, 0.0)), colour((0.0, 0.0, 0.8))
    def render(w: float, sa=a, sb=b):
        plane = hm.state("p", ir.Plane(4, 4), surface=SurfaceBlend(sa, sb, w))
        return render_phong(hm.frame([plane], top_camera(), ambient=(1, 1, 1)), W, H)[H // 2, W // 2]
    assert render(0.5) == pytest.approx([0.4, 0.0, 0.4])
    assert render(0.0) == pytest.approx([0.8, 0.0, 0.0])
    assert render(1.0) == pytest.approx([0.0, 0.0, 0.8])
    # a texture blended with a colour: the mean at each hit point
    tex = ir.SurfaceState(0, 0, kind="texture", texture="chessboard")
    plain = render(0.0, tex, b)
    assert render(0.5, tex, b) == pytest.approx(0.5 * plain + 0.5 * np.array([0.0, 0.0, 0.8]))


def test_emission_and_background() -> None:
    glow = colour((0.0, 0.0, 0.0), emission=(0.2, 0.6, 0.3))
    f = hm.frame([hm.state("s", ir.Sphere(1.0), surface=glow)],
                 hm.camera_state((-5, 0, 0), (0, 0, 0)), ambient=(0, 0, 0))
    img = render_phong(f, W, H, PhongOptions(background=(0.1, 0.2, 0.3)))
    assert img[H // 2, W // 2] == pytest.approx([0.2, 0.6, 0.3])
    assert img[0, 0] == pytest.approx([0.1, 0.2, 0.3])


def test_inverse_square_falloff() -> None:
    plane = hm.state("p", ir.Plane(4, 4), surface=colour((0.5, 0.5, 0.5)))
    light = hm.state("l", ir.Light((1, 1, 1), 1.0), position=(0, 0, 2))
    f = hm.frame([plane, light], top_camera(), ambient=(0, 0, 0))
    none = render_phong(f, W + 1, H + 1)[H // 2, W // 2]
    inv = render_phong(f, W + 1, H + 1, PhongOptions(falloff="inverse-square"))[H // 2, W // 2]
    assert inv == pytest.approx(none / 4.0, rel=1e-3)


def test_objects_that_do_not_exist_are_not_drawn() -> None:
    s = hm.state("s", ir.Sphere(1.0), surface=colour((1, 1, 1)), exists=False)
    f = hm.frame([s], hm.camera_state((-5, 0, 0), (0, 0, 0)), ambient=(1, 1, 1))
    assert np.all(render_phong(f, W, H) == 0.0)


def _scene():
    cam = hm.camera_state((-5, -2, 2), (0, 0, 0.5), distance=1.0)
    objs = [hm.state("p", ir.Plane(6, 6), surface=ir.SurfaceState(0, 0, kind="texture", texture="rubik")),
            hm.state("s", ir.Sphere(0.7), position=(0, 0, 0.9),
                     surface=colour((0.7, 0.6, 0.2), specular=(0.4,) * 3)),
            hm.state("c", ir.Cylinder(0.3, 1.2), position=(1, 1.2, 0)),
            hm.state("l", ir.Light((1, 1, 1), 0.8), position=(-2, -3, 5))]
    return hm.frame(objs, cam)


def test_supersampling_is_deterministic_and_antialiases() -> None:
    f = _scene()
    a = render_phong(f, W, H, PhongOptions(spp=4))
    b = render_phong(f, W, H, PhongOptions(spp=4))
    assert np.array_equal(a, b)
    one = render_phong(f, W, H, PhongOptions(spp=1))
    assert not np.array_equal(a, one)
    assert np.abs(a - one).mean() < 0.05  # same picture, smoother edges


def test_bad_texture_is_a_render_error_with_position() -> None:
    span = Span.of("scene.fdd", 4, 2, 4, 20)
    bad = ir.SurfaceState(0, 0, kind="texture", texture="marble", span=span)
    f = hm.frame([hm.state("p", ir.Plane(), surface=bad)], top_camera())
    with pytest.raises(RenderError, match=r"scene.fdd:5:3: unknown texture 'marble'"):
        render_phong(f, 8, 6)


def test_missing_picture_is_a_render_error(tmp_path) -> None:
    pic = ir.SurfaceState(0, 0, kind="picture", picture="nothere.png")
    f = hm.frame([hm.state("p", ir.Plane(), surface=pic)], top_camera())
    with pytest.raises(RenderError, match="nothere.png"):
        render_phong(f, 8, 6, PhongOptions(base_dir=tmp_path))


def test_picture_texture_on_a_plane(tmp_path) -> None:
    img = np.zeros((2, 4, 3), np.float32)
    img[:, :2] = [1, 0, 0]  # left half red
    img[:, 2:] = [0, 1, 0]  # right half green
    write_image(tmp_path / "pic.exr", img)
    pic = ir.SurfaceState(0, 0, kind="picture", picture="pic.exr")
    f = hm.frame([hm.state("p", ir.Plane(2, 2), surface=pic)], top_camera(), ambient=(1, 1, 1))
    out = render_phong(f, W, H, PhongOptions(base_dir=tmp_path))
    cl, rl = pixel_of(f, (-0.5, 0, 0))  # u = 1/4: between the two red texels
    cr, rr = pixel_of(f, (0.5, 0, 0))
    assert out[rl, cl] == pytest.approx([1, 0, 0], abs=1e-6)
    assert out[rr, cr] == pytest.approx([0, 1, 0], abs=1e-6)


def test_path_is_rendered_as_a_tube() -> None:
    curve = ir.HermiteCurve(((-1, 0, 0), (1, 0, 0)), ((2, 0, 0), (2, 0, 0)))
    tube = hm.state("h", curve, surface=colour((0.2, 0.9, 0.3)))
    cam = hm.camera_state((0, 0, 3), (0, 0, 0), distance=2.0, magnification=4.0, up=(0, 1, 0))
    f = hm.frame([tube], cam, ambient=(1, 1, 1))
    img = render_phong(f, W + 1, H + 1)
    assert img[H // 2, W // 2] == pytest.approx([0.2, 0.9, 0.3])
    assert img[H // 2 - 6, W // 2] == pytest.approx([0, 0, 0])  # a thin tube: off the curve is empty
