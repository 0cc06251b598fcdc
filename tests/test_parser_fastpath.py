"""The classic fast path and the Lark path must build the same trees, diagnostics and IR.

The statements compared are generated from the kind table: every classic generator with right
and wrong parameters, every classic displacement with right and wrong counts, quoted and bare,
and every optional clause of a state, so a kind or displacement added to the table is covered
without touching this file.
"""

from __future__ import annotations

import glob
import itertools
import os
import random

import pytest

from fdd_lang import kinds
from fdd_lang.compiler import DocumentParser, IncrementalParser
from fdd_lang.fastpath import classic_line
from fdd_lang.lexer import normalize, scan_line
from fdd_lang.parser import parse_statement
from fdd_lang.statements import split, statement_tokens

EXAMPLES = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "..", "examples", "*.fdd")))
NUMBERS = ["0", "1", "-1", "2.5", "-0.125", "10", "1e-3", "+3", "7", "1.5E+2"]


def _tokens(line: str):
    scan = scan_line(line, False)
    (st,) = [s for s in split([scan]).statements if not s.junk]
    return statement_tokens([scan], st)


def _quoted(gen: str, rnd: random.Random) -> str:
    return gen if rnd.random() < 0.3 else f'"{gen}"'


def classic_params(kind: kinds.Kind, rnd: random.Random) -> list[str]:
    """Right parameters for the kind's classic form, and wrong ones (lowering reports those)."""
    num = lambda: rnd.choice(NUMBERS)  # noqa: E731
    form = kind.classic
    if isinstance(form, kinds.CountedPoints):
        n = form.minimum + rnd.randint(0, 2)
        pts = " ".join(f"( {num()} {num()} {num()} )" for _ in range(n))
        return [f"{n} {pts}", f"{n + 1} {pts}", pts, "1.5 ( 1 2 3 ) ( 4 5 6 )", f"{n} " + "( 1 2 ) " * n,
                "( )"]
    assert isinstance(form, kinds.Positional)
    right = " ".join(num() for _ in form.names)
    fewer = " ".join(num() for _ in form.names[1:])
    return [right, right + " 1", fewer, f"( {right} )".replace("(  )", "( )")]


def state_items(rnd: random.Random, i: int) -> list[str]:
    """Every item a classic state can hold, for every classic displacement, right and wrong."""
    num = lambda: rnd.choice(NUMBERS)  # noqa: E731
    items = [f"p {num()} {num()} {num()}", f"p k{i}", f"l k{i}", f"l k{i} target", f"l k{i} derivative",
             f"va {num()}", f"vb {num()}", 'd "FDDDis.NewTeapot" 1 2 3']
    for gen, d in kinds.displacement_generators().items():
        items.append(f"d {_quoted(gen, rnd)} " + " ".join(num() for _ in range(d.flat_count)))
        items.append(f"d {_quoted(gen, rnd)} " + " ".join(num() for _ in range(d.flat_count - 1)))
    return items


def generated_lines(seed: int) -> list[str]:
    """One statement per line, from the table: each generator x each parameter form x state forms."""
    rnd = random.Random(seed)
    lines = ["FDDScript.Gen"]
    gens = [*kinds.generators().items(), ("FDDObj.ReadTeapot", kinds.by_name("sphere"))]
    for i, ((gen, kind), interp) in enumerate(itertools.product(gens, ["C0", "C1", "C2"])):
        for params in classic_params(kind, rnd):
            states = []
            items = state_items(rnd, i)
            rnd.shuffle(items)
            for k in range(rnd.randint(0, 3)):
                chosen = " ".join(items[k * 3 : k * 3 + rnd.randint(0, 3)])
                states.append(f"( {k} {k + rnd.random():.3f} {interp} {chosen} )")
            sep = rnd.choice([" ", "  "])
            lines.append(f"NEW {_quoted(gen, rnd)} {params} t" + rnd.choice(["", " "]) + sep.join(states))
        # every item alone, so none is left to chance
        for item in state_items(rnd, i):
            lines.append(f'NEW "{gen}" {classic_params(kind, rnd)[0]} t( 0 1 {interp} {item} )')
    return lines


def _same_node(line: str) -> bool:
    fast = classic_line(line)
    if fast is None:
        return False
    slow = parse_statement(_tokens(line))
    assert slow.diags == () and slow.end_error is None, line
    assert slow.node == fast, line
    return True


def _same_result(text: str) -> None:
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
        assert [[d.span for d in s.displacements] for s in oa.track] == [
            [d.span for d in s.displacements] for s in ob.track
        ]
        assert [s.look_at.span for s in oa.track if s.look_at] == [
            s.look_at.span for s in ob.track if s.look_at
        ]


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.slow
def test_every_generated_statement_takes_the_fast_path_and_builds_the_lark_node(seed):
    lines = generated_lines(seed)[1:]
    declined = [line for line in lines if not _same_node(line)]
    assert declined == []


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.slow
def test_generated_scenes_give_the_same_ir_spans_and_diagnostics(seed):
    lines = generated_lines(seed)
    keys = [f"NEW FDDObj.ReadKey t( 0 0 C1 p {i} 0 0 )" for i in range(len(lines))]
    text = "\n".join([lines[0], *keys, *lines[1:]]) + "\n~\n"
    _same_result(text)
    codes = {d.code for d in IncrementalParser().update(text).diagnostics}
    assert {"E201", "E202", "E204", "E205", "E304"} <= codes  # the wrong forms were really generated


def test_every_generator_and_displacement_was_generated():
    text = "\n".join(generated_lines(0))
    for gen in [*kinds.generators(), *kinds.displacement_generators()]:
        assert gen in text


@pytest.mark.parametrize("path", EXAMPLES)
def test_fast_and_lark_paths_agree_on_examples(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    for line in normalize(text).split("\n"):
        _same_node(line)
    a = IncrementalParser(path, fast=True).update(text)
    b = IncrementalParser(path, fast=False).update(text)
    assert a.scene == b.scene and a.diagnostics == b.diagnostics


@pytest.mark.parametrize(
    "line",
    [
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 1 x 1 )',  # a syntax error
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p t )',  # a reserved word as a name
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 l C1 )',
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 ) # a comment',
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 ) ~',
        'NEW FDDScript.Sphere 1 t',  # a header, not a generator
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p k.x )',
        'NEW "FDDObj.ReadSphère" 1 t',  # not ASCII
    ],
)
def test_the_fast_path_declines_what_it_does_not_read_and_both_paths_agree(line):
    assert classic_line(line) is None
    _same_result(line + "\n")


def test_a_malformed_statement_is_reported_by_lark():
    src = DocumentParser().parse('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 1 x 1 )\n', ".")
    assert [d.code for d in src.diagnostics] == ["E101"]


def test_line_fast_path_falls_back_when_the_statement_continues_on_the_next_line():
    one = 'NEW "FDDObj.ReadLight" t( 0 0 C1 )\n# comment\n( 1 1 C1 )\nNEW "FDDObj.ReadLight" t( 0 0 C1 )\n'
    _same_result(one)
    a = IncrementalParser(fast=True).update(one)
    assert [len(o.track) for o in a.scene.objects] == [2, 1]


def test_an_unclosed_statement_before_a_fast_line_is_blamed_on_its_new():
    text = 'sphere a {\n  NEW "FDDObj.ReadLight" t( 0 0 C1 )\n'
    for fast in (True, False):
        r = IncrementalParser(fast=fast).update(text)
        (d,) = [d for d in r.diagnostics if d.is_error]
        assert (d.code, d.span.start.line, d.span.start.character, d.span.end.character) == ("E101", 1, 2, 5)
