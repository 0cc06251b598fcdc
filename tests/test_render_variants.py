"""The fast variant of the render kernels against the reference variant (the same kernels with every
culling step and shortcut off): the same image, scene by scene."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.frame import SurfaceBlend
from fdd_engine.render import handmade as hm
from fdd_engine.render.errors import RenderError
from fdd_engine.render.image import write_image
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.render.textures import TEXTURE_NAMES
from fdd_engine.space import at
from fdd_lang import ir
from fdd_lang.span import Span

W, H = 48, 36
#: Largest difference a pixel may show and still count as agreeing.
TOL = 1e-4
#: Share of pixels allowed to differ more: the fast variant starts primary rays at the eye's stored
#: local position, whose round-off differs from the transformed one, so a ray grazing a silhouette or
#: a texture edge may fall on the other side.
EDGE_SHARE = 0.005


def colour(rgb, **kw) -> ir.SurfaceState:
    return ir.SurfaceState(0.0, 0.0, diffuse=rgb, **kw)


def tex(name: str, scale: float = 1.0, **kw) -> ir.SurfaceState:
    return ir.SurfaceState(0.0, 0.0, kind="texture", texture=name, scale=scale, **kw)


def both(frame, w: int = W, h: int = H, **opts) -> tuple[np.ndarray, np.ndarray]:
    fast = render_phong(frame, w, h, PhongOptions(variant="fast", **opts))
    ref = render_phong(frame, w, h, PhongOptions(variant="reference", **opts))
    return fast, ref


def differing_share(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.abs(a - b).max(axis=2) > TOL))


def assert_agree(a: np.ndarray, b: np.ndarray) -> None:
    assert a.shape == b.shape and a.dtype == b.dtype == np.float32
    assert np.all(np.isfinite(a))
    share = differing_share(a, b)
    assert share < EDGE_SHARE, f"{share:.2%} of pixels differ by more than {TOL}"
    assert np.abs(a - b).mean() < 1e-5


def lights() -> list:
    return [hm.state("key", ir.Light((1.0, 0.95, 0.9), 0.9), position=(-3, -4, 6)),
            hm.state("fill", ir.Light((0.5, 0.6, 1.0), 0.5), position=(4, -2, 3))]


def every_primitive(surfaces: dict[str, ir.SurfaceState | SurfaceBlend] | None = None):
    """Sphere, capped cylinder seen from above its top, bounded plane, a path tube, a scaled and
    sheared sphere: everything casts shadows on everything."""
    s = surfaces or {}
    sheared = at.compose(at.translation((-1.4, 0.6, 0.7)), np.array(
        [[0.6, 0.25, 0.0, 0.0], [0.0, 0.35, 0.0, 0.0], [0.1, 0.0, 0.5, 0.0], [0.0, 0.0, 0.0, 1.0]]))
    objs = [
        hm.state("ball", ir.Sphere(0.7), position=(0, 0, 0.9),
                 surface=s.get("ball", colour((0.8, 0.3, 0.2), specular=(0.5, 0.5, 0.5), exponent=30.0))),
        hm.state("can", ir.Cylinder(0.4, 1.1), position=(1.3, 1.0, 0.0),
                 surface=s.get("can", colour((0.2, 0.7, 0.3), specular=(0.2, 0.2, 0.2)))),
        hm.state("floor", ir.Plane(6, 5), surface=s.get("floor", colour((0.7, 0.7, 0.7)))),
        hm.state("arc", ir.BSplineCurve(((0, -2, 0.2), (1, -1.5, 1.8), (2, -0.5, 0.4), (2, 0.5, 1.4))),
                 surface=s.get("arc", colour((0.9, 0.8, 0.1)))),
        hm.state("egg", ir.Sphere(1.0), world=sheared, surface=s.get("egg", colour((0.3, 0.4, 0.9)))),
        *lights(),
    ]
    cam = hm.camera_state((-5.0, -4.0, 3.5), (0.2, 0.0, 0.5), distance=1.2, magnification=1.0)
    return hm.frame(objs, cam, ambient=(0.1, 0.1, 0.12))


@pytest.mark.parametrize("spp", [1, 4])
@pytest.mark.parametrize("falloff", ["none", "inverse-square"])
def test_every_primitive_with_shadows_agrees(spp: int, falloff: str) -> None:
    fast, ref = both(every_primitive(), spp=spp, falloff=falloff)
    assert_agree(fast, ref)
    assert ref.max() > 0.1  # the scene is lit, not a black image agreeing with a black image


def test_without_shadows_and_with_a_background_agrees() -> None:
    fast, ref = both(every_primitive(), spp=4, shadows=False, background=(0.1, 0.2, 0.3), seed=7)
    assert_agree(fast, ref)
    with_shadows = render_phong(every_primitive(), W, H, PhongOptions(spp=4, seed=7,
                                                                      background=(0.1, 0.2, 0.3)))
    assert differing_share(with_shadows, fast) > 0.02  # shadows=False did reach the kernel


@pytest.mark.parametrize("spp", [1, 4])
def test_all_procedural_textures_agree(spp: int) -> None:
    names = list(TEXTURE_NAMES)
    assert len(names) == 7
    surfaces = {"ball": tex(names[0], 2.0), "can": tex(names[4], 1.5), "floor": tex(names[1], 1.3),
                "arc": tex(names[3], 3.0), "egg": tex(names[6], 1.0)}
    fast, ref = both(every_primitive(surfaces), spp=spp)
    assert_agree(fast, ref)
    # the others on the big surfaces
    surfaces = {"ball": tex("mandelbrot", 1.0), "floor": tex("waves", 0.7), "can": tex("rainbow", 2.0),
                "egg": tex("chessboard", 3.0, specular=(0.3, 0.3, 0.3)), "arc": tex("waves")}
    fast, ref = both(every_primitive(surfaces), spp=spp)
    assert_agree(fast, ref)


def test_mandelbrot_on_a_plane_in_close_up() -> None:
    cam = hm.camera_state((0, 0, 4), (0, 0, 0), distance=2.0, magnification=1.0, up=(0, 1, 0))
    f = hm.frame([hm.state("p", ir.Plane(4, 4), surface=tex("mandelbrot", 1.0))], cam, ambient=(1, 1, 1))
    fast, ref = both(f, 64, 64, spp=4)
    assert_agree(fast, ref)
    assert np.ptp(ref) > 0.5  # set and escape colours both visible


def test_picture_textures_and_blends_agree(tmp_path) -> None:
    rng = np.random.default_rng(3)
    write_image(tmp_path / "noise.exr", rng.random((5, 7, 3)).astype(np.float32))
    write_image(tmp_path / "grey.exr", rng.random((3, 4, 1)).repeat(3, axis=2).astype(np.float32))
    pic = ir.SurfaceState(0, 0, kind="picture", picture="noise.exr", scale=2.0)
    grey = ir.SurfaceState(0, 0, kind="picture", picture=str(tmp_path / "grey.exr"))
    surfaces = {
        "floor": pic,
        "ball": SurfaceBlend(tex("yinyang"), colour((0.1, 0.1, 0.9), specular=(0.6, 0.6, 0.6)), 0.3),
        "can": SurfaceBlend(colour((0.9, 0.1, 0.1)), pic, 0.7),
        "egg": SurfaceBlend(grey, tex("rubik", 2.0), 1.5),  # weights above 1 count as 1
        "arc": SurfaceBlend(tex("waves", emission=(0.1, 0.0, 0.0)), tex("chessboard3d"), 0.5),
    }
    fast, ref = both(every_primitive(surfaces), spp=4, base_dir=tmp_path)
    assert_agree(fast, ref)


def test_emission_exponent_zero_and_specular_only_surfaces_agree() -> None:
    surfaces = {"ball": colour((0.0, 0.0, 0.0), specular=(0.9, 0.9, 0.9), exponent=0.0),
                "egg": colour((0.2, 0.2, 0.2), emission=(0.3, 0.1, 0.0), specular=(0.4, 0.4, 0.4),
                              exponent=200.0)}
    fast, ref = both(every_primitive(surfaces), spp=1)
    assert_agree(fast, ref)


def test_empty_and_unlit_frames_agree() -> None:
    cam = hm.camera_state((-5, 0, 0), (0, 0, 0))
    empty = hm.frame([], cam)
    fast, ref = both(empty, background=(0.2, 0.3, 0.4))
    assert np.array_equal(fast, ref)
    unlit = hm.frame([hm.state("s", ir.Sphere(1.0), surface=colour((0.5, 0.2, 0.1))),
                      hm.state("gone", ir.Sphere(3.0), exists=False)], cam, ambient=(0.5, 0.5, 0.5))
    fast, ref = both(unlit, spp=4)
    assert_agree(fast, ref)


def test_agreement_can_fail() -> None:
    """The comparison is sharp: a camera moved by a hair, or another sampling seed, breaks it."""
    f = every_primitive()
    ref = render_phong(f, W, H, PhongOptions(spp=4, variant="reference"))
    cam = f.camera
    moved = np.array(cam.world, copy=True)
    moved[:3, 3] += moved[:3, 1] * 0.02  # 2 cm sideways
    shifted = hm.frame(f.objects, hm.state("camera", cam.obj.geometry, moved), f.ambient)
    fast_shifted = render_phong(shifted, W, H, PhongOptions(spp=4))
    assert differing_share(fast_shifted, ref) > 10 * EDGE_SHARE
    reseeded = render_phong(f, W, H, PhongOptions(spp=4, seed=1))
    assert differing_share(reseeded, ref) > 10 * EDGE_SHARE


@pytest.mark.parametrize("variant", ["fast", "reference"])
def test_one_thread_renders_the_same_bytes_as_several(variant: str) -> None:
    """A film worker renders on its own thread alone; its image must be the threaded render's
    exactly, or a film's frames would depend on which process rendered them."""
    from fdd_engine.render.threads import render_threads

    f = every_primitive({"floor": tex("chessboard", 2.0), "ball": tex("yinyang"), "can": tex("rubik", 2.0)})
    opts = PhongOptions(spp=4, variant=variant)
    with render_threads(4):
        threaded = render_phong(f, W, H, opts)
    with render_threads(1):
        serial = render_phong(f, W, H, opts)
    assert np.array_equal(serial, threaded)
    assert serial.max() > 0.1


