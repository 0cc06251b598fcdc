"""Time-variate surfaces (thesis §2.3, B.2.3.5)."""

from __future__ import annotations

import pytest

from fdd_engine.time import evaluate_frame, surface_at
from fdd_lang import ir

RED = ir.SurfaceState(0, 1, "C0", diffuse=(1.0, 0.0, 0.0), specular=(0.2, 0.2, 0.2), exponent=10.0)
BLUE = ir.SurfaceState(3, 4, "C0", diffuse=(0.0, 0.0, 1.0), specular=(0.0, 0.0, 0.0),
                       emission=(0.0, 0.4, 0.0), exponent=30.0)
CHECKS = ir.SurfaceState(3, 4, kind="texture", texture="chessboard")


def test_no_surface_track_gives_the_default_surface():
    assert surface_at((), 2.0).a == ir.DEFAULT_SURFACE
    assert surface_at((), 2.0).b is None


def test_before_the_first_state_the_first_state_holds():
    blend = surface_at((BLUE,), 1.0)
    assert blend.a == BLUE and blend.b is None and blend.w == 0.0


def test_inside_a_state_and_after_the_last():
    assert surface_at((RED, BLUE), 0.5).a == RED
    assert surface_at((RED, BLUE), 9.0).a == BLUE


def test_colours_are_interpolated_explicitly():
    blend = surface_at((RED, BLUE), 2.0)  # half-way through the gap [1, 3]
    assert blend.b is None and blend.w == 0.0
    assert blend.a.diffuse == pytest.approx((0.5, 0.0, 0.5))
    assert blend.a.specular == pytest.approx((0.1, 0.1, 0.1))
    assert blend.a.emission == pytest.approx((0.0, 0.2, 0.0))
    assert blend.a.exponent == pytest.approx(20.0)
    quarter = surface_at((RED, BLUE), 1.5)
    assert quarter.a.diffuse == pytest.approx((0.75, 0.0, 0.25))


def test_c1_colour_interpolation_eases():
    red_c1 = ir.SurfaceState(0, 1, "C1", diffuse=(1.0, 0.0, 0.0))
    s = 0.25
    w = 3 * s * s - 2 * s**3
    assert surface_at((red_c1, BLUE), 1.5).a.diffuse == pytest.approx((1 - w, 0.0, w))


@pytest.mark.parametrize("manner", ["C0", "C1"])
def test_texture_blend_weight_is_the_weight_of_the_second_state(manner: str):
    first = ir.SurfaceState(0, 1, manner, diffuse=(1.0, 0.0, 0.0))  # type: ignore[arg-type]
    half = surface_at((first, CHECKS), 2.0)
    assert half.a == first and half.b == CHECKS
    assert half.w == pytest.approx(0.5)
    assert surface_at((first, CHECKS), 1.0).w == 0.0  # still inside the first state: restore
    near_b = surface_at((first, CHECKS), 2.9).w
    assert 0.5 < near_b < 1.0


def test_frame_carries_each_object_surface():
    o = ir.Object("s", ir.Sphere(1.0), track=(ir.ATState(0, 0, position=ir.PointPosition((0, 0, 0))),),
                  surface=(RED, BLUE))
    f = evaluate_frame(ir.Scene(objects=(o,)), 2.0)
    assert f.objects[0].surface.a.diffuse == pytest.approx((0.5, 0.0, 0.5))
