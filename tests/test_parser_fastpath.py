"""The classic fast path and the Lark path must build the same trees, diagnostics and IR."""

from __future__ import annotations

import glob
import os
import random

import pytest

from fdd_lang.compiler import DocumentParser, IncrementalParser
from fdd_lang.lexer import normalize, scan_line
from fdd_lang.parser import fast_classic, parse_statement
from fdd_lang.statements import split, statement_tokens

EXAMPLES = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "..", "examples", "*.fdd")))


def _statements(text: str):
    lines = normalize(text).split("\n")
    scans = []
    in_comment = False
    for line in lines:
        s = scan_line(line, in_comment)
        scans.append(s)
        in_comment = s.in_comment_after
    return [statement_tokens(scans, st) for st in split(scans).statements if not st.junk]


def _classic_scene(rnd: random.Random, n: int) -> str:
    gens = [
        '"FDDObj.ReadSphere" {r}',
        "FDDObj.ReadCylinder {r} {r}",
        '"FDDObj.ReadLight"',
        '"FDDObj.ReadPlane"',
        '"FDDObj.ReadCamera" {r} {r}',
        '"FDDObj.ReadParabolaChain" 2 ( {v} ) ( {v} )',
        '"FDDObj.ReadKey"',
    ]
    items = [
        "p {v}",
        "p k{i}",
        "l k{i} target",
        "l k{i} derivative",
        "l k{i}",
        'd "FDDDis.NewWheel" {v} {r}',
        "d FDDDis.NewSalto {v} {r}",
        'd "FDDDis.NewTranslation" {v}',
        "va {r}",
        "vb {r}",
    ]

    def num() -> str:
        return rnd.choice(["0", "1", "-1", "2.5", "-0.125", "10", "1e-3", "+3", "7"])

    out = ["FDDScript.Gen"]
    for i in range(n):
        g = rnd.choice(gens)
        g = g.replace("{r}", "\x01").replace("{v}", "\x01 \x01 \x01")
        g = "".join(num() if ch == "\x01" else ch for ch in g)
        states = []
        for k in range(rnd.randint(0, 4)):
            its = " ".join(rnd.choice(items).replace("{i}", str(i)) for _ in range(rnd.randint(0, 3)))
            its = its.replace("{v}", "\x01 \x01 \x01").replace("{r}", "\x01")
            its = "".join(num() if ch == "\x01" else ch for ch in its)
            states.append(f"( {k} {k + rnd.random():.3f} {rnd.choice(['C0', 'C1'])} {its} )")
        sep = rnd.choice([" ", "  ", "\n  "])
        out.append(f"NEW {g} t" + sep.join(states))
    return "\n".join(out) + "\n~\n"


def _both(text: str) -> None:
    for toks in _statements(text):
        fast = fast_classic(toks)
        if fast is None:
            continue
        slow = parse_statement(toks, fast=False)
        assert slow.diags == () and slow.end_error is None
        assert slow.node == fast


@pytest.mark.parametrize("path", EXAMPLES)
def test_fast_and_lark_paths_agree_on_examples(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    _both(text)
    a = IncrementalParser(path, fast=True).update(text)
    b = IncrementalParser(path, fast=False).update(text)
    assert a.scene == b.scene and a.diagnostics == b.diagnostics


@pytest.mark.parametrize("seed", range(8))
def test_fast_and_lark_paths_agree_on_generated_scenes(seed):
    text = _classic_scene(random.Random(seed), 60)
    _both(text)
    a = IncrementalParser(fast=True).update(text)
    b = IncrementalParser(fast=False).update(text)
    assert a.scene == b.scene
    assert a.diagnostics == b.diagnostics
    # spans are outside IR equality: compare them too
    for oa, ob in zip(a.scene.objects, b.scene.objects, strict=True):
        assert (oa.span, oa.name_span) == (ob.span, ob.name_span)
        assert [s.span for s in oa.track] == [s.span for s in ob.track]
        assert [s.position.span for s in oa.track if s.position] == [
            s.position.span for s in ob.track if s.position
        ]


def test_the_fast_path_really_is_used_for_classic_statements():
    text = _classic_scene(random.Random(99), 20)
    toks = _statements(text)
    assert sum(fast_classic(t) is not None for t in toks) >= 20


def test_the_fast_path_declines_malformed_statements_and_lark_reports_them():
    text = 'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 1 x 1 )\n'
    (toks,) = _statements(text)
    assert fast_classic(toks) is None
    src = DocumentParser().parse(text, ".")
    assert [d.code for d in src.diagnostics] == ["E101"]


def test_line_fast_path_falls_back_when_the_statement_continues_on_the_next_line():
    one = 'NEW "FDDObj.ReadLight" t( 0 0 C1 )\n# comment\n( 1 1 C1 )\nNEW "FDDObj.ReadLight" t( 0 0 C1 )\n'
    a = IncrementalParser(fast=True).update(one)
    b = IncrementalParser(fast=False).update(one)
    assert a.scene == b.scene and a.diagnostics == b.diagnostics
    assert [len(o.track) for o in a.scene.objects] == [2, 1]


def test_an_unclosed_statement_before_a_fast_line_is_blamed_on_its_new():
    text = 'sphere a {\n  NEW "FDDObj.ReadLight" t( 0 0 C1 )\n'
    for fast in (True, False):
        r = IncrementalParser(fast=fast).update(text)
        (d,) = [d for d in r.diagnostics if d.is_error]
        assert (d.code, d.span.start.line, d.span.start.character, d.span.end.character) == ("E101", 1, 2, 5)
