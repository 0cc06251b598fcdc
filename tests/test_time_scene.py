"""Scene-level evaluation: cut list, default camera, ambient, duration, frame sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fdd_engine.space import at
from fdd_engine.time import (
    DEFAULT_AMBIENT,
    active_camera,
    evaluate_frame,
    evaluate_frame_states,
    evaluate_frames,
    frame_times,
    scene_duration,
)
from fdd_engine.time.context import EvalError
from fdd_lang import ir


def _still(name: str, geometry: ir.Geometry, x: float, y: float, z: float, ta: float = 0.0) -> ir.Object:
    return ir.Object(name, geometry, track=(ir.ATState(ta, ta, position=ir.PointPosition((x, y, z))),))


CAMS = tuple(_still(f"c{i + 1}", ir.Camera(), i, 0, 0) for i in range(3))


def test_cut_list_picks_the_last_cut_at_or_before_t():
    scene = ir.Scene(objects=CAMS, cuts=(ir.Cut(2.0, ir.Ref("c2")), ir.Cut(5.0, ir.Ref("c3"))))
    assert active_camera(scene, 0.0) == "c2"  # before the first cut: the first cut's camera
    assert active_camera(scene, 2.0) == "c2"
    assert active_camera(scene, 4.99) == "c2"
    assert active_camera(scene, 5.0) == "c3"
    assert evaluate_frame(scene, 6.0).camera.obj.name == "c3"


def test_without_cuts_the_first_declared_camera_is_active():
    scene = ir.Scene(objects=(_still("ball", ir.Sphere(1.0), 0, 0, 0), *CAMS[1:]))
    assert active_camera(scene, 3.0) == "c2"
    frame = evaluate_frame(scene, 3.0)
    assert frame.camera.obj.name == "c2"
    np.testing.assert_allclose(frame.camera.world[:3, 3], [1, 0, 0])


def test_a_cut_to_an_undefined_camera_is_an_evaluation_error():
    scene = ir.Scene(objects=CAMS[:1], cuts=(ir.Cut(0.0, ir.Ref("nope")),))
    with pytest.raises(EvalError, match="nope"):
        evaluate_frame(scene, 0.0)


def _project(cam: np.ndarray, distance: float, magnification: float, p: np.ndarray) -> tuple[float, float]:
    """The fixed camera model: eye at (-d, 0, 0), view plane x = 0; returns (y, z) on the view plane
    scaled so that the visible window is [-aspect, aspect] x [-1, 1]."""
    q = at.apply_points(at.invert(cam), p[None])[0]
    assert q[0] > -distance  # in front of the eye
    k = distance / (q[0] + distance)
    return q[1] * k * magnification, q[2] * k * magnification


def test_scene_without_camera_gets_a_default_camera_framing_everything():
    ball = ir.Object("ball", ir.Sphere(0.5), track=(
        ir.ATState(0, 0, position=ir.PointPosition((0, 0, 0))),
        ir.ATState(10, 10, position=ir.PointPosition((6, 3, 2)))))
    floor = _still("floor", ir.Plane(8, 8), 2, 1, 0)
    scene = ir.Scene(objects=(ball, floor), settings=ir.Settings(width=320, height=240))
    frame = evaluate_frame(scene, 4.0)
    cam = frame.camera
    assert cam.obj.name == "default_camera" and isinstance(cam.obj.geometry, ir.Camera)
    assert cam.exists
    assert np.all(at.is_rigid(cam.world))
    assert cam.world[2, 2] > 0  # upright: camera z has a positive world z component
    assert abs(cam.world[2, 1]) < 1e-12  # no roll: camera y is horizontal
    g = cam.obj.geometry
    aspect = 320 / 240
    corners = [np.array([x, y, 0.0]) for x in (-2, 6) for y in (-3, 5)]
    path = [np.array([6, 3, 2]) * s for s in np.linspace(0, 1, 11)]
    for p in corners + path:
        y, z = _project(cam.world, g.distance, g.magnification, p)
        assert abs(z) <= 1.0 and abs(y) <= aspect
    # the default camera is the same at every time: it frames the whole duration
    np.testing.assert_allclose(evaluate_frame(scene, 9.0).camera.world, cam.world)
    assert "default_camera" not in [o.obj.name for o in frame.objects]


def test_an_empty_scene_still_has_a_camera_and_ambient():
    frame = evaluate_frame(ir.Scene(), 0.0)
    assert frame.objects == ()
    assert np.all(at.is_rigid(frame.camera.world))
    assert frame.ambient == DEFAULT_AMBIENT


def test_ambient_from_settings():
    scene = ir.Scene(settings=ir.Settings(ambient=(0.3, 0.2, 0.1)))
    assert evaluate_frame(scene, 0.0).ambient == (0.3, 0.2, 0.1)


def test_duration_rules():
    moving = ir.Object("m", ir.Sphere(1.0), track=(ir.ATState(0, 0, position=ir.PointPosition((0, 0, 0))),
                                                   ir.ATState(7, 8, position=ir.PointPosition((1, 0, 0)))))
    assert scene_duration(ir.Scene(objects=(moving,))) == 8.0
    assert scene_duration(ir.Scene(objects=(moving,), settings=ir.Settings(duration=3.0))) == 3.0
    assert scene_duration(ir.Scene(objects=(_still("s", ir.Sphere(1.0), 0, 0, 0),))) == 10.0
    late_surface = ir.Object("s", ir.Sphere(1.0), surface=(ir.SurfaceState(0, 12),))
    assert scene_duration(ir.Scene(objects=(late_surface,))) == 12.0
    assert scene_duration(ir.Scene(objects=CAMS, cuts=(ir.Cut(14.0, ir.Ref("c1")),))) == 14.0


def test_frame_times_cyclic_and_not():
    np.testing.assert_allclose(frame_times(0, 10, 5, cyclic=False), [0, 2.5, 5, 7.5, 10])
    np.testing.assert_allclose(frame_times(0, 10, 5, cyclic=True), [0, 2, 4, 6, 8])  # no repeat of t = 0
    np.testing.assert_allclose(frame_times(3, 9, 1, cyclic=False), [3])
    with pytest.raises(ValueError):
        frame_times(0, 1, 0, cyclic=False)


def _demo_like() -> ir.Scene:
    key = ir.Object("k", ir.Key(), track=(ir.ATState(0, 0, position=ir.PointPosition((0, 4, 1))),
                                          ir.ATState(6, 6, position=ir.PointPosition((4, 4, 3)))))
    ball = ir.Object("ball", ir.Sphere(1.0), track=(
        ir.ATState(0, 0, position=ir.PointPosition((3, 0, 1))),
        ir.ATState(5, 7, displacements=(ir.Displacement("salto", (1.0, 0.0, 0.0, 1.0)),)),
        ir.ATState(10, 10, position=ir.RefPosition(ir.Ref("k")))))
    cam = ir.Object("cam", ir.Camera(2.0, 1.0), track=(
        ir.ATState(0, 10, position=ir.PointPosition((-6, -6, 4)), look_at=ir.LookAt(ir.Ref("ball"))),))
    return ir.Scene(objects=(key, ball, cam))


@pytest.mark.slow
def test_vectorised_frames_equal_frame_by_frame():
    scene = _demo_like()
    times = np.linspace(-1.0, 12.0, 53)
    arrays = evaluate_frames(scene, times)
    assert arrays.names == ("k", "ball", "cam")
    assert arrays.world.shape == (53, 3, 4, 4) and arrays.exists.shape == (53, 3)
    for k, t in enumerate(times):
        frame = evaluate_frame(scene, float(t))
        for j, o in enumerate(frame.objects):
            assert o.exists == arrays.exists[k, j]
            np.testing.assert_allclose(o.world, arrays.world[k, j], atol=1e-12)
    states = evaluate_frame_states(scene, times[:5])
    np.testing.assert_allclose(states[3].objects[1].world, arrays.world[3, 1], atol=1e-12)
    assert math.isclose(states[3].time, times[3])
