"""Fuzzing: any text compiles without raising, and editing incrementally equals compiling from scratch."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_lang import compile_text
from fdd_lang.compiler import IncrementalParser

_FRAGMENTS = [
    "NEW",
    '"FDDObj.ReadSphere"',
    "FDDObj.ReadLight",
    "t(",
    "(",
    ")",
    "{",
    "}",
    "0",
    "1.5",
    "-2",
    "C1",
    "C0",
    "C9",
    "p",
    "l",
    "d",
    '"FDDDis.NewSalto"',
    "va",
    "at",
    ":",
    "..",
    ",",
    "sphere",
    "light",
    "key",
    "track",
    "surface",
    "color",
    "texture",
    "rubik",
    "let",
    "=",
    "x",
    "+",
    "*",
    "^",
    "#c\n",
    "(*",
    "*)",
    '"',
    "~",
    "\n",
    " ",
    "\t",
    "scene",
    "fps",
    "size",
    "include",
    '"nope.fdd"',
    "curve",
    "hermite",
    "tangent",
    "chain",
    "parabola",
    "times",
    "displacement",
    "wheel",
    "cut",
    "FDDScript.X",
    "@",
    "é",
    "\r\n",
    "in",
    "radius",
]
_text = st.lists(st.sampled_from(_FRAGMENTS), max_size=40).map(" ".join)
_N = int(os.environ.get("FDD_HYPOTHESIS_EXAMPLES", "60"))


@settings(max_examples=_N, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_text)
def test_any_text_compiles_without_raising(text):
    r = compile_text(text)
    assert r.scene is not None
    n_lines = text.replace("\r\n", "\n").replace("\r", "\n").count("\n") + 1
    for d in r.diagnostics:
        if d.span.file == "<text>":
            assert d.span.start <= d.span.end
            assert 0 <= d.span.start.line < n_lines


@settings(max_examples=_N, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_text, min_size=2, max_size=4))
@pytest.mark.slow
def test_incremental_updates_equal_cold_compiles(versions):
    ip = IncrementalParser()
    for text in versions:
        hot = ip.update(text)
        cold = compile_text(text)
        assert hot.scene == cold.scene
        assert hot.diagnostics == cold.diagnostics


@settings(max_examples=_N, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_text)
@pytest.mark.slow
def test_fast_paths_change_nothing_on_any_text(text):
    a = IncrementalParser(fast=True).update(text)
    b = IncrementalParser(fast=False).update(text)
    assert a.scene == b.scene and a.diagnostics == b.diagnostics


_DEMO = """FDDScript.Demo
NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 1 ) ( 5 7 C1 d "FDDDis.NewSalto" 1 0 0 1 ) ( 10 10 C1 p 1 5 1 )
NEW "FDDObj.ReadLight" t( 0 0 C1 p -4 2 2 )
NEW "FDDObj.ReadParabolaChain" 2 ( 0 0 0 ) ( -1 1 1 ) t( 0 0 C1 p 4 4 0 )
NEW FDDObj.ReadCylinder 1 0.5 t( 0 0 C0 p k l k target va 2 vb 0.5 ) ( 1 2 C1 d FDDDis.NewWheel 0 0 1 2 )
sphere ball radius 1 { track { at 0: p (1, 2, 3) at 1 .. 2: d wheel((0, 0, 1), 1) } }
~
"""


@st.composite
def _mutant(draw) -> str:
    text = _DEMO
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["delete", "insert", "replace"]))
        ch = draw(st.sampled_from(list(' ()-+.0123456789pldtCNE"\n#*~{}:,xa')))
        if op == "delete":
            text = text[:i] + text[i + 1 :]
        elif op == "insert":
            text = text[:i] + ch + text[i:]
        else:
            text = text[:i] + ch + text[i + 1 :]
    return text


@settings(max_examples=_N * 2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_mutant())
@pytest.mark.slow
def test_fast_paths_agree_with_lark_on_mutated_classic_text(text):
    a = IncrementalParser(fast=True).update(text)
    b = IncrementalParser(fast=False).update(text)
    assert a.scene == b.scene and a.diagnostics == b.diagnostics
    for x, y in zip(a.scene.objects, b.scene.objects, strict=True):
        assert (x.span, x.name_span) == (y.span, y.name_span)
        assert [
            (
                s.span,
                s.position and s.position.span,
                s.look_at and s.look_at.span,
                [d.span for d in s.displacements],
            )
            for s in x.track
        ] == [
            (
                s.span,
                s.position and s.position.span,
                s.look_at and s.look_at.span,
                [d.span for d in s.displacements],
            )
            for s in y.track
        ]
