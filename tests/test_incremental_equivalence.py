"""Random edit sequences: every version the incremental compiler gives equals a compile from scratch.

`IncrementalParser.update` reuses lines, statements, lowered objects (shifted when they only
moved, renamed when a classic auto number changed) and per-object check results; none of that
may show. After each edit the scene's JSON (every span included) and the diagnostics (ranges,
messages, related information) must be exactly those of `compile_text` on the same text.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from line_edits import random_edit

from fdd_lang import compile_text
from fdd_lang.compiler import CompileResult, IncrementalParser

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.fdd"))

#: lines an edit may insert: valid ones of both dialects, and ones that make each kind of finding
POOL = [
    'NEW "FDDObj.ReadSphere" 0.5 t( 0 1 C1 p 1 2 3 ) ( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 2 )',
    'NEW "FDDObj.ReadSphere" 0.7 t( 0 1 C1 p 1 2 3 ) ( 0.5 3 C1 p 0 0 0 )',  # E302 (names a line)
    'NEW "FDDObj.ReadSphere" -1 t( 0 1 C1 p 1 2 3 )',  # E404 from the kind table
    'NEW "FDDObj.ReadCylinder" 1 2 t( 3 1 C1 p 0 0 1 )',  # E301
    'NEW "FDDObj.ReadSphere" 1 t( 2 3 C1 p 0 0 0 ) ( 0 1 C1 p 1 1 1 )',  # E303
    "sphere s1 radius 0.5 { track { at 0 .. 1: p (1, 2, 1) at 2 .. 3: p (1, 0, 2) va 5 } }",  # E305
    "sphere s2 radius 0.5 { track { at 0: p lamp l s1 target } }",
    "sphere s1 radius 1",  # E211 when s1 exists
    "key k at (0, 0, 0)",  # W504 while unused
    "key k2 at (0, 0, 5)",
    "sphere up radius 1 { track { at 0: p k l k2 target } }",  # W502: k2 straight above k
    "sphere loop1 radius 1 in loop2",
    "sphere loop2 radius 1 in loop1",  # E213
    "sphere q1 radius 1 { track { at 0: p q2 } }",
    "sphere q2 radius 1 { track { at 0: p q1 } }",  # E214
    "sphere lost radius 1 in nowhere",  # E210
    "sphere Lamp2 radius 1 in lamp2",  # E210 with a did-you-mean
    "light lamp at (0, -5, 6)",
    "light lamp2 at (0, 5, 6)",
    "cut 1 lamp",  # E212
    "let r = 2",
    "let r = 3",
    "sphere uses_r radius r",
    "scene { duration 2 }",  # W503 for later states
    "sphere pic radius 1 { surface { at 0: picture \"missing.png\" } }",  # E403
    "sphere s3 radius 0.5 {",  # an open brace: the rest is one damaged statement
    "}",
    "  track { at 0: p (0, 0, 1) }",
    "(* a comment",
    "*)",
    "@@@",
    "",
]


def _lines_of(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").split("\n")


def _generated(seed: int) -> list[str]:
    rnd = random.Random(seed)
    out = ["light lamp at (0, -5, 6)"]
    for i in range(30):
        if rnd.random() < 0.5:
            out.append(
                f'NEW "FDDObj.ReadSphere" 0.{i % 9 + 1} t( 0 1 C1 p {i} {i % 7} 1 ) '
                f'( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 {i % 3 + 1} va 1 )'
            )
        else:
            out.append(
                f"sphere g{i} radius 0.5 {{ track {{ at 0 .. 1: p ({i}, {i % 7}, 1) "
                f"d wheel((0, 0, 1), {i % 3 + 1}) at 2 .. 3: p (1, {i}, 2) va 1 }} }}"
            )
    return out


def _change(rnd: random.Random, line: str) -> str:
    """A digit changed (the statement keeps its shape), else a space appended."""
    digits = [k for k, c in enumerate(line) if c.isdigit()]
    if not digits:
        return line + " "
    k = rnd.choice(digits)
    return line[:k] + str(rnd.randrange(10)) + line[k + 1 :]


EDITS = ["insert", "insert", "delete", "change", "duplicate", "swap", "top", "block", "join"]


def _edit(rnd: random.Random, lines: list[str], pool: list[str]) -> None:
    """One random edit of `lines`, in place."""
    random_edit(rnd, lines, pool, EDITS, _change)


def _same(inc: CompileResult, ref: CompileResult, text: str) -> None:
    assert (inc.scene is None) == (ref.scene is None), text
    if ref.scene is not None:
        assert inc.scene.to_json() == ref.scene.to_json(), text  # spans included
    assert inc.diagnostics == ref.diagnostics, text


def _run(lines: list[str], file: str, seed: int, steps: int) -> None:
    rnd = random.Random(seed)
    base = str(Path(file).parent)
    pool = POOL + [ln for ln in lines if ln.strip()]
    ip = IncrementalParser(file, base)
    for _ in range(steps):
        text = "\n".join(lines)
        _same(ip.update(text), compile_text(text, file, base_dir=base), text)
        _edit(rnd, lines, pool)


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_random_edits_of_an_example(example: Path) -> None:
    _run(_lines_of(example), str(example), seed=len(example.name), steps=40)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_edits_of_a_generated_scene(seed: int, tmp_path: Path) -> None:
    _run(_generated(seed), str(tmp_path / "gen.fdd"), seed=seed, steps=60)


def test_an_inserted_line_moves_the_rest_without_lowering_it(tmp_path: Path) -> None:
    """The work an inserted line costs: one statement parsed, nothing after it lowered again."""
    lines = _generated(7)
    ip = IncrementalParser(str(tmp_path / "m.fdd"), str(tmp_path))
    ip.update("\n".join(lines))
    lines.insert(10, "sphere fresh radius 1")
    text = "\n".join(lines)
    inc = ip.update(text)
    assert ip.stats.reparsed == 1 and ip.stats.lowered == 1
    _same(inc, compile_text(text, str(tmp_path / "m.fdd"), base_dir=str(tmp_path)), text)
    lines.insert(5, 'NEW "FDDObj.ReadSphere" 1 t( 0 1 C1 p 0 0 0 )')  # later classic auto names shift
    text = "\n".join(lines)
    inc = ip.update(text)
    assert ip.stats.lowered == 1
    _same(inc, compile_text(text, str(tmp_path / "m.fdd"), base_dir=str(tmp_path)), text)


def test_random_edits_of_an_included_file(tmp_path: Path) -> None:
    """Statements of an included file move and change too (the editor's unsaved text, via `reader`);
    the same text on disk compiled from scratch gives the same result."""
    rnd = random.Random(11)
    main = tmp_path / "main.fdd"
    inc = tmp_path / "inc.fdd"
    main_lines = ['include "inc.fdd"', *(_generated(5)[1:8]), "sphere tail radius 1 in g3"]
    inc_lines = _generated(6)
    main.write_text("\n".join(main_lines), encoding="utf-8")
    version = [0]

    def reader(path: str):
        assert path == str(inc)
        return ("editor", version[0]), "\n".join(inc_lines)

    ip = IncrementalParser(str(main), str(tmp_path), reader=reader)
    for _ in range(40):
        inc.write_text("\n".join(inc_lines), encoding="utf-8")
        text = "\n".join(main_lines)
        _same(ip.update(text), compile_text(text, str(main), base_dir=str(tmp_path)), text)
        version[0] += 1
        _edit(rnd, inc_lines, POOL + inc_lines)
        if rnd.random() < 0.3:
            _edit(rnd, main_lines, POOL)


def _dialect_lines(dialect: str, n: int, offset: int = 0) -> list[str]:
    if dialect == "classic":
        return [
            f'NEW "FDDObj.ReadSphere" 0.{(i + offset) % 9 + 1} t( 0 1 C1 p {i} {i % 7} 1 ) '
            f'( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 {i % 3 + 1} va 1 )'
            for i in range(n)
        ]
    return [
        f"sphere {dialect[0]}{i + offset} radius 0.5 {{ track {{ at 0 .. 1: p ({i}, {i % 7}, 1) "
        f"d wheel((0, 0, 1), {i % 3 + 1}) at 2 .. 3: p (1, {i}, 2) va 1 }} }}"
        for i in range(n)
    ]


@pytest.mark.parametrize("dialect", ["classic", "extended"])
def test_inserted_deleted_and_pasted_lines_at_several_positions_with_an_include(dialect: str,
                                                                                tmp_path: Path) -> None:
    """The edits the benchmark times, at the top, next to the include, in the middle and at the end;
    a pasted block holds findings (one naming a line, E302), a multi-line statement and a comment."""
    (tmp_path / "inc.fdd").write_text(
        "key k at (0, 0, 1)\nsphere inside radius 1 in k {\n  track { at 0: p (1, 0, 0) }\n}\n",
        encoding="utf-8",
    )
    main = str(tmp_path / "main.fdd")
    lines = ["light lamp at (0, -5, 6)", 'include "inc.fdd"', *_dialect_lines(dialect, 24),
             "sphere after radius 1 in inside { track { at 0: p k } }"]
    block = [*_dialect_lines(dialect, 6, offset=100), POOL[1], POOL[4], "(* pasted", "*)",
             "sphere multi radius 0.5 {", "  track { at 0: p (0, 0, 1) }", "}", POOL[7]]
    ip = IncrementalParser(main, str(tmp_path))

    def check() -> None:
        text = "\n".join(lines)
        _same(ip.update(text), compile_text(text, main, base_dir=str(tmp_path)), text)

    check()
    for at in (0, 1, 2, 13, len(lines) - 1, len(lines)):
        lines.insert(at, _dialect_lines(dialect, 1, offset=500 + at)[0])
        check()
        del lines[at]
        check()
        lines[at:at] = block
        check()
        del lines[at + 3]  # a line of the pasted block deleted again
        check()
        del lines[at : at + len(block) - 1]
        check()
        if at < len(lines):
            del lines[at]  # a line of the scene deleted, then put back
            check()
            lines.insert(at, _dialect_lines(dialect, 1, offset=at)[0])
            check()


def test_a_moved_statement_keeps_its_objects_and_its_spans_follow(tmp_path: Path) -> None:
    """Lines inserted above a statement cost one anchor move: its objects are the same objects, and
    their spans (resolved through the statement's anchor) name the new lines; a scene pickles with
    plain spans equal to them."""
    import pickle

    from fdd_lang.span import AnchoredSpan, Span

    lines = _dialect_lines("extended", 10)
    file = str(tmp_path / "m.fdd")
    ip = IncrementalParser(file, str(tmp_path))
    before = ip.update("\n".join(lines)).scene
    assert before is not None
    lines[0:0] = ["", "(* two new lines *)"]
    after = ip.update("\n".join(lines)).scene
    assert after is not None and ip.stats.lowered == 0
    assert all(a is b for a, b in zip(after.objects, before.objects, strict=True))
    span = after.objects[3].track[1].span
    assert isinstance(span, AnchoredSpan) and span.start.line == 5
    plain = pickle.loads(pickle.dumps(after))
    assert type(plain.objects[3].track[1].span) is Span and plain.objects[3].track[1].span == span
    assert plain.to_json() == compile_text("\n".join(lines), file, base_dir=str(tmp_path)).scene.to_json()


def test_anchored_spans_equal_plain_ones_and_renamed_copies_share_slots() -> None:
    """An AnchoredSpan is equal to, and hashes like, the plain Span of its place, before and after
    its anchor moves; `cparse.replaced` copies IR objects with other names, every other slot
    shared, and refuses what it cannot copy so."""
    from fdd_lang import ir
    from fdd_lang.native import cparse
    from fdd_lang.span import Anchor, AnchoredSpan, Pos, Span, shifted

    anchor = Anchor(10)
    a = AnchoredSpan("f.fdd", anchor, 1, 2, 1, 7)
    plain = Span("f.fdd", Pos(11, 2), Pos(11, 7))
    assert a == plain and plain == a and hash(a) == hash(plain)
    assert shifted(a, 5) is a  # it moves with its anchor, never by a shift
    anchor.line = 20
    assert a.start == Pos(21, 2) and a.plain() == Span("f.fdd", Pos(21, 2), Pos(21, 7))
    o = ir.Object("ball", ir.Sphere(1.0), span=a)
    name = ir.Object.__dict__["name"]
    p = ir.Object("pin", ir.Sphere(2.0), parent=ir.Ref("ball", a), span=a)
    c, d = cparse.replaced([o, p], ["ball2", "pin2"], name)
    assert type(c) is ir.Object and c.name == "ball2" and o.name == "ball" and d.name == "pin2"
    assert all(getattr(c, f) is getattr(o, f) for f in ir.Object.__slots__ if f != "name")
    assert all(getattr(d, f) is getattr(p, f) for f in ir.Object.__slots__ if f != "name")
    made = ir.Object("ball2", ir.Sphere(1.0), span=a)
    assert c == made and hash(c) == hash(made)
    del o, p  # the copies hold their own references
    assert c.geometry == ir.Sphere(1.0) and d.parent == ir.Ref("ball", a)
    with pytest.raises(ValueError, match="as many values"):
        cparse.replaced([c], [], name)
    with pytest.raises(TypeError, match="a Pos among"):
        cparse.replaced([c, Pos(0, 0)], ["x", "y"], name)
    with pytest.raises(TypeError, match="member descriptor"):
        cparse.replaced([c], ["x"], "name")
    with pytest.raises(TypeError, match="not a slotted class"):
        cparse.replaced([], [], type("Loose", (), {"__slots__": ("name", "__dict__")}).__dict__["name"])


def test_anchored_builds_the_same_span_as_the_constructor() -> None:
    """`span.anchored` (lowering's constructor, without `__init__`) makes the AnchoredSpan the class
    makes, keeping the syntax tree's tuple; both move with their anchor."""
    import copy

    from fdd_lang.span import Anchor, AnchoredSpan, Pos, Span, anchored

    anchor = Anchor(3)
    r = (0, 4, 2, 1)
    a, b = anchored("f.fdd", anchor, r), AnchoredSpan("f.fdd", anchor, *r)
    assert type(a) is AnchoredSpan and a.r is r and a == b and hash(a) == hash(b)
    assert (a.file, a.start, a.end) == ("f.fdd", Pos(3, 4), Pos(5, 1))
    assert repr(a) == repr(b) == repr(Span("f.fdd", Pos(3, 4), Pos(5, 1)))
    anchor.line = 7
    assert a.start == b.start == Pos(7, 4) and a.end == Pos(9, 1) and copy.deepcopy(a) is a