def test_unknown_variant_is_a_render_error() -> None:
    with pytest.raises(RenderError, match="unknown Phong variant 'numpy'"):
        render_phong(every_primitive(), 8, 6, PhongOptions(variant="numpy"))


@pytest.mark.parametrize("variant", ["fast", "reference"])
def test_a_bad_surface_is_an_error_even_where_no_ray_sees_it(variant: str) -> None:
    """No fallback: the frame is refused, with the surface's position, whichever object carries it."""
    span = Span.of("scene.fdd", 4, 2, 4, 20)
    bad = ir.SurfaceState(0, 0, kind="texture", texture="marble", span=span)
    with pytest.raises(RenderError, match=r"scene.fdd:5:3: unknown texture 'marble'"):
        render_phong(every_primitive({"floor": bad}), 8, 6, PhongOptions(variant=variant))
    hidden = every_primitive()
    hidden = hm.frame([*hidden.objects, hm.state("far", ir.Sphere(0.1), position=(50, 50, -50), surface=bad)],
                      hidden.camera, hidden.ambient)
    with pytest.raises(RenderError, match=r"scene.fdd:5:3: unknown texture 'marble'"):
        render_phong(hidden, 8, 6, PhongOptions(variant=variant))


def test_non_finite_input_and_unknown_falloff_are_render_errors() -> None:
    f = every_primitive()
    nan_world = np.array(f.objects[0].world, copy=True)
    nan_world[0, 3] = np.nan
    bad = hm.frame([hm.state("ball", ir.Sphere(0.7), nan_world), *f.objects[1:]], f.camera, f.ambient)
    with pytest.raises(RenderError, match="object 'ball'"):
        render_phong(bad, 8, 6)
    with pytest.raises(RenderError, match="unknown light falloff 'linear'"):
        render_phong(f, 8, 6, PhongOptions(falloff="linear"))
