"""Every restore and interpolation case of the positioning algorithm (thesis Tables 2.1-2.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fdd_engine.space import at
from fdd_engine.time import evaluate_frame, evaluate_frames
from fdd_engine.time.track import EPSILON, F
from fdd_lang import ir


def P(x: float, y: float, z: float) -> ir.PointPosition:
    return ir.PointPosition((float(x), float(y), float(z)))


def R(name: str) -> ir.RefPosition:
    return ir.RefPosition(ir.Ref(name))


def D(kind: str, *params: float) -> ir.Displacement:
    return ir.Displacement(kind, tuple(float(p) for p in params))  # type: ignore[arg-type]


def S(ta: float, tb: float, interp: str = "C1", **kw: object) -> ir.ATState:
    return ir.ATState(float(ta), float(tb), interp, **kw)  # type: ignore[arg-type]


def obj(name: str, *states: ir.ATState, geometry: ir.Geometry | None = None,
        parent: str | None = None) -> ir.Object:
    return ir.Object(name, geometry if geometry is not None else ir.Sphere(1.0),
                     parent=ir.Ref(parent) if parent else None, track=tuple(states))


def world(scene: ir.Scene, name: str, t: float) -> np.ndarray:
    f = evaluate_frame(scene, t)
    (o,) = [o for o in f.objects if o.obj.name == name]
    assert o.exists
    return o.world


def exists(scene: ir.Scene, name: str, t: float) -> bool:
    f = evaluate_frame(scene, t)
    return next(o.exists for o in f.objects if o.obj.name == name)


def hermite(p0, m0, p1, m1, s):
    p0, m0, p1, m1 = (np.asarray(v, dtype=float) for v in (p0, m0, p1, m1))
    return ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * m0 + (-2 * s**3 + 3 * s**2) * p1
            + (s**3 - s**2) * m1)


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


# --------------------------------------------------------------------------- existence


def test_before_the_first_state_the_object_does_not_exist():
    scene = ir.Scene(objects=(obj("a", S(2, 3, position=P(1, 2, 3))),))
    assert not exists(scene, "a", 1.999)
    assert exists(scene, "a", 2.0)


def test_children_of_an_object_that_does_not_exist_do_not_exist():
    scene = ir.Scene(objects=(obj("p", S(5, 5, position=P(0, 0, 1))),
                              obj("c", S(0, 0, position=P(1, 0, 0)), parent="p")))
    assert not exists(scene, "c", 4.0)
    np.testing.assert_allclose(world(scene, "c", 6.0)[:3, 3], [1, 0, 1])


def test_a_reference_that_does_not_exist_yet_makes_the_object_not_exist():
    scene = ir.Scene(objects=(obj("k", S(3, 3, position=P(1, 1, 1)), geometry=ir.Key()),
                              obj("a", S(0, 10, position=R("k")))))
    assert not exists(scene, "a", 2.0)
    assert exists(scene, "a", 3.0)


def test_an_object_without_a_track_rests_at_its_parent_origin():
    scene = ir.Scene(objects=(obj("p", S(0, 0, position=P(1, 2, 3))), obj("c", parent="p")))
    np.testing.assert_allclose(world(scene, "c", 7.0), at.translation([1, 2, 3]))


# --------------------------------------------------------------------------- restore cases (Table 2.1)


def test_restore_point_position_is_a_pure_translation():
    scene = ir.Scene(objects=(obj("a", S(2, 4, position=P(1, 2, 3))),))
    np.testing.assert_allclose(world(scene, "a", 3.0), at.translation([1, 2, 3]), atol=1e-15)


def test_restore_key_reference_lends_the_whole_frame_expressed_in_the_parent():
    key = obj("k", S(0, 0, position=P(4, 0, 0), displacements=(D("rotate", 0, 0, 1, 90),)), geometry=ir.Key())
    parent = obj("p", S(0, 0, position=P(0, 0, 5), displacements=(D("rotate", 1, 0, 0, 30),)))
    child = obj("c", S(0, 10, position=R("k")), parent="p")
    scene = ir.Scene(objects=(key, parent, child))
    np.testing.assert_allclose(world(scene, "c", 1.0), world(scene, "k", 1.0), atol=1e-12)
    np.testing.assert_allclose(world(scene, "k", 1.0)[:3, :3], rot_z(math.pi / 2), atol=1e-12)


def test_restore_reference_to_an_ordinary_object_takes_only_its_origin():
    spinner = obj("s", S(0, 10, position=P(1, 2, 3), displacements=(D("wheel", 0, 0, 1, 0.3),)))
    scene = ir.Scene(objects=(spinner, obj("a", S(0, 10, position=R("s")))))
    w = world(scene, "a", 1.3)
    np.testing.assert_allclose(w[:3, 3], [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(w[:3, :3], np.eye(3), atol=1e-15)
    assert not np.allclose(world(scene, "s", 1.3)[:3, :3], np.eye(3))


def test_restore_path_reference_follows_the_curve_over_the_state():
    curve = obj("c", S(0, 0, position=P(0, 1, 0)), geometry=ir.BSplineCurve(((0, 0, 0), (4, 0, 0)), 1))
    scene = ir.Scene(objects=(curve, obj("a", S(2, 6, position=R("c")))))
    for t in (2.0, 3.0, 5.0, 6.0):
        np.testing.assert_allclose(world(scene, "a", t)[:3, 3], [t - 2.0, 1, 0], atol=1e-12)


def test_restore_zero_length_path_state_sits_at_the_curve_end():
    curve = obj("c", S(0, 0, position=P(0, 0, 0)), geometry=ir.BSplineCurve(((0, 0, 0), (4, 0, 0)), 1))
    scene = ir.Scene(objects=(curve, obj("a", S(3, 3, position=R("c")))))
    np.testing.assert_allclose(world(scene, "a", 3.0)[:3, 3], [4, 0, 0], atol=1e-12)


def test_restore_without_position_and_without_absolute_bounds_is_identity_plus_displacements():
    scene = ir.Scene(objects=(obj("a", S(0, 2, displacements=(D("translation", 1, 0, 0),))),))
    np.testing.assert_allclose(world(scene, "a", 1.0), at.translation([0.5, 0, 0]), atol=1e-15)
    np.testing.assert_allclose(world(scene, "a", 2.0), at.translation([1.0, 0, 0]), atol=1e-15)


def test_restore_without_position_after_the_last_absolute_state_holds_it():
    scene = ir.Scene(objects=(obj("a", S(0, 0, position=P(1, 1, 1)),
                                  S(2, 4, displacements=(D("translation", 0, 0, 2),))),))
    np.testing.assert_allclose(world(scene, "a", 3.0)[:3, 3], [1, 1, 2], atol=1e-15)


def test_restore_without_position_between_absolute_bounds_interpolates_them():
    # aL at 0 and aR at 10 are both zero length: (2.14) gives v0 = F (a1 - a0) / gap, (2.16) v1 = v0.
    scene = ir.Scene(objects=(obj("a", S(0, 0, position=P(0, 0, 0)), S(4, 6),
                                  S(10, 10, position=P(10, 0, 0))),))
    m = F * np.array([10.0, 0, 0])  # tangent = velocity * gap = F * chord
    for t in (4.0, 5.0, 6.0):
        expected = hermite([0, 0, 0], m, [10, 0, 0], m, t / 10.0)
        np.testing.assert_allclose(world(scene, "a", t)[:3, 3], expected, atol=1e-12)


@pytest.mark.slow
def test_thesis_demo_key_times():
    sphere = obj("sphere_1", S(0, 0, position=P(3, 0, 1)), S(5, 7, displacements=(D("salto", 1, 0, 0, 1),)),
                 S(10, 10, position=P(1, 5, 1)))
    scene = ir.Scene(objects=(sphere,))
    np.testing.assert_allclose(world(scene, "sphere_1", 0.0), at.translation([3, 0, 1]), atol=1e-12)
    np.testing.assert_allclose(world(scene, "sphere_1", 10.0), at.translation([1, 5, 1]), atol=1e-12)
    chord = np.array([1.0, 5, 1]) - [3, 0, 1]
    for t in (5.0, 6.0, 7.0):  # inside the salto: the chord's Hermite, rotated about x
        w = world(scene, "sphere_1", t)
        expected = hermite([3, 0, 1], F * chord, [1, 5, 1], F * chord, t / 10)
        np.testing.assert_allclose(w[:3, 3], expected, atol=1e-12)
    # half-way through the salto: smoothstep(0.5) = 0.5 -> half a turn about x
    np.testing.assert_allclose(world(scene, "sphere_1", 6.0)[:3, :3], np.diag([1.0, -1, -1]), atol=1e-12)
    for t in (0.0, 5.0, 7.0, 10.0):  # the salto is the identity at both ends of its state
        np.testing.assert_allclose(world(scene, "sphere_1", t)[:3, :3], np.eye(3), atol=1e-12)
    for t in (1.0, 4.9, 7.1, 9.0):
        # Between states the orientation follows the (2.13) finite-difference angular velocity of the
        # salto's start, which is small but not zero (smoothstep over EPSILON * dta): nearly identity.
        b = world(scene, "sphere_1", t)[:3, :3]
        assert 0 < np.max(np.abs(b - np.eye(3))) < 1e-2


# --------------------------------------------------------------------------- displacements


def test_wheel_turns_twice_per_second_about_z_with_the_right_hand_rule():
    wheel = D("wheel", 0, 0, 1, 2)
    scene = ir.Scene(objects=(obj("a", S(1, 11, position=P(0, 0, 0), displacements=(wheel,))),))
    x_after_quarter_turn = world(scene, "a", 1.0 + 1 / 8)[:3, 0]
    np.testing.assert_allclose(x_after_quarter_turn, [0, 1, 0], atol=1e-12)
    for t in (1.0, 1.3, 2.77, 10.9):
        np.testing.assert_allclose(world(scene, "a", t)[:3, :3], rot_z(4 * math.pi * (t - 1)), atol=1e-12)


def test_salto_is_eased_and_identity_at_both_ends():
    salto = D("salto", 0, 0, 1, 2)
    scene = ir.Scene(objects=(obj("a", S(0, 4, position=P(0, 0, 0), displacements=(salto,))),))
    for t, u in ((0.0, 0.0), (1.0, 0.25), (2.0, 0.5), (4.0, 1.0)):
        angle = 2 * math.pi * 2 * (3 * u**2 - 2 * u**3)
        np.testing.assert_allclose(world(scene, "a", t)[:3, :3], rot_z(angle), atol=1e-12)


def test_displacements_apply_last_written_first():
    def origin(*ds: ir.Displacement) -> np.ndarray:
        scene = ir.Scene(objects=(obj("a", S(0, 0, position=P(0, 0, 0), displacements=ds)),))
        return world(scene, "a", 0.0)[:3, 3]

    rot, move = D("rotate", 0, 0, 1, 90), D("translation", 1, 0, 0)
    # abs . D1 . D2: with D1 = rotate, D2 = translate, the translation happens in the rotated CS.
    np.testing.assert_allclose(origin(rot, move), [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(origin(move, rot), [1, 0, 0], atol=1e-12)


def test_displacements_act_after_the_absolute_part_in_its_cs():
    key = obj("k", S(0, 0, position=P(5, 0, 0), displacements=(D("rotate", 0, 0, 1, 90),)), geometry=ir.Key())
    a = obj("a", S(0, 0, position=R("k"), displacements=(D("translation", 1, 0, 0),)))
    scene = ir.Scene(objects=(key, a))
    np.testing.assert_allclose(world(scene, "a", 0.0)[:3, 3], [5, 1, 0], atol=1e-12)


# --------------------------------------------------------------------------- interpolation (Tables 2.2, 2.3)


def test_after_the_last_state_the_end_of_the_state_is_held():
    wheel = D("wheel", 0, 0, 1, 0.125)
    scene = ir.Scene(objects=(obj("a", S(0, 2, position=P(1, 0, 0), displacements=(wheel,))),))
    held = world(scene, "a", 2.0)
    np.testing.assert_allclose(held[:3, :3], rot_z(math.pi / 2), atol=1e-12)
    np.testing.assert_allclose(world(scene, "a", 50.0), held, atol=1e-15)


def test_c0_is_linear_in_time_between_states():
    scene = ir.Scene(objects=(obj("a", S(0, 1, "C0", position=P(0, 0, 0)), S(3, 4, position=P(4, 2, 0))),))
    for t in (1.5, 2.0, 2.75):
        np.testing.assert_allclose(world(scene, "a", t)[:3, 3], (t - 1) / 2 * np.array([4, 2, 0]), atol=1e-12)


def test_c0_rotation_is_the_geodesic():
    k0 = obj("k0", S(0, 0, position=P(0, 0, 0)), geometry=ir.Key())
    turn = D("rotate", 0, 0, 1, 120)
    k1 = obj("k1", S(0, 0, position=P(0, 0, 0), displacements=(turn,)), geometry=ir.Key())
    scene = ir.Scene(objects=(k0, k1, obj("a", S(0, 0, "C0", position=R("k0")), S(4, 4, position=R("k1")))))
    for t in (1.0, 2.0, 3.0):
        np.testing.assert_allclose(world(scene, "a", t)[:3, :3], rot_z(math.radians(120) * t / 4), atol=1e-12)


def test_c1_uses_finite_difference_velocities_of_both_states():
    # (2.12)/(2.13): a translation displacement moves at constant velocity, so the differences are exact.
    a = obj("a", S(0, 2, position=P(0, 0, 0), displacements=(D("translation", 2, 0, 0),)),
            S(4, 6, position=P(10, 0, 0), displacements=(D("translation", 0, 4, 0),)))
    scene = ir.Scene(objects=(a,))
    v0, v1, gap = np.array([1.0, 0, 0]), np.array([0, 2.0, 0]), 2.0
    for t in (2.5, 3.0, 3.9):
        expected = hermite([2, 0, 0], v0 * gap, [10, 0, 0], v1 * gap, (t - 2) / gap)
        np.testing.assert_allclose(world(scene, "a", t)[:3, 3], expected, atol=1e-9)


def test_c1_zero_length_end_state_with_a_next_state_aims_at_it():
    # sa zero length: (2.14); sb zero length with a next state: (2.15).
    a = obj("a", S(0, 0, position=P(0, 0, 0)), S(2, 2, position=P(2, 0, 0)), S(6, 6, position=P(2, 8, 0)))
    scene = ir.Scene(objects=(a,))
    m0 = F * np.array([2.0, 0, 0])  # velocity F * chord / gap, tangent * gap
    m1 = F * np.array([0, 8.0, 0]) / 4 * 2  # velocity F * (next - a1) / gap', times this gap
    for t in (0.5, 1.0, 1.5):
        np.testing.assert_allclose(world(scene, "a", t)[:3, 3], hermite([0, 0, 0], m0, [2, 0, 0], m1, t / 2),
                                   atol=1e-12)


def test_c1_zero_length_end_state_without_next_leaves_as_it_arrived():
    # (2.16): v1 = v0, here v0 from the backward difference inside sa (constant velocity 1 along y).
    a = obj("a", S(0, 2, position=P(0, 0, 0), displacements=(D("translation", 0, 2, 0),)),
            S(5, 5, position=P(3, 2, 0)))
    scene = ir.Scene(objects=(a,))
    v = np.array([0, 1.0, 0])
    for t in (3.0, 4.0):
        expected = hermite([0, 2, 0], v * 3, [3, 2, 0], v * 3, (t - 2) / 3)
        np.testing.assert_allclose(world(scene, "a", t)[:3, 3], expected, atol=1e-9)


def test_c1_trajectory_is_c1_in_time_at_both_borders():
    a = obj("a", S(0, 2, position=P(0, 0, 0), displacements=(D("translation", 2, 0, 0),)),
            S(4, 6, position=P(10, 0, 0), displacements=(D("translation", 0, 4, 0),)))
    scene = ir.Scene(objects=(a,))
    h = 1e-6
    for border in (2.0, 4.0):
        fr = evaluate_frames(scene, np.array([border - h, border, border + h]))
        p = fr.world[:, 0, :3, 3]
        np.testing.assert_allclose((p[1] - p[0]) / h, (p[2] - p[1]) / h, atol=1e-4)


def test_velocities_warp_time_between_states():
    def at_quarter(va: float, vb: float) -> np.ndarray:
        a = obj("a", ir.ATState(0, 0, "C0", position=P(0, 0, 0), vb=vb),
                ir.ATState(4, 4, "C0", position=P(4, 0, 0), va=va))
        return world(ir.Scene(objects=(a,)), "a", 1.0)[:3, 3]

    np.testing.assert_allclose(at_quarter(1, 1), [1, 0, 0], atol=1e-12)  # identity warp
    s = 0.25
    eased = -2 * s**3 + 3 * s**2  # slopes 0 at both ends: smoothstep
    np.testing.assert_allclose(at_quarter(0, 0), [4 * eased, 0, 0], atol=1e-12)
    fast_start = (-2 * s**3 + 3 * s**2) + 2 * (s**3 - 2 * s**2 + s)  # leave at twice the speed, arrive at 0
    np.testing.assert_allclose(at_quarter(0, 2), [4 * fast_start, 0, 0], atol=1e-12)


def test_finite_difference_step_is_a_thousandth_of_the_state():
    # The state follows an eased curve whose true end velocity is 0; (2.12) sees the backward
    # difference over EPSILON * dta instead, and (2.16) carries it to the far end.
    curve = obj("c", S(0, 0, position=P(0, 0, 0)),
                geometry=ir.HermiteCurve(((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 0, 0))))
    a = obj("a", S(0, 1, position=R("c")), S(3, 3, position=P(3, 0, 0)))
    scene = ir.Scene(objects=(curve, a))
    e = 1e-3
    before = 3 * (1 - e) ** 2 - 2 * (1 - e) ** 3
    v0 = np.array([(1 - before) / e, 0, 0])
    m = v0 * 2
    np.testing.assert_allclose(world(scene, "a", 2.0)[:3, 3], hermite([1, 0, 0], m, [3, 0, 0], m, 0.5),
                               atol=1e-9)
    assert EPSILON == e


# --------------------------------------------------------------------------- orientation (look-at)


def _target_checks(b: np.ndarray, towards: np.ndarray, up: np.ndarray) -> None:
    np.testing.assert_allclose(b[:, 0], towards / np.linalg.norm(towards), atol=1e-9)
    np.testing.assert_allclose(b.T @ b, np.eye(3), atol=1e-12)
    assert np.linalg.det(b) == pytest.approx(1.0)
    # B[2] lies in the vertical plane through B[0] and points up
    assert abs(np.dot(b[:, 2], np.cross(b[:, 0], up))) < 1e-12
    assert np.dot(b[:, 2], up) > 0


def test_look_at_target_points_b0_at_the_target_with_b2_in_the_vertical_plane():
    key = obj("k", S(0, 0, position=P(3, 4, 5)), geometry=ir.Key())
    cam = obj("cam", S(0, 10, position=P(1, -1, 0), look_at=ir.LookAt(ir.Ref("k"))), geometry=ir.Camera())
    scene = ir.Scene(objects=(key, cam))
    w = world(scene, "cam", 2.0)
    _target_checks(w[:3, :3], np.array([2.0, 5, 5]), np.array([0, 0, 1.0]))
    np.testing.assert_allclose(w[:3, 3], [1, -1, 0])


def test_look_at_up_is_the_parent_z_axis():
    parent = obj("p", S(0, 0, position=P(0, 0, 0), displacements=(D("rotate", 1, 0, 0, 30),)))
    key = obj("k", S(0, 0, position=P(3, 4, 5)), geometry=ir.Key())
    cam = obj("cam", S(0, 10, position=P(1, 0, 0), look_at=ir.LookAt(ir.Ref("k"))), parent="p")
    scene = ir.Scene(objects=(parent, key, cam))
    w = world(scene, "cam", 1.0)
    parent_z = world(scene, "p", 1.0)[:3, 2]
    _target_checks(w[:3, :3], np.array([3.0, 4, 5]) - w[:3, 3], parent_z)


def test_look_at_target_that_moves_is_followed():
    mover = obj("m", S(0, 10, position=P(0, 5, 0), displacements=(D("translation", 10, 0, 0),)))
    cam = obj("cam", S(0, 10, position=P(0, 0, 0), look_at=ir.LookAt(ir.Ref("m"))))
    scene = ir.Scene(objects=(mover, cam))
    for t in (0.0, 3.0, 7.0):
        _target_checks(world(scene, "cam", t)[:3, :3], np.array([t, 5.0, 0]), np.array([0, 0, 1.0]))


def test_look_at_derivative_of_a_path_is_the_tangent():
    curve = obj("c", S(0, 0, position=P(0, 0, 0), displacements=(D("rotate", 0, 0, 1, 90),)),
                geometry=ir.HermiteCurve(((0, 0, 0), (4, 0, 2)), ((4, 0, 0), (4, 0, 0))))
    rider = obj("r", S(0, 4, position=R("c"), look_at=ir.LookAt(ir.Ref("c"), "derivative")))
    scene = ir.Scene(objects=(curve, rider))
    for t in (0.0, 1.0, 2.5):
        s = t / 4
        m0 = m1 = np.array([4.0, 0, 0])
        p1 = np.array([4.0, 0, 2])
        d_local = (3 * s * s - 4 * s + 1) * m0 + (-6 * s * s + 6 * s) * p1 + (3 * s * s - 2 * s) * m1
        d_world = rot_z(math.pi / 2) @ d_local
        _target_checks(world(scene, "r", t)[:3, :3], d_world, np.array([0, 0, 1.0]))


def test_look_at_derivative_of_a_moving_object_is_its_velocity_direction():
    mover = obj("m", S(0, 10, position=P(0, 0, 0), displacements=(D("translation", 0, 10, 5),)))
    rider = obj("r", S(0, 10, position=R("m"), look_at=ir.LookAt(ir.Ref("m"), "derivative")))
    scene = ir.Scene(objects=(mover, rider))
    _target_checks(world(scene, "r", 4.0)[:3, :3], np.array([0, 10.0, 5]), np.array([0, 0, 1.0]))


@pytest.mark.parametrize(("dz", "b2"), [(5.0, [-1, 0, 0]), (-5.0, [1, 0, 0])])
def test_vertical_look_at_falls_back_to_the_parent_x_axis(dz: float, b2: list[float]):
    key = obj("k", S(0, 0, position=P(0, 0, dz)), geometry=ir.Key())
    cam = obj("cam", S(0, 1, position=P(0, 0, 0), look_at=ir.LookAt(ir.Ref("k"))))
    b = world(ir.Scene(objects=(key, cam)), "cam", 0.5)[:3, :3]
    np.testing.assert_allclose(b[:, 0], [0, 0, math.copysign(1, dz)], atol=1e-15)
    np.testing.assert_allclose(b[:, 2], b2, atol=1e-15)
    np.testing.assert_allclose(b.T @ b, np.eye(3), atol=1e-15)
    assert np.linalg.det(b) == pytest.approx(1.0)


def test_vertical_fallback_continues_a_tilt_along_x():
    # Looking along +x and tilting up to the vertical, B[2] turns from +z towards -x: the fallback's choice.
    key = obj("k", S(0, 0, position=P(1e-3, 0, 5)), geometry=ir.Key())
    cam = obj("cam", S(0, 1, position=P(0, 0, 0), look_at=ir.LookAt(ir.Ref("k"))))
    near = world(ir.Scene(objects=(key, cam)), "cam", 0.5)[:3, 2]
    np.testing.assert_allclose(near, [-1, 0, 0], atol=1e-3)


# --------------------------------------------------------------------------- the thesis's CS example


def test_the_runx_hierarchy_as_a_scene_gives_the_thesis_coordinates():
    """§1.5 / B.1.4.1 (figure 1.5) as parented objects: b1 at (0,0,2) under ab; b2 at (-1,2,0) under
    b1, turned by 45 degrees about z; a1 at (1,1,1) under ab; a2 at (0,2,1) under a1, turned by 90.
    The point (0,1,0) of a2 expressed in b2 is (sqrt 2, 0, 0); in ab it is (0, 3, 2)."""
    scene = ir.Scene(objects=(
        obj("ab", S(0, 0, position=P(0, 0, 0)), geometry=ir.Key()),
        obj("b1", S(0, 0, position=P(0, 0, 2)), geometry=ir.Key(), parent="ab"),
        obj("b2", S(0, 0, position=P(-1, 2, 0), displacements=(D("rotate", 0, 0, 1, 45),)),
            geometry=ir.Key(), parent="b1"),
        obj("a1", S(0, 0, position=P(1, 1, 1)), geometry=ir.Key(), parent="ab"),
        obj("a2", S(0, 0, position=P(0, 2, 1), displacements=(D("rotate", 0, 0, 1, 90),)),
            geometry=ir.Key(), parent="a1"),
    ))
    fr = evaluate_frames(scene, np.array([0.0, 3.0]))
    w = {n: fr.world[:, fr.index(n)] for n in fr.names}
    point = np.broadcast_to([0.0, 1.0, 0.0], (2, 1, 3))
    np.testing.assert_allclose(at.apply_points(at.invert(w["b2"]) @ w["a2"], point),
                               [[[math.sqrt(2), 0, 0]]] * 2, atol=1e-15)
    np.testing.assert_allclose(at.apply_points(w["a2"], point), [[[0, 3, 2]]] * 2, atol=1e-15)


# --------------------------------------------------------------------------- chains


@pytest.mark.slow
def test_a_deep_positioning_chain_is_exact_and_fast_enough_to_run():
    objs = [obj("o0", S(0, 0, position=P(0, 0, 0)), S(4, 4, position=P(2, 0, 0)))]
    for k in range(1, 40):
        objs.append(obj(f"o{k}", S(0, 0, position=R(f"o{k - 1}"), displacements=(D("translation", 0, 0, 1),)),
                        S(1, 3, position=R(f"o{k - 1}"), displacements=(D("translation", 0, 0, 1),))))
    scene = ir.Scene(objects=tuple(objs))
    fr = evaluate_frames(scene, np.array([0.0, 0.5, 3.0, 3.5]))
    base = fr.world[:, 0, :3, 3]
    for k in (1, 10, 39):  # exact at the ends of states (the translation is complete at t = 3)
        off = fr.world[:, k, :3, 3] - base
        np.testing.assert_allclose(off[[0, 2]], [[0, 0, k], [0, 0, k]], atol=1e-9)


# --------------------------------------------------------------------------- unevaluable scenes


def test_unevaluable_scenes_raise_clear_errors():
    from fdd_engine.time import EvalError

    ghost = ir.Scene(objects=(obj("a", S(0, 0, position=R("ghost"))),))
    with pytest.raises(EvalError, match="ghost"):
        evaluate_frame(ghost, 0.0)
    loop = ir.Scene(objects=(obj("a", S(0, 0, position=R("b"))), obj("b", S(0, 0, position=R("a")))))
    with pytest.raises(EvalError, match="cycle"):
        evaluate_frame(loop, 0.0)
    short = ir.Scene(objects=(obj("a", S(0, 1, displacements=(D("wheel", 0, 0, 1),))),))
    with pytest.raises(EvalError, match="wheel"):
        evaluate_frame(short, 0.5)
    with pytest.raises(EvalError, match="finite"):
        evaluate_frames(ir.Scene(objects=(obj("a", S(0, 0)),)), np.array([0.0, np.nan]))


def test_work_grows_linearly_with_chain_depth(monkeypatch: pytest.MonkeyPatch):
    """Each (object, state) is restored once per evaluation, however deep the chain: the thesis's
    recursion would restore link k about 4^k times."""
    from fdd_engine.time import positioning

    calls = {"n": 0}
    original = positioning._GroupEval.restore

    def counting(self, i, t):
        calls["n"] += 1
        return original(self, i, t)

    monkeypatch.setattr(positioning._GroupEval, "restore", counting)

    def restores(depth: int) -> int:
        objs = [obj("o0", S(0, 0, position=P(0, 0, 0)), S(4, 4, position=P(2, 0, 0)))]
        lift = (D("translation", 0, 0, 1),)
        for k in range(1, depth + 1):
            prev = R(f"o{k - 1}")
            objs.append(obj(f"o{k}", S(0, 1, position=prev, displacements=lift), S(2, 3, position=prev)))
        calls["n"] = 0
        evaluate_frames(ir.Scene(objects=tuple(objs)), np.linspace(0, 5, 50))
        return calls["n"]

    small, large = restores(8), restores(16)
    assert large <= 2 * small + 4
    assert large == 2 * 16 + 2  # exactly one restore per state, the two of the root included


def test_unique_times_is_np_unique_bit_for_bit() -> None:
    """positioning.unique_times replaces np.unique on the render path (which imports numpy.ma): the
    same values, the same order, the same sign of a zero kept from a run of 0.0 and -0.0."""
    import numpy as np

    from fdd_engine.time.positioning import unique_times

    rng = np.random.default_rng(3)
    for n in (0, 1, 2, 7, 64, 5000):
        a = np.round(rng.uniform(-3, 3, n), 1)
        a[: n // 3] = 0.0
        a[n // 3: n // 2] = -0.0
        rng.shuffle(a)
        assert unique_times(a).tobytes() == np.unique(a).tobytes()


def test_fddc_render_does_not_import_numpy_ma(tmp_path) -> None:
    import subprocess
    import sys

    src = tmp_path / "s.fdd"
    src.write_text("light lamp at (0, -4, 4)\n"
                   "sphere ball radius 1 { track { at 0: p (0, 0, 0) at 2: p (1, 0, 0) } }\n"
                   "camera cam { track { at 0: p (-6, 0, 1) l ball target } }\n")
    code = ("import sys; from fdd_engine.cli import main; sys.argv = ['fddc', 'render', sys.argv[1], '-o', "
            "sys.argv[2], '--time', '1', '--size', '32x24']\ntry:\n    main()\nfinally:\n"
            "    print('numpy.ma' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code, str(src), str(tmp_path / "s.png")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "False"
