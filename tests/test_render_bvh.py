"""The culling spheres' hierarchy (bvh.py): every primitive in one leaf, every node's sphere around its
contents, and the fast variant's answers through it exactly the reference loops' on crowded scenes."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.render import bvh
from fdd_engine.render import handmade as hm
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_lang import ir


def test_every_primitive_is_in_one_leaf_inside_every_sphere_above_it() -> None:
    rng = np.random.default_rng(1)
    centres = rng.normal(size=(333, 3)) * [5.0, 3.0, 0.5]
    radii = rng.uniform(0.01, 0.6, 333)
    node_f, node_i, order = bvh.build(centres, radii**2)
    assert sorted(order.tolist()) == list(range(333))

    def check(m: int, ancestors: list[int]) -> None:
        first, count, left, right = node_i[m]
        if count > 0:
            assert left == right == -1 and count <= bvh.LEAF_SIZE
            for k in order[first:first + count]:
                for a in [*ancestors, m]:
                    gap = np.linalg.norm(centres[k] - node_f[a, :3]) + radii[k]
                    assert gap <= math.sqrt(node_f[a, 3]), (k, a)
            return
        check(left, [*ancestors, m])
        check(right, [*ancestors, m])

    check(0, [])
    empty_f, empty_i, empty_order = bvh.build(np.zeros((0, 3)), np.zeros(0))
    assert empty_i.tolist() == [[0, 0, -1, -1]] and empty_order.size == 0


def crowd(n: int, seed: int = 0, lights: tuple[tuple[float, float, float], ...] = ((-3, -4, 6), (3, -4, 4))):
    """n spheres of mixed sizes, overlapping, over a plane, with a cylinder and a path among them."""
    rng = np.random.default_rng(seed)
    objs = [hm.state("floor", ir.Plane(10, 10)),
            hm.state("can", ir.Cylinder(0.3, 1.5), position=(0.5, 0.5, 0.0)),
            hm.state("arc", ir.BSplineCurve(((-3, -2, 0.2), (0, -1, 1.8), (2, 1, 0.4), (3, 2, 1.4))))]
    for i in range(n):
        x, y = rng.uniform(-4, 4, 2)
        r = float(rng.uniform(0.05, 0.5))
        surf = ir.SurfaceState(0, 0, diffuse=tuple(rng.uniform(0.1, 0.9, 3)), specular=(0.3, 0.3, 0.3))
        objs.append(hm.state(f"s{i}", ir.Sphere(r), position=(x, y, r * rng.uniform(0.5, 2.0)), surface=surf))
    colours = [((1, 1, 1), 0.8), ((0.6, 0.6, 1), 0.4), ((1, 0.8, 0.6), 0.5)]
    objs += [hm.state(f"l{i + 1}", ir.Light(*colours[i % 3]), position=at) for i, at in enumerate(lights)]
    return hm.frame(objs, hm.camera_state((-7, -5, 5), (0, 0, 0), distance=1.5))


@pytest.mark.parametrize("spp", [1, 4])
def test_fast_variant_through_the_hierarchy_gives_the_reference_image(spp: int) -> None:
    f = crowd(300)
    fast = render_phong(f, 96, 72, PhongOptions(spp=spp))
    ref = render_phong(f, 96, 72, PhongOptions(spp=spp, variant="reference"))
    d = np.abs(fast - ref).max(axis=2)
    assert np.mean(d > 1e-4) < 0.002, f"{np.mean(d > 1e-4):.3%} of pixels differ"
    unshadowed = render_phong(f, 96, 72, PhongOptions(spp=spp, shadows=False))
    assert np.mean(np.abs(unshadowed - fast).max(axis=2) > 0.05) > 0.05  # the shadow rays matter here


def test_shadow_candidates_of_a_pixel_give_the_reference_image_with_lights_among_the_objects() -> None:
    """Lights close to the floor and among the spheres: many pixels' hits lie near a light or around
    it (kernel.c: shadow_lists' capsules, short or holding the light), others far from it."""
    f = crowd(300, seed=3, lights=((0.3, 0.2, 0.25), (-1.5, 1.0, 0.6), (3, -4, 4)))
    fast = render_phong(f, 96, 72, PhongOptions(spp=4))
    ref = render_phong(f, 96, 72, PhongOptions(spp=4, variant="reference"))
    d = np.abs(fast - ref).max(axis=2)
    assert np.mean(d > 1e-4) < 0.002, f"{np.mean(d > 1e-4):.3%} of pixels differ"
    unshadowed = render_phong(f, 96, 72, PhongOptions(spp=4, shadows=False))
    assert np.mean(np.abs(unshadowed - fast).max(axis=2) > 0.05) > 0.05


@pytest.mark.parametrize("scale", [1.0, 1e50, 1e74])
def test_shadow_candidates_hold_at_any_scale_the_renderer_takes(scale: float) -> None:
    """Hits, offsets and capsules at huge coordinates: the fast variant's shadows stay the reference's,
    up to the largest scene packed.MAX_REACH lets through (docs/render.md, "Limits of scale")."""
    objs = [hm.state("floor", ir.Plane(10 * scale, 10 * scale)),
            hm.state("ball", ir.Sphere(scale), position=(0, 0, scale)),
            hm.state("l1", ir.Light((1, 1, 1), 0.8), position=(-3 * scale, -4 * scale, 6 * scale))]
    f = hm.frame(objs, hm.camera_state((-7 * scale, -5 * scale, 5 * scale), (0, 0, 0), distance=1.5))
    with np.errstate(all="ignore"):
        fast = render_phong(f, 96, 72, PhongOptions(spp=4))
        ref = render_phong(f, 96, 72, PhongOptions(spp=4, variant="reference"))
        unshadowed = render_phong(f, 96, 72, PhongOptions(spp=4, shadows=False))
    assert np.isfinite(fast).all()
    assert np.mean(np.abs(fast - ref).max(axis=2) > 1e-4) < 0.002
    assert np.mean(np.abs(unshadowed - fast).max(axis=2) > 0.05) > 0.003  # the ball's shadow is there


def test_a_scene_beyond_the_reach_of_the_shadow_tests_is_refused_by_name(tmp_path: Path) -> None:
    """Beyond ~1e77 the shadow tests overflow and shadows would vanish without a word: fddc render
    refuses such a scene (exit 1), naming the object or the light, and writes nothing."""
    cam = "camera c distance 1 { track { at 0: p (-5, 0, 1) } }\n"
    cases = (("light lamp at (0, 0, 1e80)\nsphere s radius 1\n", "a light lies 1e+80"),
             ("light lamp at (0, 0, 10)\nsphere s radius 1 at (1e80, 0, 0)\n", "object 's' reaches 1e+80"))
    for text, says in cases:
        scene = tmp_path / "far.fdd"
        scene.write_text(text + cam)
        out = tmp_path / "far.png"
        fddc = Path(sys.executable).with_name("fddc")
        r = subprocess.run([str(fddc), "render", str(scene), "-o", str(out), "--size", "32x24"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 1 and says in r.stderr and "Traceback" not in r.stderr, r.stderr
        assert not out.exists()
