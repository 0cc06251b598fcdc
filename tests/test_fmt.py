"""`fddc fmt`: one canonical layout, idempotent, comments kept, meaning unchanged."""

from __future__ import annotations

import glob
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_lang import compile_text
from fdd_lang.fmt import format_text

EXAMPLES = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "..", "examples", "*.fdd")))


@pytest.mark.parametrize("path", EXAMPLES)
def test_examples_are_formatted_and_formatting_is_idempotent(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    out, diags = format_text(text)
    assert diags == [] and out == text


def test_the_thesis_demo_keeps_its_own_layout():
    demo = 'FDDScript.Demo\nNEW "FDDObj.ReadLight" t( 0 0 C1 p -4 2 2 )\n~\n'
    assert format_text(demo)[0] == demo
    assert format_text('FDDScript.Demo\nNEW   "FDDObj.ReadLight"  t ( 0 0 C1   p -4 2 2)\n~')[0] == demo


MESSY = """# header comment
let r=2*pi   # radius
scene{duration 10 fps 25}


sphere ball radius r/4 in table{track{at 0:p (1,-2,3) at 5..7 : d salto((1,0,0),1) # spin
at 10 : p k0}surface{at 0: color diffuse(1,0,0)}}
(* a block
   comment *)
curve c hermite{(0,0,0) tangent (1,0,0) (1,1,1) tangent (0,1,0)}
chain h parabola {(0,0,0) (1,0,0)} times(2)
cut 0 cam
~ trailing prose
stays
"""

FORMATTED = """# header comment
let r = 2 * pi  # radius
scene {
  duration 10
  fps 25
}

sphere ball radius r / 4 in table {
  track {
    at 0: p (1, -2, 3)
    at 5 .. 7: d salto((1, 0, 0), 1)  # spin
    at 10: p k0
  }
  surface {
    at 0: color diffuse (1, 0, 0)
  }
}
(* a block
   comment *)
curve c hermite {
  (0, 0, 0) tangent (1, 0, 0)
  (1, 1, 1) tangent (0, 1, 0)
}
chain h parabola {
  (0, 0, 0)
  (1, 0, 0)
} times (2)
cut 0 cam
~ trailing prose
stays
"""


def test_messy_text_gets_the_canonical_layout():
    out, diags = format_text(MESSY)
    assert diags == []
    assert out == FORMATTED
    assert format_text(out)[0] == out
    assert compile_text(MESSY).scene == compile_text(out).scene


def test_text_with_syntax_errors_is_not_formatted():
    out, diags = format_text("sphere a radius\n")
    assert out is None and [d.code for d in diags] == ["E103"]


def test_comments_inside_a_classic_statement_are_kept():
    text = 'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 ) # first state\n ( 1 1 C1 )\n'
    out, _ = format_text(text)
    assert out is not None and "# first state" in out
    assert format_text(out)[0] == out
    assert compile_text(out).scene == compile_text(text).scene


# ------------------------------------------------------------ property: layout never changes meaning

_num = st.one_of(st.integers(-20, 20).map(str), st.sampled_from(["0.5", "1.25", "2e1", "3.0"]))
_vec = st.tuples(_num, _num, _num).map(lambda t: f"({t[0]}, {t[1]}, {t[2]})")
_expr = st.one_of(_num, _vec.map(lambda v: f"{v}"), st.tuples(_num, _num).map(lambda t: f"{t[0]} * {t[1]}"))
_ws = st.sampled_from([" ", "  ", "\n", " \n  ", "\t"])
_comment = st.sampled_from(["", " # note\n", " (* c *) "])


@st.composite
def _state(draw, at: bool) -> str:
    ta = draw(st.integers(0, 9))
    head = f"at {ta}" + (f" .. {ta + draw(st.integers(0, 3))}" if draw(st.booleans()) else "") + ":"
    items = []
    if at:
        for _ in range(draw(st.integers(0, 3))):
            items.append(
                draw(
                    st.sampled_from(
                        [
                            f"p {draw(_vec)}",
                            "p k0",
                            "l k0 target",
                            "l k0 derivative",
                            f"d wheel({draw(_vec)}, {draw(_num)})",
                            f"d salto({draw(_vec)}, 2)",
                            f"d translation({draw(_vec)})",
                            "C0",
                            "C1",
                            f"va {draw(_num)}",
                        ]
                    )
                )
            )
    else:
        items.append(
            draw(
                st.sampled_from(
                    [
                        f"color diffuse {draw(_vec)}",
                        "texture rubik scale 2",
                        f"color specular {draw(_vec)} exponent {draw(_num)}",
                    ]
                )
            )
        )
    sep = draw(_ws)
    return head + sep + sep.join(items)


@st.composite
def _scene_text(draw) -> str:
    parts = ["key k0 at (0, 0, 0)"]
    for i in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["sphere", "cylinder", "light", "camera", "key", "plane"]))
        params = {
            "sphere": f"radius {draw(_num)}",
            "cylinder": f"radius {draw(_num)} height 2",
            "light": f"intensity {draw(_num)}",
            "camera": "distance 2",
            "key": "",
            "plane": "size 2 3",
        }[kind]
        ws = draw(_ws)
        track = ws.join(draw(st.lists(_state(True), max_size=3)))
        surface = ws.join(draw(st.lists(_state(False), max_size=2)))
        body = f"{{{ws}track {{{ws}{track}{ws}}}{draw(_comment)}surface {{ {surface} }}{ws}}}"
        parts.append(f"{kind} o{i} {params}{ws}{body}")
    parts.append(
        f"curve c{draw(st.integers(0, 9))} bspline degree 2 {{ {draw(_vec)} {draw(_vec)}{draw(_ws)}"
        f"{draw(_vec)} }}"
    )
    parts.append(f"let z = {draw(_expr)}")
    return draw(_comment).join(p + "\n" for p in parts)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_scene_text())
@pytest.mark.slow
def test_generated_scenes_survive_formatting(text):
    before = compile_text(text)
    assert not [d for d in before.diagnostics if d.code.startswith("E1")], before.diagnostics
    out, diags = format_text(text)
    assert diags == [] and out is not None
    assert compile_text(out).scene == before.scene
    assert format_text(out)[0] == out


def test_inline_block_comments_stay_and_broken_lines_are_indented():
    assert (
        format_text("sphere a (* inline *) radius 2 # end\n")[0] == "sphere a (* inline *) radius 2  # end\n"
    )
    out = format_text("let x = 1 + # why\n 2\nsphere a # name\nradius 2\n")[0]
    assert out == "let x = 1 +  # why\n  2\nsphere a  # name\n  radius 2\n"
    assert format_text(out)[0] == out
