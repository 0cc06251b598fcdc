"""Parameter tracks in the language: syntax, IR (JSON, ir_input), unparse, fmt, lowering and checks."""

from __future__ import annotations

import pytest

from fdd_lang import compile_text, ir, kinds
from fdd_lang.fmt import format_text
from fdd_lang.ir_input import IRInputError, load_ir
from fdd_lang.unparse import scene_to_text

SCENE = """scene {
  ambient { at 0: (0.1, 0.1, 0.1) at 10: (0.3, 0.3, 0.3) C0 }
}
light lamp { track { at 0: p (3, 3, 3) } intensity { at 0: 1 at 4: 2 C0 } color { at 0: (1, 1, 1) } }
sphere ball radius 1 { track { at 0: p (0, 0, 0) } radius { at 0: 1  at 2 .. 3: 2 C0  at 5: 0.5 va 2 } }
plane floor { width { at 0: 4 at 2: 6 } depth { at 0: 3 } }
cylinder pole { height { at 0: 1 at 1: 2 } }
key g
camera c { track { at 0 .. 9: p (0, 0, 5) l g target } distance { at 0: 1 at 9: 2 }
  magnification { at 0: 1 } up { at 0: (1, 0, 0) at 9: (0, 1, 0) } }
"""


def _codes(text: str) -> list[tuple[str, str]]:
    return [(d.code, d.message) for d in compile_text(text).diagnostics if d.code != "W501"]


def test_lowering_gives_the_tracks_with_state_semantics():
    r = compile_text(SCENE)
    assert [d for d in r.diagnostics if d.is_error] == []
    ball = r.scene.object("ball")
    assert ball is not None and ball.geometry == ir.Sphere(1.0)
    (tr,) = ball.param_tracks
    assert tr.param == "radius"
    assert [(s.ta, s.tb, s.value, s.interpolation, s.va, s.vb) for s in tr.states] == [
        (0.0, 0.0, 1.0, "C1", 1.0, 1.0), (2.0, 3.0, 2.0, "C0", 1.0, 1.0), (5.0, 5.0, 0.5, "C1", 2.0, 1.0)]
    floor = r.scene.object("floor")
    assert floor is not None and [t.param for t in floor.param_tracks] == ["width", "depth"]
    (amb,) = r.scene.settings.param_tracks
    assert amb.param == "ambient" and amb.states[1].value == (0.3, 0.3, 0.3)
    cam = r.scene.object("c")
    assert cam is not None and [t.param for t in cam.param_tracks] == ["distance", "magnification", "up"]
    # spans: the block and its name
    assert tr.name_span.start.line == 4 and SCENE.splitlines()[4][tr.name_span.start.character:].startswith(
        "radius {")


def test_ir_json_round_trip_and_ir_input_type_checks():
    scene = compile_text(SCENE).scene
    assert ir.Scene.loads(scene.dumps()) == scene
    assert load_ir(scene.dumps()) == scene
    bad = scene.dumps().replace('"param": "radius"', '"param": 3')
    with pytest.raises(IRInputError, match=r"param_tracks\[0\]\.param: expected a string"):
        load_ir(bad)
    bad = scene.dumps().replace('"value": 0.5', '"value": "big"', 1)
    with pytest.raises(IRInputError, match=r"value: expected a number or"):
        load_ir(bad)


def test_unparse_and_fmt_keep_the_tracks():
    scene = compile_text(SCENE).scene
    text = scene_to_text(scene)
    assert "  radius {\n    at 0: 1\n    at 2 .. 3: 2 C0\n    at 5: 0.5 va 2\n  }" in text
    assert "scene {\n  ambient {\n    at 0: (0.1, 0.1, 0.1)\n" in text
    assert compile_text(text).scene == scene
    formatted, errors = format_text(SCENE)
    assert errors == [] and formatted is not None
    assert "  radius {\n    at 0: 1\n    at 2 .. 3: 2 C0\n    at 5: 0.5 va 2\n  }" in formatted
    assert format_text(formatted)[0] == formatted
    assert compile_text(formatted).scene == scene


def test_classic_fddscript_is_unchanged():
    text = 'NEW "FDDObj.ReadSphere" 2 t( 0 0 C1 p 1 2 3 )\n'
    (o,) = compile_text(text).scene.objects
    assert o.param_tracks == () and o.geometry == ir.Sphere(2.0)


def test_which_parameters_may_vary_comes_from_the_kind_table():
    varying = {k.name: [p.name for p in k.params if p.varies] for k in kinds.KINDS.values()}
    assert varying["sphere"] == ["radius"] and varying["plane"] == ["width", "depth"]
    assert varying["light"] == ["color", "intensity"] and varying["camera"] == ["distance", "magnification"]
    assert varying["bspline"] == [] and varying["key"] == []
    assert kinds.track_param(kinds.by_name("plane"), "size") is None  # `size` sets two: name them
    assert kinds.track_param(kinds.by_name("key"), "up") is kinds.OBJECT_PARAMS["up"]


