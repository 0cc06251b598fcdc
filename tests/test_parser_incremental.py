"""The incremental parser: an edit re-parses only the statements it touched, with a cold parse's result."""

from __future__ import annotations

from fdd_lang import compile_text
from fdd_lang.compiler import IncrementalParser

BASE = (
    "\n".join(
        ["FDDScript.Inc"]
        + [
            f'NEW "FDDObj.ReadSphere" {i % 3 + 1} t( 0 0 C1 p {i} 0 1 ) '
            f'( 5 7 C1 d "FDDDis.NewSalto" 1 0 0 {i} )'
            for i in range(40)
        ]
        + [
            "sphere ball radius 2 {",
            "  track {",
            "    at 0: p (0, 0, 1)",
            "    at 3: p (1, 1, 1)",
            "  }",
            "}",
            "light lamp at (0, 0, 9)",
        ]
    )
    + "\n"
)


def _same(a, b) -> None:
    assert a.scene == b.scene
    assert a.diagnostics == b.diagnostics
    for x, y in zip(a.scene.objects, b.scene.objects, strict=True):
        assert (x.span, x.name_span, [s.span for s in x.track]) == (
            y.span,
            y.name_span,
            [s.span for s in y.track],
        )


def test_first_update_parses_everything_then_nothing():
    ip = IncrementalParser("inc.fdd")
    ip.update(BASE)
    assert ip.stats.reparsed == ip.stats.statements == 43
    ip.update(BASE)
    assert ip.stats.reparsed == 0 and ip.stats.lowered == 0


def test_editing_one_statement_reparses_only_it():
    ip = IncrementalParser("inc.fdd")
    ip.update(BASE)
    edited = BASE.replace("p 17 0 1", "p 17 0 2")
    r = ip.update(edited)
    assert ip.stats.reparsed == 1 and ip.stats.lowered == 1
    assert r.scene.object("sphere_18").track[0].position.point == (17.0, 0.0, 2.0)
    _same(r, compile_text(edited, "inc.fdd"))


def test_editing_inside_a_multi_line_statement_reparses_that_statement():
    ip = IncrementalParser("inc.fdd")
    ip.update(BASE)
    edited = BASE.replace("at 3: p (1, 1, 1)", "at 4: p (1, 1, 1)")
    r = ip.update(edited)
    assert ip.stats.reparsed == 1
    assert [s.ta for s in r.scene.object("ball").track] == [0.0, 4.0]
    _same(r, compile_text(edited, "inc.fdd"))


def test_inserting_lines_shifts_spans_without_reparsing():
    ip = IncrementalParser("inc.fdd")
    ip.update(BASE)
    edited = "# a new comment\n\n" + BASE
    r = ip.update(edited)
    assert ip.stats.reparsed == 0
    assert r.scene.object("lamp").span.start.line == 49
    _same(r, compile_text(edited, "inc.fdd"))


def test_errors_come_and_go_with_edits():
    ip = IncrementalParser("inc.fdd")
    assert ip.update(BASE).ok
    broken = BASE.replace("at 3: p (1, 1, 1)", "at 3: p (1, 1 1)")
    r = ip.update(broken)
    assert [d.code for d in r.diagnostics if d.is_error] == ["E101"]
    _same(r, compile_text(broken, "inc.fdd"))
    assert ip.update(BASE).ok


def test_changing_a_constant_relowers_the_statements_using_it():
    text = "let r = 1\nsphere a radius r\nsphere b radius 2\n"
    ip = IncrementalParser()
    ip.update(text)
    r = ip.update(text.replace("let r = 1", "let r = 5"))
    assert r.scene.object("a").geometry.radius == 5.0
    assert ip.stats.reparsed == 1


def test_a_one_shot_parse_lets_the_line_scans_go_and_finds_the_same():
    """One-shot, each line's scan is let go once its statements are parsed: the same units and
    diagnostics, the unterminated comment at the end (E104) included."""
    from fdd_lang.compiler import DocumentParser

    text = (
        "sphere a radius 1 { track { at 0: p (0, 0, 0) } } sphere b radius 2\n"
        "# a comment between statements\n"
        "light sun at (0, 0, 9)\n"
        "cylinder c radius 1 height\n"
        "  2 { track { at 0: p (1, 2, 3)\n"
        "at 1: p (3, 2, 1) } }\n"
        "sphere d radius (* still open\n"
        "and on\n"
    )
    streamed, kept = DocumentParser(one_shot=True), DocumentParser()
    a, b = streamed.parse(text, "."), kept.parse(text, ".")
    assert [u.node for u in a.units] == [u.node for u in b.units] and len(a.units) == 5
    assert a.diagnostics == b.diagnostics and any(d.code == "E104" for d in a.diagnostics)
    assert len(streamed.lines) == 0 and len(kept.lines) > 0
