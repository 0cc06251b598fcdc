"""Semantic checks on hand-built IR: each mistake gives one diagnostic, with its code and exact range.

Every IR node gets its own span (line = a fresh number) so each test can say exactly where a
diagnostic must point.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fdd_engine.time.interpolate import time_warp
from fdd_lang import checks, ir
from fdd_lang.diagnostics import CODES, Severity
from fdd_lang.span import Span

FILE = "/scenes/t.fdd"
_lines = itertools.count(100)


def sp() -> Span:
    """A fresh, unique span."""
    n = next(_lines)
    return Span.of(FILE, n, 2, n, 9)


def ref(name: str) -> ir.Ref:
    return ir.Ref(name, sp())


def state(ta: float = 0, tb: float | None = None, p: str | tuple | None = None, look: str | None = None,
          manner: str = "target", dis: tuple[ir.Displacement, ...] = (), **kw) -> ir.ATState:
    pos: ir.Position | None = None
    if isinstance(p, str):
        pos = ir.RefPosition(ref(p), sp())
    elif p is not None:
        pos = ir.PointPosition(tuple(map(float, p)), sp())
    la = ir.LookAt(ref(look), manner, sp()) if look else None  # type: ignore[arg-type]
    return ir.ATState(ta, ta if tb is None else tb, position=pos, look_at=la, displacements=dis,
                      span=sp(), **kw)


def obj(name: str, geometry: ir.Geometry | None = None, *track: ir.ATState, parent: str | None = None,
        surface: tuple[ir.SurfaceState, ...] = ()) -> ir.Object:
    return ir.Object(name, geometry or ir.Sphere(1.0), parent=ref(parent) if parent else None,
                     track=track, surface=surface, span=sp(), name_span=sp())


LIGHT = obj("sun", ir.Light(), state(p=(0, 0, 10)))


def scene(*objs: ir.Object, cuts: tuple[ir.Cut, ...] = (), settings: ir.Settings | None = None) -> ir.Scene:
    return ir.Scene(objects=objs, cuts=cuts, settings=settings or ir.Settings(span=sp()))


def diags(s: ir.Scene, code: str | None = None):
    out = checks.check_scene(s)
    assert all(d.code in CODES for d in out)
    return [d for d in out if code is None or d.code == code]


def codes(s: ir.Scene) -> list[str]:
    return [d.code for d in diags(s)]


# --------------------------------------------------------------------------- a clean scene


def demo() -> ir.Scene:
    """Figure 3.7 of the thesis plus a camera, a cut and a key: nothing to report."""
    return scene(
        obj("ball", ir.Sphere(1), state(0, 0, p=(3, 0, 1)),
            state(5, 7, dis=(ir.Displacement("salto", (1, 0, 0, 1), span=sp()),)),
            state(10, 10, p=(1, 5, 1))),
        LIGHT,
        obj("arc", ir.ParabolaChain(((0, 0, 0), (-1, 1, 1)), (2,)), state(p=(4, 4, 0))),
        obj("floor", ir.Plane(), state(p=(1.5, 5.5, 0))),
        obj("pillar", ir.Cylinder(1, 0.5), state(p=(2, 2, 0))),
        obj("k0", ir.Key(), state(p=(-5, 0, 2))),
        obj("cam", ir.Camera(2, 1), state(0, p="k0", look="ball"), state(5, 9, p="arc", look="arc",
                                                                          manner="derivative")),
        cuts=(ir.Cut(0, ref("cam"), sp()),),
        settings=ir.Settings(duration=10, fps=25, span=sp()))


def test_a_correct_scene_has_no_diagnostics():
    assert diags(demo()) == []


def test_diagnostics_are_sorted_by_position():
    s = scene(LIGHT, obj("a", ir.Sphere(-1), state(p="x")), obj("a"))
    out = diags(s)
    assert [d.span.start for d in out] == sorted(d.span.start for d in out)
    assert {d.code for d in out} == {"E404", "E210", "E211"}


# --------------------------------------------------------------------------- E210 E211 E212


def test_e210_every_kind_of_reference_at_the_ref():
    c = obj("c", ir.Camera(), state(0, p="nokey", look="noball"), parent="noparent")
    cut = ir.Cut(0, ref("nocam"), sp())
    out = diags(scene(LIGHT, c, cuts=(cut,)), "E210")
    assert [d.span for d in out] == sorted([c.parent.span, c.track[0].position.target.span,
                                            c.track[0].look_at.target.span, cut.camera.span],
                                           key=lambda s: s.start)
    assert all(d.severity is Severity.ERROR for d in out)
    assert any(d.message == "undefined object name 'nokey'" for d in out)


def test_e210_suggests_a_name_differing_in_case():
    (d,) = diags(scene(LIGHT, obj("Ball"), obj("cam", ir.Camera(), state(look="ball"))), "E210")
    assert "did you mean 'Ball'" in d.message


def test_e211_second_and_later_declarations_at_their_name_naming_the_first_line():
    a1, a2, a3 = obj("a"), obj("a"), obj("a")
    out = diags(scene(LIGHT, a1, a2, a3), "E211")
    assert [d.span for d in out] == [a2.name_span, a3.name_span]
    assert all(f"line {a1.name_span.start.line + 1}" in d.message for d in out)


def test_e211_the_same_object_listed_twice_is_a_duplicate():
    a = obj("a", ir.Key(), state())
    out = diags(scene(LIGHT, a, a, obj("u", ir.Sphere(1), state(p="a"))), "E211")
    assert len(out) == 1 and out[0].span == a.name_span


def test_e211_names_the_file_of_a_first_declaration_elsewhere():
    a1 = ir.Object("a", ir.Key(), name_span=Span.of("/lib/inc.fdd", 4, 0, 4, 1))
    (d,) = diags(scene(LIGHT, a1, obj("a"), obj("b", ir.Sphere(1), state(p="a"))), "E211")
    assert "/lib/inc.fdd:5" in d.message


def test_e212_cut_to_a_non_camera_at_the_cut_camera_ref():
    cut = ir.Cut(0, ref("ball"), sp())
    (d,) = diags(scene(LIGHT, obj("ball"), cuts=(cut,)), "E212")
    assert d.span == cut.camera.span and "sphere" in d.message


def test_derivative_of_a_moving_object_follows_its_trajectory():
    ball = obj("ball", ir.Sphere(1), state(0, 0, p=(0, 0, 0)), state(5, 5, p=(4, 0, 0)))
    cam = obj("cam", ir.Camera(), state(1, 4, p=(0, -5, 1), look="ball", manner="derivative"))
    assert diags(scene(LIGHT, ball, cam)) == []


def test_w502_derivative_of_an_object_fixed_in_the_world():
    ball = obj("ball", ir.Sphere(1), state(0, 0, p=(1, 0, 0)), state(5, 5, p=(1, 0, 0)))
    cam = obj("cam", ir.Camera(), state(1, 4, p=(0, -5, 1), look="ball", manner="derivative"))
    (d,) = diags(scene(LIGHT, ball, cam))
    assert (d.code, d.span) == ("W502", cam.track[0].look_at.span) and "does not move" in d.message
    # In a moving parent's CS the same track moves in the world: nothing is proved.
    rig = obj("rig", ir.Key(), state(0, 0, p=(0, 0, 0)), state(5, 5, p=(0, 3, 0)))
    carried = obj("ball", ir.Sphere(1), state(0, 0, p=(1, 0, 0)), parent="rig")
    assert diags(scene(LIGHT, rig, carried, cam)) == []


def test_e212_derivative_of_a_key():
    c = obj("c", ir.Camera(), state(look="k", manner="derivative"))
    (d,) = diags(scene(LIGHT, obj("k", ir.Key(), state()), c), "E212")
    assert d.span == c.track[0].look_at.target.span
    assert "key" in d.message and "l k target" in d.message


@pytest.mark.parametrize("geometry", [ir.Key(), ir.Sphere(1), ir.Camera(), ir.Light(),
                                      ir.HermiteCurve(((0, 0, 0), (1, 0, 0)), ((1, 0, 0), (1, 0, 0))),
                                      ir.BSplineCurve(((0, 0, 0), (1, 0, 0), (2, 1, 0))),
                                      ir.ParabolaChain(((0, 0, 0), (1, 0, 0)), (1,))])
def test_any_object_may_position_aim_at_or_parent(geometry: ir.Geometry):
    t = obj("t", geometry, state(p=(1, 2, 3)))
    user = obj("u", ir.Sphere(1), state(0, 1, p="t", look="t"), parent="t")
    assert diags(scene(LIGHT, t, user), "E212") == []


def test_derivative_of_every_path_kind_is_fine():
    for g in (ir.HermiteCurve(((0, 0, 0), (1, 0, 0)), ((1, 0, 0), (1, 0, 0))),
              ir.BSplineCurve(((0, 0, 0), (1, 0, 0))), ir.ParabolaChain(((0, 0, 0), (1, 0, 0)), (1,))):
        s = scene(LIGHT, obj("path", g), obj("u", ir.Sphere(1), state(0, 1, p="path", look="path",
                                                                         manner="derivative")))
        assert diags(s) == []


# --------------------------------------------------------------------------- E213 E214


def test_e213_one_diagnostic_per_cycle_at_the_last_declared_members_parent_ref():
    a, b, c = obj("a", parent="c"), obj("b", parent="a"), obj("c", parent="b")
    (d,) = diags(scene(LIGHT, a, b, c), "E213")
    assert d.span == c.parent.span
    assert "c -> b -> a -> c" in d.message
    assert codes(scene(LIGHT, a, b, c)) == ["E213"]


def test_e213_own_parent():
    a = obj("a", parent="a")
    (d,) = diags(scene(LIGHT, a), "E213")
    assert d.span == a.parent.span and "own parent" in d.message


def test_e214_mutual_positioning_at_the_closing_ref():
    a = obj("a", ir.Sphere(1), state(p="b"))
    b = obj("b", ir.Sphere(1), state(p="a"))
    (d,) = diags(scene(LIGHT, a, b), "E214")
    assert d.span == b.track[0].position.target.span
    assert "'b' positioned by 'a', 'a' positioned by 'b'" in d.message


def test_e214_aiming_at_itself_and_positioning_itself():
    a = obj("a", ir.Camera(), state(look="a"))
    b = obj("b", ir.Sphere(1), state(p="b"))
    out = diags(scene(LIGHT, a, b), "E214")
    assert [d.span for d in out] == [a.track[0].look_at.target.span, b.track[0].position.target.span]
    assert "aims at itself" in out[0].message and "positions itself" in out[1].message


def test_e214_positioned_by_its_own_descendant():
    root = obj("root", ir.Sphere(1), state(p="grandchild"))
    child = obj("child", ir.Key(), state(), parent="root")
    grandchild = obj("grandchild", ir.Key(), state(p=(1, 0, 0)), parent="child")
    (d,) = diags(scene(LIGHT, root, child, grandchild), "E214")
    assert d.span == grandchild.parent.span  # grandchild is the last declared member
    assert "'grandchild' child of 'child'" in d.message


def test_e214_aiming_at_its_own_child():
    cam = obj("cam", ir.Camera(), state(p=(0, 0, 0), look="lamp"))
    lamp = obj("lamp", ir.Light(), state(p=(1, 0, 0)), parent="cam")
    assert codes(scene(cam, lamp)) == ["E214"]


def test_positioned_by_or_aiming_at_the_parent_is_no_cycle():
    arm = obj("arm", ir.Key(), state(p=(1, 0, 0)))
    hand = obj("hand", ir.Sphere(1), state(0, 1, p="arm"), state(2, 3, look="arm"), parent="arm")
    assert diags(scene(LIGHT, arm, hand)) == []


def test_time_disjoint_mutual_positioning_is_still_a_cycle():
    # Interpolation evaluates neighbouring states at other times, so states are coupled.
    a = obj("a", ir.Sphere(1), state(0, 1, p="b"), state(5, 6, p=(0, 0, 0)))
    b = obj("b", ir.Sphere(1), state(0, 1, p=(0, 0, 0)), state(5, 6, p="a"))
    assert codes(scene(LIGHT, a, b)) == ["E214"]


def test_parenting_and_positioning_cycles_in_one_tangle_are_both_reported():
    a = obj("a", ir.Sphere(1), state(p="c"), parent="b")
    b = obj("b", parent="a")
    c = obj("c", ir.Sphere(1), state(p="a"))
    out = diags(scene(LIGHT, a, b, c))
    assert [(d.code, d.span) for d in out] == [("E213", b.parent.span),
                                               ("E214", c.track[0].position.target.span)]


def test_two_separate_cycles_give_two_diagnostics():
    objs = [obj("a", ir.Sphere(1), state(p="b")), obj("b", ir.Sphere(1), state(look="a")),
            obj("x", ir.Sphere(1), state(p="y")), obj("y", ir.Sphere(1), state(p="x"))]
    assert codes(scene(LIGHT, *objs)) == ["E214", "E214"]


# --------------------------------------------------------------------------- E301 E302 E303 E305


def test_e301_at_the_state_and_no_overlap_noise():
    bad = state(7, 5)
    out = diags(scene(LIGHT, obj("a", ir.Sphere(1), state(0, 6), bad, state(8, 9))))
    assert [(d.code, d.span) for d in out] == [("E301", bad.span)]
    assert "starts at 7 after it ends at 5" in out[0].message


def test_e302_overlap_at_the_later_state():
    s1, s2 = state(5, 8), state(7, 9)
    (d,) = diags(scene(LIGHT, obj("a", ir.Sphere(1), s1, s2)))
    assert (d.code, d.span) == ("E302", s2.span)
    assert f"line {s1.span.start.line + 1}" in d.message


def test_touching_states_of_positive_length_are_fine():
    assert diags(scene(LIGHT, obj("a", ir.Sphere(1), state(5, 7), state(7, 9), state(9, 9.5)))) == []


@pytest.mark.parametrize("pair", [((5, 7), (7, 7)), ((7, 7), (7, 9)), ((7, 7), (7, 7)), ((0, 5), (0, 5))])
def test_e302_two_states_at_one_instant(pair):
    s1, s2 = state(*pair[0]), state(*pair[1])
    (d,) = diags(scene(LIGHT, obj("a", ir.Sphere(1), s1, s2)))
    assert (d.code, d.span) == ("E302", s2.span)


def test_e302_against_a_long_earlier_state_not_only_the_previous_one():
    long, s2, s3 = state(0, 10), state(2, 3), state(5, 6)
    out = diags(scene(LIGHT, obj("a", ir.Sphere(1), long, s2, s3)))
    assert [(d.code, d.span) for d in out] == [("E302", s2.span), ("E302", s3.span)]


def test_e303_one_diagnostic_for_one_misplaced_state():
    s = [state(0, 0), state(10, 10), state(5, 7), state(12, 12)]
    out = diags(scene(LIGHT, obj("a", ir.Sphere(1), *s)))
    assert [(d.code, d.span) for d in out] == [("E303", s[2].span)]


def test_time_checks_apply_to_surface_tracks():
    s1, s2, s3 = (ir.SurfaceState(a, b, span=sp()) for a, b in ((0, 5), (3, 4), (2, 1)))
    out = diags(scene(LIGHT, obj("a", ir.Sphere(1), surface=(s1, s2, s3))))
    assert [(d.code, d.span) for d in out] == [("E302", s2.span), ("E301", s3.span)]
    assert "surface state" in out[0].message


@pytest.mark.parametrize("va,vb,bad", [(-0.5, 1, "va -0.5"), (1, 3.5, "vb 3.5"), (-1, 4, "va -1 and vb 4")])
def test_e305_velocity_outside_the_monotonic_range(va, vb, bad):
    s = state(0, 1, va=va, vb=vb)
    (d,) = diags(scene(LIGHT, obj("a", ir.Sphere(1), s)))
    assert (d.code, d.span) == ("E305", s.span) and bad in d.message


def test_e305_bounds_are_inclusive():
    assert diags(scene(LIGHT, obj("a", ir.Sphere(1), state(0, 1, va=0, vb=3), state(2, 3, va=3, vb=0)))) == []


_S = np.linspace(0.0, 1.0, 401)


@given(st.floats(0, 3), st.floats(0, 3))
@pytest.mark.slow
def test_the_velocity_range_keeps_the_warp_monotonic(m0: float, m1: float):
    lo, hi = checks.VELOCITY_RANGE
    assert lo <= m0 <= hi and lo <= m1 <= hi
    # The engine's warp between two states: slopes vb of the earlier (m0), va of the later (m1).
    assert np.all(np.diff(time_warp(_S, m0, m1)) >= -1e-12)


@pytest.mark.parametrize("m0,m1", [(-0.5, 1), (1, -0.5), (4, 0), (0, 4)])
def test_outside_the_range_the_warp_can_run_backwards(m0: float, m1: float):
    assert np.any(np.diff(time_warp(_S, m0, m1)) < 0)


# --------------------------------------------------------------------------- E403


def test_e403_missing_picture_and_found_picture(tmp_path):
    pic = tmp_path / "wood.png"
    pic.write_bytes(b"\x89PNG")
    ok = ir.SurfaceState(0, 0, kind="picture", picture=str(pic), span=sp())
    missing = ir.SurfaceState(1, 1, kind="picture", picture=str(tmp_path / "nope.png"), span=sp())
    out = diags(scene(LIGHT, obj("a", ir.Sphere(1), surface=(ok, missing))))
    assert [(d.code, d.span) for d in out] == [("E403", missing.span)]
    assert "nope.png" in out[0].message


def test_e403_relative_picture_is_looked_up_beside_the_scene(tmp_path):
    (tmp_path / "tex.png").write_bytes(b"x")
    here = Span.of(str(tmp_path / "s.fdd"), 3, 0, 3, 5)
    found = ir.SurfaceState(0, 0, kind="picture", picture="tex.png", span=here)
    lost = ir.SurfaceState(1, 1, kind="picture", picture="other.png", span=here)
    out = diags(scene(LIGHT, obj("a", ir.Sphere(1), surface=(found, lost))))
    assert [d.code for d in out] == ["E403"] and "other.png" in out[0].message


# --------------------------------------------------------------------------- E404 E405


@pytest.mark.parametrize("geometry,what", [
    (ir.Sphere(0), "sphere radius"), (ir.Sphere(-1), "sphere radius"),
    (ir.Cylinder(1, 0), "cylinder height"), (ir.Cylinder(-2, 1), "cylinder radius"),
    (ir.Plane(0, 1), "plane width"), (ir.Plane(1, -1), "plane depth"),
    (ir.Camera(0, 1), "camera distance"), (ir.Camera(1, -1), "camera magnification"),
    (ir.Light(intensity=-1), "light intensity"), (ir.Light(color=(1, -1, 1)), "light colour"),
    (ir.ParabolaChain(((0, 0, 0), (1, 0, 0)), (0,)), "throw times"),
    (ir.ParabolaChain(((0, 0, 0), (1, 0, 0), (2, 0, 0)), (1,)), "one throw time per arc"),
    (ir.HermiteCurve(((0, 0, 0), (1, 0, 0)), ((1, 0, 0),)), "one tangent per point"),
    (ir.HermiteCurve(((0, 0, 0),), ((1, 0, 0),)), "at least 2 points"),
    (ir.BSplineCurve(((0, 0, 0), (1, 0, 0)), degree=0), "degree"),
    (ir.BSplineCurve(((0, 0, 0),)), "at least 2 points"),
])
def test_e404_sizes_at_the_object_name(geometry: ir.Geometry, what: str):
    o = obj("thing", geometry, state(p=(0, 0, 0)))
    (d,) = diags(scene(LIGHT, o, obj("u", ir.Sphere(1), state(p="thing"))))
    assert (d.code, d.span) == ("E404", o.name_span) and what in d.message


def test_e404_zero_light_intensity_and_high_bspline_degree_are_allowed():
    s = scene(obj("off", ir.Light(intensity=0), state()), obj("b", ir.BSplineCurve(((0, 0, 0), (1, 1, 1)))))
    assert diags(s) == []


def test_e404_surface_values_and_displacement_axis():
    surf = ir.SurfaceState(0, 0, kind="texture", texture="marble", scale=0, span=sp())
    surf2 = ir.SurfaceState(1, 1, exponent=-2, span=sp())
    wheel = ir.Displacement("wheel", (0, 0, 0, 2), span=sp())
    o = obj("a", ir.Sphere(1), state(0, 1, dis=(wheel,)), surface=(surf, surf2))
    out = diags(scene(LIGHT, o))
    assert [(d.code, d.span) for d in out] == [("E404", surf.span), ("E404", surf2.span),
                                               ("E404", wheel.span)]
    assert "scale" in out[0].message and "exponent" in out[1].message and "axis" in out[2].message


@pytest.mark.parametrize("field,value", [("width", 0), ("height", -1), ("spp", 0), ("fps", 0),
                                         ("frames", 0), ("duration", -5)])
def test_e404_settings_at_the_settings_span(field: str, value: float):
    st_ = ir.Settings(span=sp(), **{field: value})
    (d,) = diags(scene(LIGHT, settings=st_))
    assert (d.code, d.span) == ("E404", st_.span) and field in d.message


NAN, INF = math.nan, math.inf


def test_e405_non_finite_numbers_one_per_element_at_the_narrowest_span():
    pos = state(0, 0, p=(NAN, INF, 0))
    times = state(NAN, 1)
    vel = state(2, 3, va=INF)
    dis = ir.Displacement("translation", (1, NAN, 0), span=sp())
    with_dis = state(4, 5, dis=(dis,))
    surf = ir.SurfaceState(0, 0, diffuse=(NAN, 0, 0), span=sp())
    o = obj("a", ir.Sphere(-INF), pos, times, vel, with_dis, surface=(surf,))
    cut = ir.Cut(INF, ref("cam"), sp())
    settings = ir.Settings(fps=NAN, span=sp())
    out = diags(scene(LIGHT, o, obj("cam", ir.Camera()), cuts=(cut,), settings=settings))
    where = [o.name_span, pos.position.span, times.span, vel.span, dis.span, surf.span, cut.span,
             settings.span]
    assert [(d.code, d.span) for d in out] == [("E405", s) for s in sorted(where, key=lambda s: s.start)]


def test_e405_in_curve_points():
    o = obj("c", ir.HermiteCurve(((0, 0, 0), (NAN, 0, 0)), ((1, 0, 0), (1, INF, 0))))
    out = diags(scene(LIGHT, o))
    assert [d.code for d in out] == ["E405", "E405"] and all(d.span == o.name_span for d in out)


# --------------------------------------------------------------------------- warnings


def test_w501_no_light_for_phong_at_the_settings_span():
    settings = ir.Settings(span=sp())
    (d,) = diags(scene(obj("a"), settings=settings))
    assert (d.code, d.severity, d.span) == ("W501", Severity.WARNING, settings.span)


def test_w501_falls_back_to_the_first_statement_and_not_for_wireframe_or_nothing_to_see():
    a = obj("a")
    (d,) = diags(ir.Scene(objects=(a,)))
    assert (d.code, d.span) == ("W501", a.span)
    assert diags(scene(obj("a"), settings=ir.Settings(shading="wireframe", span=sp()))) == []
    assert diags(scene(obj("k", ir.Key(), state()), obj("c", ir.Camera(), state(look="k")))) == []


def test_w502_vertical_look_at_between_static_points():
    k = obj("top", ir.Key(), state(p=(1, 2, 9)))
    c = obj("cam", ir.Camera(), state(0, 5, p=(1, 2, 3), look="top"))
    (d,) = diags(scene(LIGHT, k, c))
    assert (d.code, d.span) == ("W502", c.track[0].look_at.span) and "straight up" in d.message


def test_w502_static_position_by_reference_and_aiming_at_the_parent():
    base = obj("base", ir.Key(), state(p=(0, 0, 0)))
    k = obj("k", ir.Key(), state(p=(0, 0, 4)), parent="base")
    c = obj("cam", ir.Camera(), state(p="k", look="base"), parent="base")
    (d,) = diags(scene(LIGHT, base, k, c))
    assert d.code == "W502" and "straight down" in d.message


def test_w502_positioned_at_its_target():
    ball = obj("ball", ir.Sphere(1), state(0, 1, p=(0, 0, 0)), state(5, 5, p=(3, 1, 0)))
    c = obj("cam", ir.Camera(), state(2, 3, p="ball", look="ball"))
    (d,) = diags(scene(LIGHT, ball, c))
    assert d.code == "W502" and "same point" not in d.message and "undefined" in d.message


def test_w502_vertical_path_derivative():
    up = obj("up", ir.ParabolaChain(((1, 1, 0), (1, 1, 0)), (2,)))
    c = obj("c", ir.Camera(), state(0, 2, p="up", look="up", manner="derivative"))
    (d,) = diags(scene(LIGHT, up, c))
    assert (d.code, d.span) == ("W502", c.track[0].look_at.span)


@pytest.mark.parametrize("case", ["moving", "other_parent", "displaced", "slanted", "rotated_path",
                                  "later_target", "slanted_path"])
def test_w502_only_where_it_can_be_proved(case: str):
    parent = obj("arm", ir.Key(), state(p=(0, 0, 0)))
    target = obj("top", ir.Key(), state(p=(0, 0, 9)), parent="arm" if case == "other_parent" else None)
    if case == "moving":
        target = obj("top", ir.Key(), state(0, 0, p=(0, 0, 9)), state(5, 5, p=(1, 0, 9)))
    if case == "later_target":
        target = obj("top", ir.Key(), state(3, 3, p=(0, 0, 9)))
    look = state(0, 1, p=(0, 0, 1), look="top")
    if case == "displaced":
        shift = ir.Displacement("translation", (1, 0, 0), span=sp())
        look = state(0, 1, p=(0, 0, 1), look="top", dis=(shift,))
    if case == "slanted":
        look = state(0, 1, p=(0, 0.001, 1), look="top")
    cam = obj("cam", ir.Camera(), look)
    path_track = (state(look="arm"),) if case == "rotated_path" else ()
    points = ((0, 0, 0), (0.5, 0, 3)) if case == "slanted_path" else ((0, 0, 0), (0, 0, 3))
    path = obj("path", ir.BSplineCurve(points), *path_track)
    rider = obj("rider", ir.Sphere(1), state(0, 1, p="path", look="path", manner="derivative"))
    out = diags(scene(LIGHT, parent, target, cam, path, rider, obj("u", ir.Key(), state(p="arm"))), "W502")
    if case in ("rotated_path", "slanted_path"):
        assert [d.span for d in out] == [cam.track[0].look_at.span]
    elif case in ("moving", "other_parent", "displaced", "slanted", "later_target"):
        assert [d.span for d in out] == [rider.track[0].look_at.span]


def test_w503_state_after_the_end():
    late, last = state(12, 13), state(10, 10)
    surf = ir.SurfaceState(11, 11, span=sp())
    s = scene(LIGHT, obj("a", ir.Sphere(1), last, late, surface=(surf,)),
              settings=ir.Settings(duration=10, span=sp()))
    out = diags(s)
    assert [(d.code, d.span) for d in out] == [("W503", late.span), ("W503", surf.span)]


def test_w504_unused_key_at_its_name():
    unused, used_p, used_parent, used_cut = (obj(n, ir.Key(), state()) for n in ("k0", "k1", "k2", "k3"))
    selfish = obj("k4", ir.Key(), state(look="k4"))
    users = obj("u", ir.Sphere(1), state(p="k1"), parent="k2")
    cut = ir.Cut(0, ref("k3"), sp())
    s = scene(LIGHT, unused, used_p, used_parent, used_cut, selfish, users, cuts=(cut,))
    out = diags(s, "W504")
    assert [d.span for d in out] == [unused.name_span, selfish.name_span]
