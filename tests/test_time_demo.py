"""Scenes from text: the thesis demo (figure 3.7) and the extended language, evaluated."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fdd_engine.time import active_camera, evaluate_frame, evaluate_frames, scene_duration
from fdd_lang import compile_file, compile_text

DEMO = Path(__file__).resolve().parents[1] / "examples" / "thesis_demo.fdd"


def _demo():
    result = compile_file(str(DEMO))
    assert result.ok, [d.message for d in result.diagnostics]
    return result.scene


def test_thesis_demo_key_times_from_text():
    scene = _demo()
    sphere = scene.objects[0].name
    frames = evaluate_frames(scene, np.array([0.0, 5.0, 6.0, 7.0, 10.0]))
    j = frames.index(sphere)
    np.testing.assert_allclose(frames.world[0, j], np.array(
        [[1, 0, 0, 3], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1.0]]), atol=1e-12)
    np.testing.assert_allclose(frames.world[4, j, :3, 3], [1, 5, 1], atol=1e-12)
    # the salto of (5 7 C1 d "FDDDis.NewSalto" 1 0 0 1): identity at both ends, half a turn about x at 6
    np.testing.assert_allclose(frames.world[1, j, :3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(frames.world[3, j, :3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(frames.world[2, j, :3, :3], np.diag([1.0, -1, -1]), atol=1e-12)
    assert np.all(frames.exists)
    assert scene_duration(scene) == 10.0


def test_thesis_demo_static_objects_rest_where_their_state_puts_them():
    scene = _demo()
    frame = evaluate_frame(scene, 3.0)
    where = {o.obj.kind: o.world[:3, 3] for o in frame.objects}
    np.testing.assert_allclose(where["light"], [-4, 2, 2])
    np.testing.assert_allclose(where["parabola"], [4, 4, 0])
    np.testing.assert_allclose(where["plane"], [1.5, 5.5, 0])
    np.testing.assert_allclose(where["cylinder"], [2, 2, 0])
    assert frame.camera.obj.name == "default_camera"


def test_classic_wheel_generator_from_text():
    text = 'NEW "FDDObj.ReadSphere" 1 t( 0 10 C1 p 0 0 0 d "FDDDis.NewWheel" 0 0 1 2 )\n~\n'
    result = compile_text(text, "wheel.fdd")
    assert result.ok
    for t in (0.125, 0.3, 1.7):
        b = evaluate_frame(result.scene, t).objects[0].world[:3, :3]
        a = 4 * math.pi * t
        np.testing.assert_allclose(b[:, 0], [math.cos(a), math.sin(a), 0], atol=1e-12)


def test_extended_language_camera_follows_its_target_through_the_cut_list():
    text = """
scene { duration 8 }
key start at (0, 0, 1)
key stop at (6, 2, 1)
sphere ball { track { at 0: p start  at 6: p stop } }
camera wide at (-8, -8, 6) { track { at 0 .. 8: l ball target } }
camera close at (3, -4, 2) { track { at 0 .. 8: l ball target } }
cut 0 wide
cut 4 close
"""
    result = compile_text(text, "cams.fdd")
    assert result.ok, [d.message for d in result.diagnostics]
    scene = result.scene
    assert active_camera(scene, 3.9) == "wide" and active_camera(scene, 4.0) == "close"
    for t in (0.0, 2.0, 5.0, 8.0):
        frame = evaluate_frame(scene, t)
        ball = next(o for o in frame.objects if o.obj.name == "ball").world[:3, 3]
        cam = frame.camera.world
        view = (ball - cam[:3, 3]) / np.linalg.norm(ball - cam[:3, 3])
        np.testing.assert_allclose(cam[:3, 0], view, atol=1e-9)
        assert cam[2, 2] > 0 and abs(cam[2, 1]) < 1e-12


def test_a_single_zero_length_look_at_state_is_held_frozen():
    # After the last state the AT is held as restored at its end (docs/engine.md): the camera keeps
    # the direction it had at t = 0 even though the ball moves on.
    text = """
key start at (0, 0, 1)
key stop at (6, 2, 1)
sphere ball { track { at 0: p start  at 6: p stop } }
camera cam at (-8, -8, 6) { track { at 0: l ball target } }
"""
    result = compile_text(text, "frozen.fdd")
    assert result.ok
    first = evaluate_frame(result.scene, 0.0).camera.world
    np.testing.assert_allclose(evaluate_frame(result.scene, 5.0).camera.world, first, atol=1e-15)
    view = np.array([8.0, 8, -5]) / np.linalg.norm([8.0, 8, -5])
    np.testing.assert_allclose(first[:3, 0], view, atol=1e-12)
