"""Ray intersection of the primitives in the kernels' own tests (kernel.c): distances, normals,
Table 3.1 texture coordinates; the fast and reference variants answer alike."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from fdd_engine.frame import ObjectState
from fdd_engine.render import handmade as hm
from fdd_engine.render.camera import View
from fdd_engine.render.kernel import ext
from fdd_engine.render.packed import PackedScene, flatten
from fdd_engine.render.textures import PictureCache
from fdd_engine.shapes import Primitive, primitives
from fdd_engine.shapes.layout import PI_NEEDS_UV
from fdd_engine.shapes.tube import TUBE_RADIUS
from fdd_engine.space import at
from fdd_lang import ir


@dataclass
class Tracer:
    prims: list[Primitive]
    scene: PackedScene

    def closest(self, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for reference in (False, True):
            t, k, aux = np.empty(len(o)), np.empty(len(o), np.int64), np.empty(len(o), np.int64)
            ext.closest_hits(self.scene.prim_i, self.scene.prim_f, self.scene.seg, self.scene.chunk,
                                    o, d, reference, t, k, aux)
            out.append((t, k, aux))
        (t, k, aux), ref = out
        assert np.array_equal(t, ref[0]) and np.array_equal(k, ref[1]) and np.array_equal(aux, ref[2])
        return t, k, aux


def _tracer(states: list[ObjectState]) -> Tracer:
    frame = hm.frame(states, hm.camera_state((-5, 0, 0), (0, 0, 0)))
    prims = primitives(frame.objects)
    scene = flatten(frame, View.from_state(frame.camera, 8, 6), prims, PictureCache(), "none", (0, 0, 0))
    scene.prim_i[:, PI_NEEDS_UV] = 1  # (u, v) everywhere, as a textured surface needs them
    return Tracer(prims, scene)


def _one(geometry: ir.Geometry, world: np.ndarray | None = None) -> Tracer:
    return _tracer([hm.state("o", geometry, world)])


def _ray(o, d):
    d = np.asarray(d, float)
    return np.asarray([o], float), np.asarray([d / np.linalg.norm(d)])


def _hit(tr: Tracer, o, d):
    ro, rd = _ray(o, d)
    t, k, aux = tr.closest(ro, rd)
    if k[0] < 0:
        return None
    p = ro + t[:, None] * rd
    out = np.empty((1, 8))
    ext.surfaces(tr.scene.prim_i, tr.scene.prim_f, tr.scene.seg, k, aux, p, out)
    return t[0], out[0, :3], out[0, 3:6], out[0, 6:]


def test_sphere_hit_distance_normal_and_uv() -> None:
    tr = _one(ir.Sphere(2.0), at.translation((0, 0, 1)))
    t, n, local, uv = _hit(tr, (-10, 0, 1), (1, 0, 0))
    assert t == pytest.approx(8.0)
    assert n == pytest.approx([-1, 0, 0])
    # (θ, φ) = (0, π): u = φ/2π, v = (θ + π/2)/π
    assert uv == pytest.approx([0.5, 0.5])
    t, n, local, uv = _hit(tr, (0, 0, 10), (0, 0, -1))
    assert t == pytest.approx(7.0) and uv[1] == pytest.approx(1.0)  # north pole θ = π/2
    assert _hit(tr, (-10, 0, 3.5), (1, 0, 0)) is None


def test_ray_starting_inside_a_sphere_hits_the_far_side() -> None:
    t, *_ = _hit(_one(ir.Sphere(1.0)), (0, 0, 0), (0, 1, 0))
    assert t == pytest.approx(1.0)


def test_cylinder_side_and_caps() -> None:
    tr = _one(ir.Cylinder(0.5, 2.0))
    t, n, _, uv = _hit(tr, (5, 0, 1), (-1, 0, 0))
    assert t == pytest.approx(4.5) and n == pytest.approx([1, 0, 0])
    assert uv == pytest.approx([0.0, 0.5])  # φ = 0, z/height = 1/2
    t, n, _, uv = _hit(tr, (0.2, 0, 10), (0, 0, -1))
    assert t == pytest.approx(8.0) and n == pytest.approx([0, 0, 1])
    assert uv[1] == pytest.approx(0.4)  # cap: ρ/r
    t, n, _, _ = _hit(tr, (0.1, 0.1, -3), (0, 0, 1))
    assert t == pytest.approx(3.0) and n == pytest.approx([0, 0, -1])
    assert _hit(tr, (5, 0, 2.5), (-1, 0, 0)) is None  # above the top
    assert _hit(tr, (5, 0.6, 1), (-1, 0, 0)) is None  # beside it


def test_plane_is_bounded_and_its_uv_spans_the_rectangle() -> None:
    tr = _one(ir.Plane(4.0, 2.0))
    t, n, _, uv = _hit(tr, (1.0, 0.5, 3), (0, 0, -1))
    assert t == pytest.approx(3.0) and n == pytest.approx([0, 0, 1])
    assert uv == pytest.approx([1.0 / 4 + 0.5, 0.5 / 2 + 0.5])
    assert _hit(tr, (2.1, 0, 3), (0, 0, -1)) is None
    assert _hit(tr, (0, 1.1, 3), (0, 0, -1)) is None
    assert _hit(tr, (0, 0, 3), (1, 0, 0)) is None  # parallel


def test_scaled_object_keeps_world_distances() -> None:
    world = at.compose(at.translation((0, 0, 0)), np.diag([2.0, 2.0, 2.0, 1.0]))
    t, n, local, _ = _hit(_one(ir.Sphere(1.0), world), (-10, 0, 0), (1, 0, 0))
    assert t == pytest.approx(8.0)
    assert local == pytest.approx([-1, 0, 0])
    assert np.linalg.norm(n) == pytest.approx(1.0)


def test_rotated_plane_normal_is_in_world_space() -> None:
    world = at.rotation((1, 0, 0), np.pi / 2)  # plane normal +z -> -y
    t, n, _, _ = _hit(_one(ir.Plane(2, 2), world), (0, 5, 0), (0, -1, 0))
    assert t == pytest.approx(5.0)
    assert abs(n[1]) == pytest.approx(1.0)


def test_path_is_a_thin_tube() -> None:
    tr = _one(ir.HermiteCurve(((0, 0, 0), (4, 0, 0)), ((4, 0, 0), (4, 0, 0))))
    t, n, _, uv = _hit(tr, (2, -5, 0), (0, 1, 0))
    assert t == pytest.approx(5 - TUBE_RADIUS, abs=1e-6)
    assert n == pytest.approx([0, -1, 0], abs=1e-6)
    assert uv[0] == pytest.approx(0.5, abs=0.02)
    assert _hit(tr, (2, -5, 2 * TUBE_RADIUS), (0, 1, 0)) is None


def test_objects_that_do_not_exist_or_have_no_surface_are_not_hit() -> None:
    states = [hm.state("gone", ir.Sphere(1.0), exists=False), hm.state("k", ir.Key()),
              hm.state("l", ir.Light()), hm.state("c", ir.Camera())]
    assert primitives(states) == []


def test_closest_of_several_and_occlusion() -> None:
    tr = _tracer([hm.state("a", ir.Sphere(1.0), position=(5, 0, 0)),
                  hm.state("b", ir.Sphere(1.0), position=(2.5, 0, 0))])
    o, d = _ray((0, 0, 0), (1, 0, 0))
    t, k, _ = tr.closest(o, d)
    assert t[0] == pytest.approx(1.5) and tr.prims[k[0]].state.obj.name == "b"
    sc = tr.scene
    for reference in (False, True):
        last = np.full(1, -1, dtype=np.int64)
        blocked = [ext.occluded(sc.prim_i, sc.prim_f, sc.seg, sc.chunk, sc.node_f, sc.node_i, sc.order,
                                last, 0, -1, 0.0, 0.0, 0.0, tmax, 0.0, 0.0, 1.0, reference)
                   for tmax in (10.0, 1.0)]
        assert blocked == [True, False]
