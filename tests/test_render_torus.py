"""The torus (fdd_engine/shapes/torus.py): its quartic ray test against the implicit surface and known
rays, its normal and (u, v), its outline, its render (self-shadowing: it is not convex) and its
Mitsuba mesh against our render."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fdd_engine.export import crosscheck as cc
from fdd_engine.render import handmade as hm
from fdd_engine.render.camera import View
from fdd_engine.render.kernel import ext
from fdd_engine.render.packed import flatten
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.render.textures import PictureCache
from fdd_engine.render.wireframe import object_segments
from fdd_engine.shapes import primitives, torus
from fdd_engine.space import at
from fdd_lang import ir

R, T = 1.0, 0.3


def sdf(p: np.ndarray, big: float = R, small: float = T) -> np.ndarray:
    """Signed distance to the torus: |distance to the centre circle| − tube."""
    return np.hypot(np.hypot(p[..., 0], p[..., 1]) - big, p[..., 2]) - small


def first_crossing(o: np.ndarray, d: np.ndarray, far: float, steps: int = 200_001) -> float:
    """The ray's first sign change of the distance, found by dense sampling (independent of the
    quartic), as a ray parameter; inf where none."""
    s = np.linspace(0.0, far, steps)
    v = sdf(o[None] + s[:, None] * d[None])
    ch = np.flatnonzero(np.signbit(v[1:]) != np.signbit(v[:-1]))
    return float(s[ch[0]]) if ch.size else math.inf


def hit(o, d, tmin: float = 1e-9) -> float:
    return ext.local_intersect(torus.KERNEL_ID, R, T, *map(float, o), *map(float, d), tmin)[0]


@pytest.mark.parametrize(("o", "d", "want"), [
    ((-5.0, 0.0, 0.0), (1.0, 0.0, 0.0), 5.0 - (R + T)),  # the outer equator
    ((-5.0, 0.0, 0.0), (2.0, 0.0, 0.0), (5.0 - (R + T)) / 2),  # d not unit: t in its units
    ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), R - T),  # from the hole's centre to the inner equator
    ((R, 0.0, 5.0), (0.0, 0.0, -1.0), 5.0 - T),  # straight down onto the top of the tube
    ((-(R + T) - 1, 0.0, 0.0), (1.0, 0.0, 0.0), 1.0),
])
def test_known_rays_hit_where_the_geometry_says(o, d, want) -> None:
    assert hit(o, d) == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize(("o", "d"), [
    ((0.0, 0.0, 5.0), (0.0, 0.0, -1.0)),  # down the axis, through the hole
    ((-5.0, 0.0, T + 1e-6), (1.0, 0.0, 0.0)),  # just above the top
    ((-5.0, 0.0, 0.0), (-1.0, 0.0, 0.0)),  # pointing away
    ((-5.0, 0.0, 0.0), (0.0, 0.0, 0.0)),  # no direction
])
def test_rays_that_miss(o, d) -> None:
    assert hit(o, d) == math.inf


def test_a_ray_through_the_ring_hits_all_four_times_in_order() -> None:
    o, d = np.array([-5.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    hits, t = [], 0.0
    while True:
        t = hit(o, d, t + 1e-9)
        if t == math.inf:
            break
        hits.append(t)
    want = [5 - R - T, 5 - R + T, 5 + R - T, 5 + R + T]
    assert hits == pytest.approx(want, abs=1e-12)


def test_random_rays_agree_with_the_implicit_surface() -> None:
    rng = np.random.default_rng(11)
    n_hit = 0
    for _ in range(400):
        o = rng.normal(size=3)
        o *= rng.uniform(1.5, 4.0) / np.linalg.norm(o)
        target = rng.uniform(-1.4, 1.4, 3) * (1, 1, 0.4)
        d = (target - o) * rng.uniform(0.2, 5.0)
        t = hit(o, d)
        u = d / np.linalg.norm(d)
        want = first_crossing(o, u, 2 * 4.0 + 2)
        if want == math.inf:
            assert t == math.inf, (o, d, t)
            continue
        n_hit += 1
        assert t * np.linalg.norm(d) == pytest.approx(want, abs=1e-4), (o, d)
        assert abs(sdf(o + t * d)) < 1e-12  # on the surface, to round-off
    assert n_hit > 100  # the sample is not all misses


def test_grazing_rays_along_the_top_hit_on_the_surface_or_miss() -> None:
    for dz in np.linspace(-1e-4, 1e-4, 41):
        o, d = np.array([-3.0, 0.7, T + dz]), np.array([1.0, 0.0, 0.0])
        t = hit(o, d)
        assert t == math.inf or abs(sdf(o + t * d)) < 1e-12


def test_normal_and_uv_at_known_points() -> None:
    cases = [((R + T, 0, 0), (1, 0, 0), (0.0, 0.0)), ((0, R, T), (0, 0, 1), (0.25, 0.25)),
             ((-(R - T), 0, 0), (1, 0, 0), (0.5, 0.5)), ((0, -R, -T), (0, 0, -1), (0.75, 0.75))]
    for p, n, uv in cases:
        mx, my, mz, u, v = ext.local_surface(torus.KERNEL_ID, R, T, 0, *map(float, p), True)
        m = np.array([mx, my, mz]) / math.sqrt(mx * mx + my * my + mz * mz)
        assert m == pytest.approx(n, abs=1e-12) and (u, v) == pytest.approx(uv, abs=1e-12)


def test_the_normal_is_the_gradient_of_the_implicit_surface() -> None:
    rng = np.random.default_rng(2)
    uv = rng.uniform(0, 1, (50, 2))
    pts = torus.point(R, T, uv[:, 0], uv[:, 1])
    for (u0, v0), p in zip(uv, pts, strict=True):
        mx, my, mz, u, v = ext.local_surface(torus.KERNEL_ID, R, T, 0, *map(float, p), True)
        grad = np.array([(sdf(p + e) - sdf(p - e)) / 2e-6 for e in np.eye(3) * 1e-6])
        assert np.array([mx, my, mz]) / T == pytest.approx(grad, abs=1e-6)
        assert (u, v) == pytest.approx((u0, v0), abs=1e-9)


def test_the_outline_lies_on_the_surface_and_the_bound_holds_it() -> None:
    a, b = torus.outline(ir.Torus(R, T))
    assert len(a) == torus.MERIDIANS * torus.CIRCLE_SEGMENTS + torus.PARALLELS * torus.RING_SEGMENTS
    assert np.abs(sdf(np.concatenate([a, b]))).max() < 1e-12
    centre, radius = torus.bounds(np.array([[R, T]]))
    assert np.linalg.norm(np.concatenate([a, b]) - centre[0], axis=1).max() <= radius[0] * (1 + 1e-12)
    pos, nrm, uv, faces = torus.mesh(R, T, 32, 16)
    assert np.abs(sdf(pos)).max() < 1e-12 and faces.max() < len(pos)
    # faces wound outward: the face normal agrees with the vertex normals
    fn = np.cross(pos[faces[:, 1]] - pos[faces[:, 0]], pos[faces[:, 2]] - pos[faces[:, 0]])
    assert np.all(np.einsum("ij,ij->i", fn, nrm[faces].mean(axis=1)) > 0)


def _frame(world: np.ndarray | None = None, surface: ir.SurfaceState | None = None, floor: bool = True,
           light: bool = True):
    objs = [hm.state("ring", ir.Torus(R, T), world if world is not None else at.translation((0, 0, 0.5)),
                     surface)]
    if floor:
        objs.append(hm.state("floor", ir.Plane(6, 6), surface=ir.SurfaceState(0, 0, diffuse=(0.7, 0.7, 0.7))))
    if light:
        objs.append(hm.state("lamp", ir.Light((1, 1, 1), 12.0), position=(-1.0, -2.5, 4.0)))
    cam = hm.camera_state((-3.0, -3.5, 3.0), (0, 0, 0.4), distance=2.0, magnification=0.8)
    return hm.frame([*objs, cam], cam, ambient=(0.1, 0.1, 0.1))


def test_the_kernel_dispatch_reaches_the_torus_under_a_sheared_transform() -> None:
    world = at.translation((0.2, -0.1, 0.5)) @ np.array(
        [[1.0, 0.3, 0.0, 0], [0.0, 0.8, 0.0, 0], [0.1, 0.0, 1.5, 0], [0, 0, 0, 1]])
    frame = _frame(world, floor=False)
    prims = primitives(frame.objects)
    sc = flatten(frame, View.from_state(frame.camera, 8, 6), prims, PictureCache(), "none", (0, 0, 0))
    rng = np.random.default_rng(4)
    o = np.repeat([[-4.0, -3.0, 2.5]], 300, axis=0)
    d = np.ascontiguousarray(rng.uniform(-1, 1, (300, 3)) * (0.4, 0.4, 0.3) + (4.2, 2.9, -2.0))
    inv = np.linalg.inv(world)
    for reference in (False, True):
        t, k, aux = np.empty(300), np.empty(300, np.int64), np.empty(300, np.int64)
        ext.closest_hits(sc.prim_i, sc.prim_f, sc.seg, sc.chunk, o, d, reference, t, k, aux)
        seen = k >= 0
        assert 30 < seen.sum() < 300
        p = o[seen] + t[seen, None] * d[seen]
        local = p @ inv[:3, :3].T + inv[:3, 3]
        assert np.abs(sdf(local)).max() < 1e-9
        # the same t as the shape's own test in the object's CS
        for i in np.flatnonzero(seen)[:20]:
            lo, ld = inv[:3, :3] @ o[i] + inv[:3, 3], inv[:3, :3] @ d[i]
            assert t[i] == pytest.approx(hit(lo, ld), rel=1e-12)
        out = np.empty((int(seen.sum()), 8))
        ext.surfaces(sc.prim_i, sc.prim_f, sc.seg, k[seen], aux[seen], np.ascontiguousarray(p), out)
        grad = np.stack([sdf(local + e) - sdf(local - e) for e in np.eye(3) * 1e-7], axis=1)
        world_grad = grad @ inv[:3, :3]
        world_grad /= np.linalg.norm(world_grad, axis=1, keepdims=True)
        assert np.abs(np.einsum("ij,ij->i", out[:, :3], world_grad)) == pytest.approx(1.0, abs=1e-5)


def test_the_torus_shadows_itself() -> None:
    """Light straight above the ring's far side, low: the near side's inner wall is lit only where
    the tube does not shade it. A convex-primitive shortcut (a ray leaving the surface cannot meet it
    again) would light every point facing the lamp; the fast and reference kernels agree that some
    points facing it are dark."""
    lamp = hm.state("lamp", ir.Light((1, 1, 1), 1.0), position=(2.5, 0.0, 0.35))
    ring = hm.state("ring", ir.Torus(R, T), surface=ir.SurfaceState(0, 0, diffuse=(1, 1, 1)))
    cam = hm.camera_state((-0.2, 0.0, 4.0), (-0.2, 0.0, 0.0), up=(1, 0, 0), distance=2.0, magnification=1.2)
    frame = hm.frame([ring, lamp, cam], cam, ambient=(0.0, 0.0, 0.0))
    lit = render_phong(frame, 96, 96, PhongOptions(spp=1, shadows=True))
    bare = render_phong(frame, 96, 96, PhongOptions(spp=1, shadows=False))
    ref = render_phong(frame, 96, 96, PhongOptions(spp=1, shadows=True, variant="reference"))
    assert (np.abs(lit - ref).max(axis=2) > 1e-4).mean() < 0.005
    shaded = (bare[..., 0] > 0.05) & (lit[..., 0] == 0.0)
    assert shaded.sum() > 50  # the far tube shades the near tube's inner wall


def test_it_renders_and_the_variants_agree() -> None:
    frame = _frame(surface=ir.SurfaceState(0, 0, kind="texture", texture="chessboard"))
    fast = render_phong(frame, 120, 90, PhongOptions(spp=4))
    ref = render_phong(frame, 120, 90, PhongOptions(spp=4, variant="reference"))
    diff = np.abs(fast - ref).max(axis=2)
    assert (diff > 1e-4).mean() < 0.005 and fast.max() > 0.2
    segs = object_segments(frame.objects[0], frame)
    assert len(segs[0]) > 0


@pytest.mark.slow
def test_mitsuba_renders_the_mesh_as_we_render_the_torus() -> None:
    """A real Mitsuba render of the export (a PLY mesh): the matched cross-check passes, and an
    emissive torus on black covers the same pixels in both images."""
    opts = cc.CrosscheckOptions(size=(64, 48), spp=64, variant="scalar_rgb")
    world = at.translation((0.0, 0.0, 0.5)) @ at.rotation((1, 0, 0), math.radians(30.0))
    lit = cc.crosscheck(_frame(world, ir.SurfaceState(0, 0, diffuse=(0.8, 0.4, 0.2), specular=(0.3,) * 3,
                                                      exponent=20)), opts)
    assert lit.passed and lit.psnr >= cc.DEFAULT_THRESHOLD_DB, lit
    glow = ir.SurfaceState(0, 0, diffuse=(0, 0, 0), emission=(1, 1, 1))
    seen = cc.crosscheck(_frame(world, glow, floor=False, light=False), opts)
    ours, theirs = seen.engine_linear.mean(axis=2), seen.mitsuba_linear.mean(axis=2)
    cover_ours, cover_theirs = float(ours.mean()), float(theirs.mean())
    assert cover_ours > 0.04 and cover_theirs == pytest.approx(cover_ours, rel=0.02)
    a, b = ours > 0.5, theirs > 0.5
    assert (a & b).sum() / (a | b).sum() > 0.97
