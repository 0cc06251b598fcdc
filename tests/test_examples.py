"""Every example compiles with zero errors, is in canonical layout, and has what it is meant to show."""

from __future__ import annotations

import glob
import os

import pytest

from fdd_lang import compile_file

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "examples")
FILES = sorted(glob.glob(os.path.join(EXAMPLES, "*.fdd")))


def test_the_examples_are_all_there():
    names = {os.path.basename(f) for f in FILES}
    assert {
        "thesis_demo.fdd",
        "salto_metamorphose.fdd",
        "eye_ball.fdd",
        "bouncing_ball.fdd",
        "flight_camera.fdd",
        "ballet.fdd",
    } <= names


@pytest.mark.parametrize("path", FILES, ids=os.path.basename)
def test_example_compiles_without_errors(path):
    r = compile_file(path)
    assert r.ok, [f"{d.code} {d.message} {d.span}" for d in r.diagnostics]
    assert r.scene is not None and any(o.kind == "light" for o in r.scene.objects)


def _scene(name: str):
    return compile_file(os.path.join(EXAMPLES, name)).scene


def test_thesis_demo_is_figure_3_7_verbatim():
    with open(os.path.join(EXAMPLES, "thesis_demo.fdd"), encoding="utf-8") as f:
        text = f.read()
    assert text.startswith('FDDScript.Demo\nNEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 1 ) ( 5 7 C1 d ')
    assert compile_file(os.path.join(EXAMPLES, "thesis_demo.fdd")).diagnostics == ()


def test_salto_metamorphose_stacks_two_rotations_and_changes_its_surface():
    drum = _scene("salto_metamorphose.fdd").object("drum")
    stacks = [s.displacements for s in drum.track if len(s.displacements) >= 2]
    assert stacks and {d.kind for d in stacks[0]} == {"wheel", "salto"}
    assert stacks[0][0].params[:3] != stacks[0][1].params[:3]
    assert [s.kind for s in drum.surface] == ["color", "texture", "color"]


def test_eye_ball_keeps_looking_at_the_fly():
    eye = _scene("eye_ball.fdd").object("eye")
    (state,) = eye.track
    assert state.look_at.target.name == "fly" and state.look_at.manner == "target"
    assert state.tb - state.ta == 10


def test_bouncing_ball_follows_a_parabola_chain():
    scene = _scene("bouncing_ball.fdd")
    assert scene.object("hops").kind == "parabola"
    assert scene.object("ball").track[0].position.target.name == "hops"


def test_flight_camera_flies_a_hermite_curve_and_cuts():
    scene = _scene("flight_camera.fdd")
    # the flyer rides half a metre above the route, on the key `rider` that follows it (on the route
    # itself the route's tube crossed its view: issue 14)
    assert scene.object("flyer").parent.name == "rider"
    rider = scene.object("rider").track[0]
    assert scene.object("route").kind == "hermite"
    assert rider.position.target.name == "route" and rider.look_at.manner == "derivative"
    assert [(c.time, c.camera.name) for c in scene.cuts] == [(0.0, "flyer"), (5.0, "watcher")]


def test_ballet_dancers_share_a_displacement_then_take_private_paths():
    scene = _scene("ballet.fdd")
    dancers = [scene.object(f"s{i}") for i in range(3)]
    shared = {tuple(s.displacements) for d in dancers for s in d.track if s.displacements}
    assert len(shared) == 1
    assert [d.track[-1].position.target.name for d in dancers] == ["a", "b", "c"]
    assert [d.parent.name for d in dancers] == ["c0", "c1", "c2"]


def test_the_readme_scene_compiles_clean():
    import re
    from pathlib import Path

    from fdd_lang import compile_text

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = re.search(r"A scene, in the extended language.*?```\n(.*?)```", readme, re.S)
    assert block is not None, "README lost its example scene"
    result = compile_text(block.group(1), "README.md")
    assert result.ok and not result.diagnostics, [d.message for d in result.diagnostics]
    assert [o.name for o in result.scene.objects] == ["ball", "lamp", "cam"]
