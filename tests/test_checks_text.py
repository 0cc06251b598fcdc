"""Semantic checks on real scene text (through fdd_lang.compile_text): codes and exact ranges.

Each expected range is written as the fragment of the line it must cover, so the tests read like
the scene and fail if a range moves by one character.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from fdd_lang import compile_text

LIGHT = "light sun at (0, 0, 10)\n"


def at(text: str, line: int, fragment: str, within: str | None = None) -> tuple[int, int, int, int]:
    """The range of `fragment` on 0-based `line` (inside the first `within`, when given)."""
    src = text.split("\n")[line]
    base = src.index(within) if within is not None else 0
    col = src.index(fragment, base)
    return (line, col, line, col + len(fragment))


def found(text: str, file: str = "t.fdd", **kw) -> list[tuple[str, tuple[int, int, int, int]]]:
    r = compile_text(text, file, **kw)
    return [(d.code, (d.span.start.line, d.span.start.character, d.span.end.line, d.span.end.character))
            for d in r.diagnostics]


def test_the_thesis_demo_has_nothing_to_report():
    demo = """FDDScript.Demo
NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 1 ) ( 5 7 C1 d "FDDDis.NewSalto" 1 0 0 1 ) ( 10 10 C1 p 1 5 1 )
NEW "FDDObj.ReadLight" t( 0 0 C1 p -4 2 2 )
NEW "FDDObj.ReadParabolaChain" 2 ( 0 0 0 ) ( -1 1 1 ) t( 0 0 C1 p 4 4 0 )
NEW "FDDObj.ReadPlane" t( 0 0 C1 p 1.5 5.5 0 )
NEW "FDDObj.ReadCylinder" 1 0.5 t( 0 0 C1 p 2 2 0 )
~"""
    assert found(demo) == []


def test_the_language_sketch_scene_is_clean_apart_from_its_unused_key():
    text = LIGHT + """sphere ball radius 1 { track { at 0: p (0,0,1)  at 5 .. 7: d wheel((0,0,1), 2) } }
key k0 at (0, 0, 1)
camera cam distance 2 magnification 1 { track { at 0: p (-5,0,2) l ball target } }
cut 0 cam
scene { duration 10 fps 25 shading phong }"""
    assert found(text) == [("W504", at(text, 2, "k0"))]


def test_names_and_kinds():
    text = LIGHT + """sphere ball radius 1 { track { at 0: p kk } }
sphere ball radius 2
key k0 at (0, 0, 1)
camera cam in nowhere { track { at 0: p (-5, 0, 2) l k0 derivative } }
cut 0 ball
cut 1 nocam"""
    assert found(text) == [
        ("E210", at(text, 1, "kk")),
        ("E211", at(text, 2, "ball")),
        ("E210", at(text, 4, "nowhere")),
        ("E212", at(text, 4, "k0")),
        ("E212", at(text, 5, "ball")),
        ("E210", at(text, 6, "nocam")),
    ]


def test_cycles():
    text = LIGHT + """key a in b
key b in a
sphere x radius 1 { track { at 0: p y } }
sphere y radius 1 { track { at 0: l x target } }
camera cam { track { at 0: p (0, 0, 0) l cam target } }"""
    assert found(text) == [
        ("E213", at(text, 2, "a")),
        ("E214", at(text, 4, "x")),
        ("E214", at(text, 5, "cam", within="l cam")),
    ]


def test_tracks_and_time():
    text = LIGHT + (
        "sphere s radius 1 { track { at 7 .. 5: p (0,0,1)  at 8 .. 9: p (1,0,0)  at 8.5: p (0,0,0)"
        "  at 2: p (0,0,0) va -1 } surface { at 0 .. 5: diffuse (1,0,0)  at 3: diffuse (0,1,0) } }\n"
        "scene { duration 8 }")
    assert found(text) == [
        ("E301", at(text, 1, "at 7 .. 5: p (0,0,1)")),
        ("E302", at(text, 1, "at 8.5: p (0,0,0)")),
        ("W503", at(text, 1, "at 8.5: p (0,0,0)")),
        ("E303", at(text, 1, "at 2: p (0,0,0) va -1")),
        ("E305", at(text, 1, "at 2: p (0,0,0) va -1")),
        ("E302", at(text, 1, "at 3: diffuse (0,1,0)")),
    ]


def test_touching_states_are_fine_in_text():
    text = LIGHT + "sphere s radius 1 { track { at 0 .. 5: p (0,0,1)  at 5 .. 7: p (1,0,0) } }"
    assert found(text) == []


def test_sizes_and_non_finite_values():
    text = LIGHT + """sphere s radius 0
let big = 10 ^ 400
sphere t radius big { track { at 0: p (big, 0, 0) } }
chain arc parabola { (0,0,0) (1,1,1) } times (0)
sphere u radius 1 { track { at 0 .. 1: d wheel((0, 0, 0), 1) } }"""
    assert found(text) == [
        ("E404", at(text, 1, "s", within=" s ")),
        ("E405", at(text, 3, "t", within=" t ")),
        ("E405", at(text, 3, "p (big, 0, 0)")),
        ("E404", at(text, 4, "arc")),
        ("E404", at(text, 5, "d wheel((0, 0, 0), 1)")),
    ]


def test_picture_files(tmp_path: Path):
    (tmp_path / "wood.png").write_bytes(b"\x89PNG")
    text = LIGHT + 'sphere s radius 1 { surface { at 0: picture "wood.png"  at 1: picture "nope.png" } }'
    scene = tmp_path / "s.fdd"
    expected = [("E403", at(text, 1, 'at 1: picture "nope.png"'))]
    assert found(text, str(scene), base_dir=str(tmp_path)) == expected


def test_warnings():
    text = """key top at (0, 0, 9)
key lonely at (1, 1, 1)
sphere ball radius 1 { track { at 0: p (3, 0, 0) at 12: p (0, 0, 0) } }
camera cam { track { at 0: p (0, 0, 1) l top target } }
scene { duration 10 }"""
    assert found(text) == [
        ("W504", at(text, 1, "lonely")),
        ("W503", at(text, 2, "at 12: p (0, 0, 0)")),
        ("W502", at(text, 3, "l top target")),
        ("W501", at(text, 4, "scene { duration 10 }")),
    ]


@pytest.mark.parametrize("scene_block", ["", "scene { shading wireframe }"])
def test_no_light_warning_falls_back_to_the_first_statement_or_is_off(scene_block: str):
    text = "sphere ball radius 1\n" + scene_block
    expected = [("W501", at(text, 0, "sphere ball radius 1"))] if not scene_block else []
    assert found(text) == expected


def test_camera_straight_above_an_object_without_a_track():
    # An object with no state sits at its parent's origin, so this camera looks straight down.
    text = LIGHT + """sphere ball radius 1
camera cam { track { at 0: p (0, 0, 5) l ball target  at 2: p (1, 0, 5) l ball target } }"""
    assert found(text) == [("W502", at(text, 2, "l ball target"))]
