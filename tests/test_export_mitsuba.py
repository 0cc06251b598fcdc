"""Mitsuba export: every export loads (dict and XML) and renders with the real Mitsuba, without a
warning, and the images show what our camera model says they must (position, orientation, FOV,
caps, textures, blends)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.export import mitsuba as mx
from fdd_engine.export.mitsuba_nodes import rgb as mx_rgb
from fdd_engine.frame import FrameState, ObjectState, SurfaceBlend
from fdd_engine.render import image, phong, textures
from fdd_lang import ir

W, H, SPP = 32, 24, 4
GREY = ir.SurfaceState(0, 0, diffuse=(0.8, 0.8, 0.8))
BLACK = ir.SurfaceState(0, 0, diffuse=(0.0, 0.0, 0.0))


def at(x: float = 0.0, y: float = 0.0, z: float = 0.0, basis: np.ndarray | None = None) -> np.ndarray:
    m = np.eye(4)
    if basis is not None:
        m[:3, :3] = basis
    m[:3, 3] = (x, y, z)
    return m


def state(name: str, geom: object, world: np.ndarray, surface: ir.SurfaceState | SurfaceBlend = GREY,
          exists: bool = True) -> ObjectState:
    blend = surface if isinstance(surface, SurfaceBlend) else SurfaceBlend(surface)
    return ObjectState(ir.Object(name, geom), world, exists, blend)  # type: ignore[arg-type]


def camera(world: np.ndarray | None = None, d: float = 4.0, m: float = 1.0) -> ObjectState:
    """Default: camera CS = world, so it looks along +x from (-d, 0, 0) with +z up."""
    return state("cam", ir.Camera(distance=d, magnification=m), at() if world is None else world)


def frame(*objects: ObjectState, cam: ObjectState | None = None, w: int = W, h: int = H, spp: int = SPP,
          ambient: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> FrameState:
    c = cam or camera()
    return FrameState(0.0, (*objects, c), c, ambient, ir.Settings(width=w, height=h, spp=spp))


def render_both(mi, fr: FrameState, tmp_path: Path, **kw) -> tuple[np.ndarray, np.ndarray]:
    """Render the dict and the XML export; fail on any Mitsuba warning."""
    with mx.capture_log() as log:
        d = mx.frame_to_dict(fr, resources_dir=str(tmp_path / "dict_res"), **kw)
        img_dict = mx.render_dict(d, "scalar_rgb")
        xml = tmp_path / "scene.xml"
        mx.write_xml(fr, xml, **kw)
        img_xml = mx.render_file(str(xml), "scalar_rgb")
    assert log == [], f"Mitsuba logged warnings: {log}"
    assert img_dict.shape == (fr.settings.height, fr.settings.width, 3)
    assert np.all(np.isfinite(img_dict))
    return img_dict, img_xml


def lum(img: np.ndarray) -> np.ndarray:
    return img.mean(axis=-1)


# --------------------------------------------------------------------------- scenes


def test_sphere_plane_light_camera(mi, tmp_path: Path) -> None:
    """The camera sees the sphere centred: the centre pixel is lit, the sky corners are black."""
    fr = frame(state("ball", ir.Sphere(0.5), at(0, 0, 0)),
               state("floor", ir.Plane(6, 6), at(0, 0, -0.5)),
               state("lamp", ir.Light(intensity=20.0), at(-2, 0, 2)),
               cam=camera(at(0, 0, 0.3)))
    img, img_xml = render_both(mi, fr, tmp_path)
    np.testing.assert_allclose(img, img_xml, atol=1e-6)  # same tree, same seed: same image
    centre = lum(img)[H // 2 - 1:H // 2 + 1, W // 2 - 1:W // 2 + 1].mean()
    corners = lum(img)[0, 0] + lum(img)[0, -1]
    assert centre > 0.05
    assert corners == 0.0
    assert lum(img)[-1, W // 2] > 0.0  # the floor below the ball is lit


def test_left_right_orientation(mi, tmp_path: Path) -> None:
    """An object at camera +y appears on the image's LEFT, at -y on the right (rotated camera too)."""
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # camera looks along world +y
    cases = ((at(), np.array([0.0, 1.0, 0.0])), (at(basis=rot), np.array([-1.0, 0.0, 0.0])))
    for cam_world, left_dir in cases:
        for side in (1.0, -1.0):
            p = 1.2 * side * left_dir
            emissive = ir.SurfaceState(0, 0, diffuse=(0, 0, 0), emission=(1, 1, 1))
            fr = frame(state("ball", ir.Sphere(0.4), at(*p), emissive), cam=camera(cam_world))
            img, _ = render_both(mi, fr, tmp_path)
            left, right = lum(img)[:, : W // 2].sum(), lum(img)[:, W // 2:].sum()
            if side > 0:
                assert left > 0 and right == 0, (cam_world, side, left, right)
            else:
                assert right > 0 and left == 0, (cam_world, side, left, right)


FOV_W, FOV_H = 160, 120


def _band(mi, axis: str, fraction: float, m: float = 1.0, d: float = 3.0) -> float:
    """Rows (axis 'z') or columns (axis 'y') covered by an emissive band in the view plane from
    `fraction` of the window's half extent to well beyond its edge (top edge / left edge)."""
    w, h = FOV_W, FOV_H
    half = (1.0 / m) if axis == "z" else (w / h) / m
    lo, hi = fraction * half, 3.0 * half
    # plane facing the eye (-x): its x axis along the band's axis, its y the other screen axis
    if axis == "z":
        basis = np.column_stack([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])
        world = at(0, 0, 0.5 * (lo + hi), basis)
    else:
        basis = np.column_stack([[0, 1.0, 0], [0, 0, -1.0], [-1.0, 0, 0]])
        world = at(0, 0.5 * (lo + hi), 0, basis)
    band = ir.Plane(width=hi - lo, depth=20.0)
    emissive = ir.SurfaceState(0, 0, diffuse=(0, 0, 0), emission=(1, 1, 1))
    fr = frame(state("band", band, world, emissive), cam=camera(d=d, m=m), w=w, h=h, spp=16)
    with mx.capture_log() as log:
        img = mx.render_dict(mx.frame_to_dict(fr), "scalar_rgb")
    assert log == []
    g = lum(img)
    if axis == "z":
        assert g[-1].sum() == 0.0  # nothing at the bottom
        return float(g[:, w // 2 - 4:w // 2 + 4].sum(axis=0).mean())  # lit rows, with partial coverage
    assert g[:, -1].sum() == 0.0  # nothing on the right
    return float(g[h // 2 - 4:h // 2 + 4, :].sum(axis=1).mean())


@pytest.mark.parametrize("m,d", [(1.0, 3.0), (2.5, 1.5)])
@pytest.mark.slow
def test_fov_matches_window(mi, m: float, d: float) -> None:
    """A band from half the window's extent to past its edge covers a quarter of the image, and one
    starting 2 pixels inside the window's top edge covers the top 2 rows, each within half a pixel
    (a 4% error in the field of view moves the first edge by more than a pixel)."""
    h, w = FOV_H, FOV_W
    assert abs(_band(mi, "z", 0.5, m, d) - h / 4) <= 0.5
    assert abs(_band(mi, "y", 0.5, m, d) - w / 4) <= 0.5
    assert abs(_band(mi, "z", 1.0 - 4.0 / h, m, d) - 2.0) <= 0.5  # an object at the window's top edge
    assert abs(_band(mi, "y", 1.0 - 4.0 / w, m, d) - 2.0) <= 0.5  # ... and at its left edge


@pytest.mark.slow
def test_capped_cylinder(mi, tmp_path: Path) -> None:
    """Both caps exist and face outward: an emissive cylinder seen along its axis, from above and from
    below, shows its cap (Mitsuba's area emitters are one-sided, the open tube would look black)."""
    emissive = ir.SurfaceState(0, 0, diffuse=(0, 0, 0), emission=(1, 1, 1))
    down = np.column_stack([[0, 0, -1.0], [0, 1.0, 0], [1.0, 0, 0]])  # looks along -z, up = +x
    up = np.column_stack([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]])  # looks along +z
    for cam_world in (at(0, 0, 3.0, down), at(0, 0, -2.0, up)):
        fr = frame(state("can", ir.Cylinder(0.5, 1.0), at(), emissive), cam=camera(cam_world, d=2.0))
        img, _ = render_both(mi, fr, tmp_path)
        assert lum(img)[H // 2, W // 2] == pytest.approx(1.0, abs=1e-5)
    # and from the side, the tube itself is drawn
    fr = frame(state("can", ir.Cylinder(0.5, 1.0), at(0, 0, -0.5), emissive), cam=camera(d=4.0))
    img, _ = render_both(mi, fr, tmp_path)
    assert lum(img)[H // 2, W // 2] == pytest.approx(1.0, abs=1e-5)


def test_path_as_curve(mi, tmp_path: Path) -> None:
    """A path becomes a thin linearcurve through world points; its control-point file sits beside the
    XML; the tube is seen where the camera projects the curve."""
    curve = ir.HermiteCurve(points=((0, -0.5, 0), (0, 0.5, 0)), tangents=((0, 1, 0), (0, 1, 0)))
    white = ir.SurfaceState(0, 0, diffuse=(1, 1, 1))
    fr = frame(state("track", curve, at(0.5, 0, 0), white),
               state("lamp", ir.Light(intensity=5.0), at(-1, 0, 0)),
               cam=camera(d=1.0, m=4.0))
    img, img_xml = render_both(mi, fr, tmp_path)
    np.testing.assert_allclose(img, img_xml, atol=1e-6)
    files = list((tmp_path / "scene_files").glob("track-curve-*.txt"))
    assert len(files) == 1
    pts = np.loadtxt(files[0])
    assert pts.shape[1] == 4 and np.allclose(pts[:, 0], 0.5) and np.allclose(pts[:, 3], pts[0, 3])
    g = lum(img)
    assert g[H // 2 - 1:H // 2 + 1, W // 2].max() > 0.0  # on the curve
    assert g[0].sum() == 0.0 and g[-1].sum() == 0.0  # well above / below it: nothing


def _sphere_hit_uv(cam_d: float, m: float, px: float, py: float, w: int, h: int, centre: np.ndarray,
                   r: float) -> tuple[np.ndarray, np.ndarray]:
    """Our camera model's ray through pixel (px, py) (camera CS = world) against a sphere: (uv, local)."""
    s = m * h / 2.0
    y, z = (w / 2.0 - px) / s, (h / 2.0 - py) / s
    o = np.array([-cam_d, 0.0, 0.0])
    dvec = np.array([cam_d, y, z])
    dvec /= np.linalg.norm(dvec)
    oc = o - centre
    b = oc @ dvec
    t = -b - math.sqrt(b * b - (oc @ oc - r * r))
    p = o + t * dvec - centre
    phi = math.atan2(p[1], p[0]) % (2 * math.pi)
    theta = math.asin(p[2] / r)
    return np.array([[phi / (2 * math.pi), (theta + math.pi / 2) / math.pi]]), p[None, :]


@pytest.mark.slow
def test_textured_sphere(mi, tmp_path: Path) -> None:
    """A texture is baked in Mitsuba's sphere (u, v) from the in-engine texture: under a white
    constant environment (ambient) each pixel shows kd, equal to our texture at the hit point."""
    tex = ir.SurfaceState(0, 0, kind="texture", texture="chessboard", scale=0.5)
    r, centre = 1.0, np.array([0.0, 0.0, 0.0])
    fr = frame(state("globe", ir.Sphere(r), at(*centre), tex), cam=camera(d=4.0, m=1.2), w=48, h=36, spp=64,
               ambient=(1.0, 1.0, 1.0))
    img, img_xml = render_both(mi, fr, tmp_path, ambient=True)
    np.testing.assert_allclose(img, img_xml, atol=1e-6)
    assert list((tmp_path / "scene_files").glob("globe-a-kd-*.pfm"))
    checked = 0
    for py in range(8, 28, 3):
        for px in range(14, 34, 3):
            uv, local = _sphere_hit_uv(4.0, 1.2, px + 0.5, py + 0.5, 48, 36, centre, r)
            uv2, _ = _sphere_hit_uv(4.0, 1.2, px + 0.1, py + 0.1, 48, 36, centre, r)
            uv3, _ = _sphere_hit_uv(4.0, 1.2, px + 0.9, py + 0.9, 48, 36, centre, r)
            cols = [textures.evaluate_texture("chessboard", q, local, 0.5) for q in (uv, uv2, uv3)]
            if not all(np.allclose(c, cols[0]) for c in cols):
                continue  # a pixel on a square's border
            np.testing.assert_allclose(img[py, px], cols[0][0], atol=0.12)
            checked += 1
    assert checked >= 20


@pytest.mark.slow
def test_blend_is_exact_weighting(mi, tmp_path: Path) -> None:
    """SurfaceBlend(a, b, w) -> blendbsdf: colour (1-w)·a + w·b (w weights b), emission blended too."""
    red = ir.SurfaceState(0, 0, diffuse=(1.0, 0.0, 0.0))
    blue = ir.SurfaceState(0, 0, diffuse=(0.0, 0.0, 1.0), emission=(0.0, 0.4, 0.0))
    fr = frame(state("ball", ir.Sphere(1.0), at(), SurfaceBlend(red, blue, 0.25)), cam=camera(d=4.0, m=1.5),
               spp=64, ambient=(1.0, 1.0, 1.0))
    img, img_xml = render_both(mi, fr, tmp_path, ambient=True)
    np.testing.assert_allclose(img, img_xml, atol=1e-6)
    centre = img[H // 2 - 2:H // 2 + 2, W // 2 - 2:W // 2 + 2].reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(centre, [0.75, 0.25 * 0.4, 0.25], atol=0.04)


@pytest.mark.slow
def test_specular_export_loads(mi, tmp_path: Path) -> None:
    """A Phong specular surface exports as diffuse + Fresnel-free Beckmann lobe and renders brighter
    than the same surface without specular."""
    shiny = ir.SurfaceState(0, 0, diffuse=(0.5, 0.5, 0.5), specular=(0.4, 0.4, 0.4), exponent=30.0)
    matte = ir.SurfaceState(0, 0, diffuse=(0.5, 0.5, 0.5))
    imgs = []
    for surf in (shiny, matte):
        fr = frame(state("ball", ir.Sphere(0.8), at(), surf),
                   state("lamp", ir.Light(intensity=10.0), at(-3, 0, 0)),
                   spp=16)
        imgs.append(render_both(mi, fr, tmp_path)[0])
    assert lum(imgs[0])[H // 2, W // 2] > 1.5 * lum(imgs[1])[H // 2, W // 2]


@pytest.mark.slow
def test_non_similar_sphere_becomes_mesh(mi, tmp_path: Path) -> None:
    """A sphere under a non-uniform scale is exported as a PLY mesh: its silhouette is the ellipsoid."""
    emissive = ir.SurfaceState(0, 0, diffuse=(0, 0, 0), emission=(1, 1, 1))
    world = at(basis=np.diag([1.0, 0.5, 1.5]))  # half as wide (camera y), 1.5x as tall (camera z)
    fr = frame(state("egg", ir.Sphere(0.5), world, emissive), cam=camera(d=4.0, m=1.0), w=40, h=40, spp=16)
    img, _ = render_both(mi, fr, tmp_path)
    assert list((tmp_path / "scene_files").glob("egg-sphere-*.ply"))
    g = lum(img)
    scale, dist = 1.0 * 40 / 2, 4.0
    # the silhouette of an ellipsoid seen from distance d: half extents ≈ a·d/sqrt(d²-... ) ~ a·s
    tall, wide = g[:, 20].sum(), g[20, :].sum()
    exp_tall = 2 * 0.75 * scale * dist / math.sqrt(dist**2 - 0.5**2)
    exp_wide = 2 * 0.25 * scale * dist / math.sqrt(dist**2 - 0.5**2)
    assert abs(tall - exp_tall) <= 1.5 and abs(wide - exp_wide) <= 1.5


def test_invisible_objects_and_keys_are_skipped(mi) -> None:
    fr = frame(state("gone", ir.Sphere(1.0), at(), exists=False), state("k", ir.Key(), at()),
               state("lamp", ir.Light(color=(1, 0.5, 0.25), intensity=4.0), at(1, 2, 3)))
    tree = mx.build_scene(fr).scene
    assert "gone" not in tree and "k" not in tree and "cam" not in tree
    assert tree["lamp"]["type"] == "point"
    assert tree["lamp"]["intensity"].value == (4.0, 2.0, 1.0)
    assert tree["lamp"]["position"].value == (1.0, 2.0, 3.0)


# --------------------------------------------------------------------------- XML file


@pytest.mark.slow
def test_xml_is_deterministic_and_relative(tmp_path: Path) -> None:
    tex = ir.SurfaceState(0, 0, kind="texture", texture="rubik")
    fr = frame(state("cube", ir.Plane(1, 1), at(), tex), state("lamp", ir.Light(), at(-1, 0, 1)))
    a, b = tmp_path / "a.xml", tmp_path / "b" / "a.xml"
    mx.write_xml(fr, a, size=(64, 48), spp=8)
    mx.write_xml(fr, b, size=(64, 48), spp=8)
    text = a.read_text()
    assert text == b.read_text()  # relative resource names: the pair can move together
    assert '<scene version="3.0.0">' in text and 'value="a_files/cube-a-kd-' in text
    assert '<integer name="width" value="64"/>' in text and '<integer name="sample_count" value="8"/>' in text
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".")]  # no temporary files left
    # re-exporting a changed frame to the same path leaves only the files the new XML names
    other = frame(state("cube", ir.Plane(1, 1), at(), ir.SurfaceState(0, 0, kind="texture", texture="waves")))
    (tmp_path / "a_files" / "notes.txt").write_text("mine")
    mx.write_xml(other, a)
    names = sorted(os.listdir(tmp_path / "a_files"))
    assert names[-1] == "notes.txt" and len(names) == 2 and names[0] in a.read_text()


def test_capture_log_sees_warnings(mi) -> None:
    """The warning check in these tests can fail: a Mitsuba warning is captured."""
    with mx.capture_log() as log:
        mi.Log(mi.LogLevel.Warn, "deliberate warning")
    assert any("deliberate warning" in text for _, text in log)


def _assert_matches_engine(mi, fr: FrameState, tmp_path: Path, base_dir: Path | None = None) -> None:
    """Mitsuba (white constant sky, `ambient=True`) against the in-engine Phong image (ambient 1, no
    lights): both show kd, so away from silhouettes they agree up to noise and texture borders."""
    w, h = fr.settings.width, fr.settings.height
    img, _ = render_both(mi, fr, tmp_path, ambient=True, base_dir=base_dir)
    opts = phong.PhongOptions(spp=16, shadows=False, base_dir=base_dir)
    ref = phong.render_phong(fr, w, h, opts)
    covered = lum(ref) > 0
    inner = covered.copy()  # away from the silhouette, where Mitsuba's sky and our black differ
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inner &= np.roll(np.roll(covered, dy, 0), dx, 1)
    assert inner.sum() > 200
    err = np.abs(img - ref)[inner].max(axis=-1)
    assert np.median(err) < 0.04
    assert np.percentile(err, 95) < 0.15 and np.percentile(err, 99.5) < 0.3  # texture borders, noise


_ABOVE = at(-0.3, 0, 0.9, np.column_stack([[0.8, 0, -0.6], [0, 1.0, 0], [0.6, 0, 0.8]]))
_BELOW = at(-0.3, 0, -0.9, np.column_stack([[0.8, 0, 0.6], [0, 1.0, 0], [-0.6, 0, 0.8]]))
_FACING = np.column_stack([[0, 1.0, 0], [0, 0, 1.0], [1.0, 0, 0]])
_POLE_AWAY = np.column_stack([[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]])  # the sphere's poles left and right


@pytest.mark.parametrize("texture,name,geom,world,cam_world", [
    ("rubik", "can", ir.Cylinder(0.6, 0.8), at(0, 0, -0.4), _ABOVE),  # side and top cap
    ("rubik", "can", ir.Cylinder(0.6, 0.8), at(0, 0, 0.4), _BELOW),  # bottom cap
    ("rubik", "board", ir.Plane(1.6, 1.2), at(0, 0, 0, _FACING), at()),
    ("rubik", "globe", ir.Sphere(0.7), at(0, 0, 0, _POLE_AWAY), at()),
    # 3D textures read object-CS points (not on a cell face: z = 0 of a plane or a bottom cap is one)
    ("chessboard3d", "globe", ir.Sphere(0.7), at(0, 0, 0, _POLE_AWAY), at()),
    ("chessboard3d", "can", ir.Cylinder(0.6, 0.8), at(0, 0, -0.4), _ABOVE),
    # non-similar transforms: tessellated PLY meshes carrying the same (u, v)
    ("rubik", "egg", ir.Sphere(0.7), at(0, 0, 0, _POLE_AWAY @ np.diag([1.3, 0.8, 1.0])), at()),
    ("rubik", "can", ir.Cylinder(0.6, 0.8), at(0, 0, -0.4, np.array([[1, 0.3, 0], [0, 0.8, 0], [0, 0, 1.0]])),
     _ABOVE),
])
@pytest.mark.slow
def test_baked_textures_match_in_engine(mi, tmp_path: Path, texture: str, name: str, geom: object,
                                        world: np.ndarray, cam_world: np.ndarray) -> None:
    """Every primitive part's bake follows the in-engine (u, v): with ambient 1 and no light, the
    in-engine image is kd and Mitsuba's (a lone convex object under a white sky) is kd too."""
    scale = 2.0 if texture == "chessboard3d" else 1.0
    tex = ir.SurfaceState(0, 0, kind="texture", texture=texture, scale=scale)
    fr = frame(state(name, geom, world, tex), cam=camera(cam_world, d=3.0, m=1.1), w=64, h=48, spp=128,
               ambient=(1.0, 1.0, 1.0))
    _assert_matches_engine(mi, fr, tmp_path)


@pytest.mark.slow
def test_picture_surface_is_baked(mi, tmp_path: Path) -> None:
    """A picture state reads its file relative to base_dir (the scene's folder) and is baked like a
    texture; an asymmetric picture catches any flip."""
    yy, xx = np.mgrid[0:32, 0:48]
    pic = np.stack([xx / 47.0, yy / 31.0, ((xx // 8 + yy // 8) % 2) * 0.8], axis=-1)
    image.write_image(tmp_path / "pic.exr", pic.astype(np.float32))
    surf = ir.SurfaceState(0, 0, kind="picture", picture="pic.exr")
    fr = frame(state("board", ir.Plane(1.6, 1.2), at(0, 0, 0, _FACING), surf), cam=camera(d=3.0, m=1.1),
               w=64, h=48, spp=128, ambient=(1.0, 1.0, 1.0))
    _assert_matches_engine(mi, fr, tmp_path, base_dir=tmp_path)
    export = mx.build_scene(fr, ambient=True, base_dir=tmp_path, resources_dir=str(tmp_path / "r"))
    assert export.notes == []
    with pytest.raises(mx.ExportError, match="object 'board': picture 'pic.exr' cannot be read"):
        mx.build_scene(fr, base_dir=tmp_path / "elsewhere", resources_dir=str(tmp_path / "r"))
    bad = frame(state("board", ir.Plane(), at(), ir.SurfaceState(0, 0, kind="texture", texture="plaid")))
    with pytest.raises(mx.ExportError, match="unknown texture 'plaid'"):
        mx.build_scene(bad)


def test_other_integrator_and_filter_load(mi, tmp_path: Path) -> None:
    fr = frame(state("ball", ir.Sphere(0.5), at()), state("lamp", ir.Light(intensity=5.0), at(-2, 0, 1)))
    img, img_xml = render_both(mi, fr, tmp_path, integrator="path", rfilter="gaussian")
    np.testing.assert_allclose(img, img_xml, atol=1e-6)
    assert lum(img)[H // 2, W // 2] > 0.0
    text = (tmp_path / "scene.xml").read_text()
    assert '<integrator type="path" id="integrator"/>' in text
    assert '<rfilter type="gaussian" name="rfilter"/>' in text
    with pytest.raises(ValueError, match="rfilter"):
        mx.build_scene(fr, rfilter="tent")


@pytest.mark.parametrize("kd,ks,ks_kept", [
    ((0.5, 0.4, 0.3), (0.4, 0.4, 0.4), 1.0),  # within budget: both exact
    ((0.8, 0.5, 0.2), (0.5, 0.25, 0.5), 0.4),  # over budget: diffuse exact, lobe scaled by 0.2 / 0.5
])
def test_specular_mapping_keeps_diffuse_exact(kd: tuple[float, float, float], ks: tuple[float, float, float],
                                              ks_kept: float) -> None:
    surf = ir.SurfaceState(0, 0, diffuse=kd, specular=ks, exponent=20.0)
    export = mx.build_scene(frame(state("s", ir.Sphere(1.0), at(), surf)))
    node = export.scene["s"]["bsdf"]
    assert node["type"] == "twosided"
    blend = node["bsdf"]
    w = blend["weight"]
    diffuse = np.array(blend["diffuse"]["reflectance"].value) * (1 - w)
    lobe = np.array(blend["specular"]["specular_reflectance"].value) * w
    np.testing.assert_allclose(diffuse, kd, atol=1e-12)
    np.testing.assert_allclose(lobe, np.array(ks) * ks_kept, atol=1e-12)
    assert blend["specular"]["alpha"] == pytest.approx(math.sqrt(2.0 / 82.0))
    assert (ks_kept < 1.0) == any("specular scaled" in n for n in export.notes)


def test_white_diffuse_leaves_no_room_for_specular() -> None:
    surf = ir.SurfaceState(0, 0, diffuse=(1.0, 0.2, 0.2), specular=(1.0, 1.0, 1.0))
    export = mx.build_scene(frame(state("s", ir.Sphere(1.0), at(), surf)))
    assert export.scene["s"]["bsdf"]["bsdf"] == {"type": "diffuse", "reflectance": mx_rgb((1.0, 0.2, 0.2))}



@pytest.mark.slow
def test_path_tube_has_the_engine_radius(mi) -> None:
    """The tube's apparent width is 2·TUBE_RADIUS, as in-engine: a black tube across a white sky."""
    from fdd_engine.export.mitsuba_shapes import TUBE_RADIUS

    line = ir.HermiteCurve(points=((0, -2, 0), (0, 2, 0)), tangents=((0, 4, 0), (0, 4, 0)))
    fr = frame(state("wire", line, at(), BLACK), cam=camera(d=1.0, m=4.0), w=64, h=96, spp=64,
               ambient=(1.0, 1.0, 1.0))
    with mx.capture_log() as log:
        img = mx.render_dict(mx.frame_to_dict(fr, ambient=True), "scalar_rgb")
    assert log == []
    covered = 1.0 - lum(img)  # 0 on the sky, 1 on the tube
    width_px = covered[:, 16:48].sum(axis=0).mean()
    assert width_px == pytest.approx(2 * TUBE_RADIUS * 4.0 * 96 / 2, abs=0.3)  # view plane: 1 unit = m·H/2 px
