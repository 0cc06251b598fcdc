"""fdd/edit's gestures as plain functions: the edited text compiles without new errors, stays in
`fddc fmt` layout, and evaluating it at t puts the object where the gesture put it (a rotation:
turned about its own origin); refusals say why."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fdd_lsp.edits import EditError, TextEdit, compute_edit

from fdd_engine.time import evaluate_objects
from fdd_engine.time.rotations import exp
from fdd_lang.compiler import compile_text
from fdd_lang.diagnostics import Severity
from fdd_lang.fmt import format_text

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FILE = "/tmp/lspview_edit.fdd"

NESTED = """\
key table_top at (0, 0, 1) rotate (0, 0, 1) 90
sphere ball radius 0.25 in table_top {
  track {
    at 0: p (1, 0, 0)
    at 2 .. 3: p (0, 2, 0) d wheel((0, 0, 1), 1)
    at 5: p (1, 1, 0)
  }
}
camera cam at (0, -8, 3) {
  track {
    at 0 .. 10: l ball target
  }
}
camera cam2 at (8, 0, 3)
light lamp at (0, 0, 6)
cut 0 cam
cut 4 cam2
"""


def _apply(text: str, e: TextEdit) -> str:
    lines = text.split("\n")
    starts = np.cumsum([0] + [len(x) + 1 for x in lines[:-1]])
    a = starts[e.start.line] + e.start.character
    b = starts[e.end.line] + e.end.character
    return text[:a] + e.new_text + text[b:]


def edit(text: str, **op) -> str:
    result = compile_text(text, FILE, base_dir="/tmp")
    out = compute_edit(text, FILE, "/tmp", result, op)
    new = _apply(text, out.edit)
    assert new == out.text
    after = compile_text(new, FILE, base_dir="/tmp")
    errors = lambda r: sorted(d.code for d in r.diagnostics if d.severity is Severity.ERROR)  # noqa: E731
    assert errors(after) == errors(result), [d.message for d in after.diagnostics]
    if format_text(text)[0] == text:
        assert format_text(new)[0] == new, f"not in fmt layout:\n{new}"
    return new


def world(text: str, name: str, t: float) -> np.ndarray:
    scene = compile_text(text, FILE, base_dir="/tmp").scene
    arr = evaluate_objects(scene, [name], np.array([t]))
    assert arr.exists[0, 0]
    return arr.world[0, 0]


def origin(text: str, name: str, t: float) -> np.ndarray:
    return world(text, name, t)[:3, 3]


def states(text: str, name: str) -> list[tuple[float, float]]:
    o = compile_text(text, FILE, base_dir="/tmp").scene.object(name)
    return [(s.ta, s.tb) for s in o.track]


# --------------------------------------------------------------------------- AddAT


@pytest.mark.parametrize("t", [1.0, 4.0, 7.5])
def test_add_state_holds_the_world_position_in_a_rotated_parent(t):
    new = edit(NESTED, op="addState", object="ball", time=t)
    assert (t, t) in states(new, "ball")
    assert np.allclose(world(new, "ball", t), world(NESTED, "ball", t), atol=1e-5)  # origin and axes
    assert f"at {t:g}: p (" in new


def test_add_state_classic_keeps_the_classic_dialect():
    text = (EXAMPLES / "thesis_demo.fdd").read_text()
    new = edit(text, op="addState", object="sphere_1", time=2.0)
    line = new.split("\n")[1]
    assert line.startswith('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 1 ) ( 2 2 C1 p ')
    assert states(new, "sphere_1") == [(0, 0), (2, 2), (5, 7), (10, 10)]
    assert np.allclose(origin(new, "sphere_1", 2.0), origin(text, "sphere_1", 2.0), atol=1e-5)


def test_add_state_to_objects_without_a_track_block():
    text = (EXAMPLES / "bouncing_ball.fdd").read_text()
    for name, t in (("lamp", 1.0), ("floor", 2.0), ("cam", 1.5)):
        new = edit(text, op="addState", object=name, time=t)
        assert (t, t) in states(new, name)
        assert np.allclose(origin(new, name, t), origin(text, name, t), atol=1e-5)


def test_add_state_where_one_exists_is_refused():
    with pytest.raises(EditError, match="already has a state at t = 2.5"):
        edit(NESTED, op="addState", object="ball", time=2.5)
    with pytest.raises(EditError, match="no object named 'nobody'"):
        edit(NESTED, op="addState", object="nobody", time=1)


# --------------------------------------------------------------------------- moving in time


def test_move_state_in_place_and_past_its_neighbours():
    new = edit(NESTED, op="moveState", object="ball", track="at", index=1, delta=0.5)
    assert states(new, "ball") == [(0, 0), (2.5, 3.5), (5, 5)]
    assert "at 2.5 .. 3.5: p (0, 2, 0) d wheel((0, 0, 1), 1)" in new
    new = edit(NESTED, op="moveState", object="ball", track="at", index=0, delta=7)  # past both others
    assert states(new, "ball") == [(2, 3), (5, 5), (7, 7)]
    text = (EXAMPLES / "thesis_demo.fdd").read_text()
    new = edit(text, op="moveState", object="sphere_1", track="at", index=0, delta=8)
    assert states(new, "sphere_1") == [(5, 7), (8, 8), (10, 10)]


def test_resize_state_and_invalid_times_are_refused():
    new = edit(NESTED, op="resizeState", object="ball", track="at", index=1, ta=1.5, tb=4)
    assert states(new, "ball") == [(0, 0), (1.5, 4), (5, 5)]
    with pytest.raises(EditError, match="E302"):
        edit(NESTED, op="resizeState", object="ball", track="at", index=1, ta=1.5, tb=6)
    with pytest.raises(EditError, match="cannot start"):
        edit(NESTED, op="resizeState", object="ball", track="at", index=1, ta=3, tb=2)
    with pytest.raises(EditError, match="E302"):
        edit(NESTED, op="moveState", object="ball", track="at", index=2, delta=-2.5)
    with pytest.raises(EditError, match="has no at state 7"):
        edit(NESTED, op="moveState", object="ball", track="at", index=7, delta=1)
    with pytest.raises(EditError, match="shorthand"):
        edit(NESTED, op="moveState", object="table_top", track="at", index=0, delta=1)


def test_remove_state_both_dialects():
    new = edit(NESTED, op="removeState", object="ball", track="at", index=1)
    assert states(new, "ball") == [(0, 0), (5, 5)]
    text = (EXAMPLES / "thesis_demo.fdd").read_text()
    for i, left in ((0, [(5, 7), (10, 10)]), (1, [(0, 0), (10, 10)]), (2, [(0, 0), (5, 7)])):
        new = edit(text, op="removeState", object="sphere_1", track="at", index=i)
        assert states(new, "sphere_1") == left


# --------------------------------------------------------------------------- drags


def test_drag_moves_the_state_that_holds_t_by_the_world_vector():
    d = np.array([0.5, -1.0, 0.25])
    for t in (0.0, 2.5):
        new = edit(NESTED, op="drag", object="ball", time=t, delta=d.tolist())
        assert states(new, "ball") == states(NESTED, "ball")
        assert np.allclose(origin(new, "ball", t), origin(NESTED, "ball", t) + d, atol=1e-5)


def test_drag_between_states_adds_one_where_the_drag_put_it():
    d = np.array([0.0, 0.0, 1.0])
    new = edit(NESTED, op="drag", object="ball", time=4.0, delta=d.tolist())
    assert (4.0, 4.0) in states(new, "ball")
    assert np.allclose(origin(new, "ball", 4.0), origin(NESTED, "ball", 4.0) + d, atol=1e-5)
    text = (EXAMPLES / "thesis_demo.fdd").read_text()
    new = edit(text, op="drag", object="sphere_1", time=6.0, delta=[1, 0, 0])  # a state without a position
    assert np.allclose(origin(new, "sphere_1", 6.0), origin(text, "sphere_1", 6.0) + [1, 0, 0], atol=1e-5)


def test_drag_of_a_shorthand_position_and_of_a_referenced_one():
    new = edit(NESTED, op="drag", object="lamp", time=0, delta=[1, 0, 0])
    assert "light lamp at (1, 0, 6)" in new
    text = (EXAMPLES / "bouncing_ball.fdd").read_text()
    with pytest.raises(EditError, match="positioned by 'hops'"):
        edit(text, op="drag", object="ball", time=1, delta=[0, 1, 0])


# --------------------------------------------------------------------------- cuts


def test_cuts_added_replaced_and_removed():
    new = edit(NESTED, op="addCut", time=2, camera="cam2")
    assert "cut 0 cam\ncut 2 cam2\ncut 4 cam2\n" in new
    new = edit(NESTED, op="addCut", time=4, camera="cam")
    assert "cut 4 cam\n" in new and "cut 4 cam2" not in new
    new = edit(NESTED, op="removeCut", time=0)
    assert "cut 0 cam" not in new and "cut 4 cam2" in new
    with pytest.raises(EditError, match="no camera named 'lamp'"):
        edit(NESTED, op="addCut", time=1, camera="lamp")
    with pytest.raises(EditError, match="no cut at t = 3"):
        edit(NESTED, op="removeCut", time=3)
    text = (EXAMPLES / "thesis_demo.fdd").read_text()  # classic, ends with ~: the cut goes before it
    with pytest.raises(EditError, match="no camera"):
        edit(text, op="addCut", time=1, camera="camera_1")
    withcam = text.replace("~", 'NEW "FDDObj.ReadCamera" 1 1 t( 0 0 C1 p 0 -9 2 )\n~')
    new = edit(withcam, op="addCut", time=1, camera="camera_1")
    assert new.endswith("cut 1 camera_1\n~\n")


def test_crlf_documents_keep_their_line_ends():
    text = NESTED.replace("\n", "\r\n")
    result = compile_text(text, FILE, base_dir="/tmp")
    out = compute_edit(text, FILE, "/tmp", result, {"op": "addCut", "time": 2, "camera": "cam2"})
    assert "\r\n" in out.edit.new_text and "\n" not in out.edit.new_text.replace("\r\n", "")


def test_fddc_fmt_check_stays_clean(tmp_path):
    text = (EXAMPLES / "bouncing_ball.fdd").read_text()
    new = edit(text, op="addState", object="lamp", time=1.0)
    new = edit(new, op="addCut", time=1.5, camera="cam")
    f = tmp_path / "edited.fdd"
    f.write_text(new)
    fddc = Path(sys.executable).with_name("fddc")
    r = subprocess.run([str(fddc), "fmt", "--check", str(f)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


# --------------------------------------------------------------------------- rotations and the cut list reset


def turned(text: str, name: str, t: float, axis, degrees: float) -> np.ndarray:
    """The world transform `name` should have at t after the gesture: its rotation turned about
    the world `axis` through its origin, its origin where it was."""
    w = world(text, name, t).copy()
    a = np.asarray(axis, dtype=np.float64)
    w[:3, :3] = exp((a / np.linalg.norm(a) * np.radians(degrees))[None, :])[0] @ w[:3, :3]
    return w


@pytest.mark.parametrize(("name", "t", "axis", "deg"), [
    ("ball", 2.5, [0, 0, 1], 30.0),      # inside a state with a wheel, in a turned parent
    ("ball", 0.0, [1, 0, 0], -45.0),     # a key state
    ("ball", 4.0, [0, 1, 1], 60.0),      # between states: AddAT with the turn
    ("cam2", 0.0, [0, 0, 1], 90.0),      # the declaration's `at` shorthand gets `rotate`
    ("table_top", 0.0, [0, 0, 1], 15.0),  # a `rotate` shorthand already there is merged into
])
def test_rotate_turns_the_object_about_its_origin(name, t, axis, deg):
    new = edit(NESTED, op="rotate", object=name, time=t, axis=axis, degrees=deg)
    assert np.allclose(world(new, name, t), turned(NESTED, name, t, axis, deg), atol=1e-5)


def test_rotate_writes_readable_text():
    new = edit(NESTED, op="rotate", object="ball", time=0, axis=[0, 0, 1], degrees=90)
    # the ball's parent is turned by 90 degrees about z, so world z is the ball's own z
    assert "at 0: p (1, 0, 0) d rotate((0, 0, 1), 90)\n" in new
    again = edit(new, op="rotate", object="ball", time=0, axis=[0, 0, 1], degrees=45)
    assert "at 0: p (1, 0, 0) d rotate((0, 0, 1), 135)\n" in again  # merged, not a second rotate
    assert "key table_top at (0, 0, 1) rotate (0, 0, 1) 100" in edit(
        NESTED, op="rotate", object="table_top", time=0, axis=[0, 0, 1], degrees=10)
    assert "camera cam2 at (8, 0, 3) rotate (0, 0, 1) 90" in edit(
        NESTED, op="rotate", object="cam2", time=0, axis=[0, 0, 1], degrees=90)
    new = edit(NESTED, op="rotate", object="ball", time=4, axis=[0, 0, 1], degrees=90)
    assert states(new, "ball") == [(0, 0), (2, 3), (4, 4), (5, 5)]


def test_rotate_refusals_say_why():
    text = (EXAMPLES / "thesis_demo.fdd").read_text()
    with pytest.raises(EditError, match="classic FDDScript object"):
        edit(text, op="rotate", object="sphere_1", time=1, axis=[0, 0, 1], degrees=10)
    with pytest.raises(EditError, match="zero vector"):
        edit(NESTED, op="rotate", object="ball", time=1, axis=[0, 0, 0], degrees=10)
    with pytest.raises(EditError, match="degrees must be a finite number"):
        edit(NESTED, op="rotate", object="ball", time=1, axis=[0, 0, 1], degrees=float("nan"))
    with pytest.raises(EditError, match="axis must be a world vector"):
        edit(NESTED, op="rotate", object="ball", time=1, axis=[0, 1], degrees=10)


def test_clear_cuts_is_one_edit_and_refused_without_cuts():
    result = compile_text(NESTED, FILE, base_dir="/tmp")
    out = compute_edit(NESTED, FILE, "/tmp", result, {"op": "clearCuts"})
    assert "cut " not in out.text
    assert out.result.scene is not None and out.result.scene.cuts == ()
    assert out.edit.start.line == NESTED.split("\n").index("cut 0 cam")  # one stretch: both lines
    with pytest.raises(EditError, match="has no cuts"):
        edit(out.text, op="clearCuts")


def test_fmt_check_clean_after_rotations(tmp_path):
    new = edit(NESTED, op="rotate", object="ball", time=2.5, axis=[1, 0, 0], degrees=20)
    new = edit(new, op="rotate", object="cam2", time=0, axis=[0, 1, 0], degrees=-30)
    new = edit(new, op="clearCuts")
    f = tmp_path / "turned.fdd"
    f.write_text(new)
    r = subprocess.run([str(Path(sys.executable).with_name("fddc")), "fmt", "--check", str(f)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_frames_controls_and_focus_for_the_editor_mode():
    """What the preview's gestures read: the projection each frame was drawn with and each object's
    world CS; Focus draws the grid in the named object's CS."""
    from fdd_lsp import model

    scene = compile_text(NESTED, FILE, base_dir="/tmp").scene
    r = model.frames(scene, 1, 2.5, 2.5, 1, 64, 48, {"kind": "named", "name": "cam"}, {"controls": True})
    f = r["frames"][0]
    assert f["view"]["distance"] > 0 and np.allclose(np.array(f["view"]["matrix"])[:3, 3], [0, -8, 3])
    ids = {o["name"]: o["id"] for o in r["objects"]}
    ball = next(c for c in f["controls"] if c["object"] == ids["ball"])
    w = world(NESTED, "ball", 2.5)
    assert np.allclose(ball["origin"], w[:3, 3], atol=1e-6)
    assert np.allclose(np.array(ball["axes"]).T, w[:3, :3], atol=1e-6)
    assert np.allclose(np.array(ball["parentAxes"]).T, world(NESTED, "table_top", 2.5)[:3, :3], atol=1e-6)
    assert ids["cam"] not in {c["object"] for c in f["controls"]}  # the camera looking is not drawn
    plain = model.frames(scene, 1, 2.5, 2.5, 1, 64, 48, {"kind": "named", "name": "cam"}, {"grid": True})
    focused = model.frames(scene, 1, 2.5, 2.5, 1, 64, 48, {"kind": "named", "name": "cam"}, {"grid": True},
                           focus="table_top")
    grid = lambda res: next(ln["points"] for ln in res["frames"][0]["lines"] if ln.get("role") == "grid")  # noqa: E731
    assert grid(plain) != grid(focused)
    with pytest.raises(model.ModelError, match="focus: no object named 'nobody'"):
        model.frames(scene, 1, 0, 0, 1, 64, 48, {"kind": "active"}, None, focus="nobody")