def test_a_registered_kind_gets_tracks_for_its_words():
    from dataclasses import dataclass
    from typing import Literal

    @dataclass(frozen=True)
    class Ring:
        outer: float = 1.0
        kind: Literal["ring"] = "ring"

    kinds.register(kinds.Kind("ring", Ring, "ring", (
        kinds.Param("outer", "number", 1.0, "", "outer radius", kinds.positive, "outer"),), "a test ring"))
    try:
        r = compile_text("ring r outer 2 { outer { at 0: 1 at 1: -2 } }")
        (o,) = r.scene.objects
        assert o.param_tracks[0].param == "outer"
        assert [d.code for d in r.diagnostics] == ["E404"]
    finally:
        kinds.unregister("ring")


@pytest.mark.parametrize(("text", "code", "message"), [
    ("sphere b { radiu { at 0: 1 } }", "E207", "a sphere has no parameter 'radiu' (did you mean 'radius'?)"),
    ("sphere b { intensity { at 0: 1 } }", "E207", "no parameter 'intensity'"),
    ("curve c bspline { (0, 0, 0) (1, 0, 0) (2, 0, 0) (3, 0, 0) points { at 0: 1 } }", "E208",
     "the bspline points is a points parameter and cannot vary"),
    ("sphere b { radius { at 0: (1, 1, 1) } }", "E209", "radius of 'b' takes a number, got a vector"),
    ("light lamp { color { at 0: 1 } }", "E209", "colour of 'lamp' takes a vector (x, y, z), got a number"),
    ("sphere b { radius { at 0 .. 2: 1 at 1: 2 } }", "E302", "radius state [1, 1] overlaps"),
    ("sphere b { radius { at 1: 1 at 0: 2 } }", "E303", "radius states of 'b' are not sorted"),
    ("sphere b { radius { at 2 .. 1: 1 } }", "E301", "radius state starts at 2 after it ends at 1"),
    ("sphere b { radius { at 0: 1 va 5 } }", "E305", "state velocity va 5 is outside"),
    ("sphere b { radius { at 0: 1 at 5: -1 } }", "E404", "radius of 'b' must be positive, got -1 (at t = 5)"),
    ("light lamp { intensity { at 0: -1 } }", "E404", "intensity of 'lamp' must not be negative, got -1"),
    ("camera c { up { at 0: (0, 0, 0) } }", "E404", "up of 'c' must have a positive length"),
    ("scene { ambient { at 0: (0.1, -1, 0) } }", "E404", "scene ambient must not be negative"),
    ("scene { duration 2 ambient { at 0: 1 } }", "E209", "scene ambient takes a vector"),
    # C1 overshoot: the zero-length state at 1 leaves towards 5 (2.15), so the cubic dips below 0
    ("sphere b { radius { at 0: 1 at 1: 0.05 at 2: 5 } }", "E307",
     "radius of 'b' must be positive, got -0.0066529 between the states at 0 and 1"),
    ("camera c { up { at 0: (1, 0, 0) C0 at 1: (-1, 0, 0) } }", "E307",
     "up of 'c' must have a positive length, got (0, 0, 0) between the states at 0 and 1"),
    ("camera c { up { at 0: (1, 0, 0) at 1: (-1, 0, 0) } }", "E307",
     "up of 'c' passes through (0, 0, 0)"),
    ("sphere b { radius { at 0: 1 } radius { at 1: 2 } }", "E204", "a second 'radius' track"),
    ("sphere b { radius { at 0: 1 C2 } }", "E304", "unknown interpolation 'C2'"),
])
def test_mistakes_give_their_code(text, code, message):
    got = _codes(text)
    assert [c for c, _ in got] == [code], got
    assert message in got[0][1]


def test_valid_tracks_between_states_give_nothing():
    # C1 from 1 to 2 over states with a length: slopes 0, no overshoot; C0 between colours
    assert _codes("sphere b { radius { at 0 .. 1: 1 at 2 .. 3: 2 at 4: 0.1 } }") == []
    assert _codes("light lamp { color { at 0: (1, 0, 0) C0 at 1: (0, 0, 1) } }") == []
    assert _codes("camera c { up { at 0: (1, 0, 0) at 1: (0, 1, 0) } }") == []


def test_range_of_a_diagnostic_is_the_state():
    text = "sphere b { radius { at 0: 1 at 5: -1 } }"
    (d,) = [d for d in compile_text(text).diagnostics if d.is_error]
    assert text[d.span.start.character:d.span.end.character] == "at 5: -1"


def test_the_language_server_indexes_constants_in_parameter_tracks():
    from fdd_lsp.analysis import DocumentStore

    text = ("let r = 2\nlet a = (0.2, 0.2, 0.2)\nscene { ambient { at 0: a } }\n"
            "sphere b { radius { at 0: r } }\n")
    idx = DocumentStore().update("file:///tmp/param_tracks.fdd", text, 1).index
    assert [o.span.start.line for o in idx.of(("constant", "r", 1))] == [0, 3]
    assert [o.span.start.line for o in idx.of(("constant", "a", 2))] == [1, 2]


def test_the_examples_of_language_md_4_7_compile():
    import re
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "language.md").read_text(encoding="utf-8")
    section = doc[doc.index("### 4.7 Parameter tracks"):doc.index("## 5.")]
    blocks = re.findall(r"```\n(.*?)```", section, re.S)
    assert len(blocks) == 2
    for block in blocks:
        r = compile_text(block)
        assert [d.code for d in r.diagnostics if d.code != "W501"] == []
        assert any(o.param_tracks for o in r.scene.objects)
