"""One kind, one place: every consumer of the language reads the kind table, and a new kind needs only
its IR class and its table entry.

`missing_pieces(kind)` checks, for one kind, every piece of the language side: the IR knows its
class, its keyword is reserved and in the grammar, extended and classic statements lower to it on
every parser path, its value checks run, `scene_to_text` and `fddc fmt` round-trip it, and the
docs table has its row. The torus is the demonstration of a kind added through the table: its IR
class and one entry (fdd_lang.kinds), nothing else on the language side; it passes the same checks,
and taking away any piece makes them name it.
"""

from __future__ import annotations

import typing
from pathlib import Path

import pytest

from fdd_lang import ir, keywords, kinds, parser, registry
from fdd_lang.compiler import IncrementalParser
from fdd_lang.fastpath import classic_line
from fdd_lang.fmt import format_text
from fdd_lang.keywords import EXTENDED_KEYWORDS, STATEMENT_WORDS
from fdd_lang.unparse import scene_to_text

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "language.md"


@pytest.fixture
def torus():
    return kinds.by_name("torus")


def _compile(text: str, fast: bool):
    return IncrementalParser(fast=fast).update(text)


def _sample_value(p: kinds.Param, i: int):
    """A value other than the default, of the parameter's type; numbers fall with the parameter's
    place i (a torus's tube must be less than its radius)."""
    if p.type in ("number",):
        return 2.5 / (i + 1)
    if p.type == "integer":
        return 2
    if p.type in ("vector", "color"):
        return (0.5, 0.25, 1.0)
    raise AssertionError(p.type)


def _extended_text(kind: kinds.Kind) -> tuple[str, dict]:
    """A statement declaring an object `x` of the kind with non-default values, and those values."""
    from fdd_lang.unparse import num, vec

    if kind.curve:
        values: dict = {"points": ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 1.0))}
        names = {p.name for p in kind.params}
        head = f"{kind.keyword} x {kind.shape}"
        if "degree" in names:
            values["degree"] = 2
            head += " degree 2"
        if "tangents" in names:
            values["tangents"] = ((1.0, 0.0, 0.0),) * 4
            body = "\n".join(f"  {vec(p)} tangent (1, 0, 0)" for p in values["points"])
        else:
            body = "\n".join(f"  {vec(p)}" for p in values["points"])
        tail = ""
        if "times" in names:
            values["times"] = (0.5, 1.0, 2.0)
            tail = " times (0.5, 1, 2)"
        return f"{head} {{\n{body}\n}}{tail}\n", values
    values = {}
    parts = [kind.keyword, "x"]
    for word, params in kind.words().items():
        parts.append(word)
        for p in params:
            v = _sample_value(p, len(values))
            values[p.name] = v
            parts.append(vec(v) if isinstance(v, tuple) else num(v))
    return " ".join(parts) + "\n", values


def _classic_text(kind: kinds.Kind) -> tuple[str, dict]:
    form = kind.classic
    if isinstance(form, kinds.CountedPoints):
        pts = ((0.0, 0.0, 0.0), (1.0, 0.0, 2.0), (2.0, 0.0, 0.0))
        groups = " ".join("( " + " ".join(f"{c:g}" for c in p) + " )" for p in pts)
        return f'NEW "{kind.generator}" 3 {groups} t( 0 1 C1 p 0 0 0 )\n', {form.param: pts}
    assert isinstance(form, kinds.Positional)
    values = {n: 2.0 + i for i, n in enumerate(form.names)}
    nums = " ".join(f"{v:g}" for v in values.values())
    return f'NEW "{kind.generator}" {nums} t( 0 1 C1 p 0 0 0 )\n', values


def missing_pieces(kind: kinds.Kind) -> list[str]:
    """What of the language side does not know `kind` (empty: everything does)."""
    out: list[str] = []
    name = kind.name
    if ir._CLASSES.get(kind.ir_class.__name__) is not kind.ir_class:
        out.append(f"{name}: the IR's JSON decoder does not know {kind.ir_class.__name__}")
    if kind.path != (name in ir.PATH_KINDS):
        out.append(f"{name}: ir.PATH_KINDS disagrees with the table (path={kind.path})")
    if kind.generator is not None and registry.PRIMITIVES.get(kind.generator) != (name, kind.classic_names()):
        out.append(f"{name}: the registry view (fdd_lang.registry.PRIMITIVES) lacks {kind.generator}")
    if not kind.curve and registry.OBJECT_PARAMS.get(kind.keyword) != tuple(kind.words()):
        out.append(f"{name}: the registry view (fdd_lang.registry.OBJECT_PARAMS) lacks '{kind.keyword}'")
    if kind.keyword not in STATEMENT_WORDS:
        out.append(f"{name}: keyword '{kind.keyword}' is not a statement word (fdd_lang.keywords)")
    grammar = parser.fill_grammar((ROOT / "fdd_lang" / "grammars" / "fdd.lark").read_text(encoding="utf-8"))
    if not kind.curve:
        rule = next(line for line in grammar.splitlines() if line.startswith("object_kind:"))
        if kind.keyword.upper() not in rule.split():
            out.append(f"{name}: the grammar's object_kind rule lacks {kind.keyword.upper()}")
        for word in kind.words():
            if word not in EXTENDED_KEYWORDS:
                out.append(f"{name}: parameter word '{word}' is not reserved in the extended language")
    # lowering: the extended statement, and the classic one, on the fast and the Lark path
    text, values = _extended_text(kind)
    want = kind.build(values)
    for fast in (True, False):
        r = _compile(text, fast)
        got = r.scene.object("x") if r.scene is not None else None
        if [d for d in r.diagnostics if d.is_error] or got is None or got.geometry != want:
            out.append(f"{name}: the extended statement does not lower to {want} (fast={fast}): "
                       f"{[d.message for d in r.diagnostics]}")
    if kind.generator is not None:
        ctext, cvalues = _classic_text(kind)
        cwant = kind.build(cvalues)
        if classic_line(ctext.rstrip("\n")) is None:
            out.append(f"{name}: the classic fast path declines `{ctext.strip()}`")
        for fast in (True, False):
            r = _compile(ctext, fast)
            objs = r.scene.objects if r.scene is not None else ()
            if ([d for d in r.diagnostics if d.is_error] or len(objs) != 1 or objs[0].geometry != cwant
                    or objs[0].name != f"{kind.prefix}_1"):
                out.append(f"{name}: the classic statement does not lower to {cwant} as "
                           f"{kind.prefix}_1 (fast={fast}): {[d.message for d in r.diagnostics]}")
    # a bad value is reported through the parameter's validator
    for p in kind.params:
        if p.validator is not None and p.type == "number":
            bad = ir.Object("x", kind.ir_class(**{**values, p.name: -1.0}))
            from fdd_lang.checks import check_scene

            found = [d for d in check_scene(ir.Scene((bad,))) if d.code == "E404"]
            if not any(f"{kind.name} {p.what} of 'x'" in d.message for d in found):
                out.append(f"{name}: no E404 for a negative {p.name} (validator not used by the checks)")
    # unparse and fmt round-trip
    r = _compile(text, True)
    if r.scene is not None and r.ok:
        try:
            again = _compile(scene_to_text(r.scene), True).scene
        except Exception as exc:  # noqa: BLE001 - reported as the missing piece
            again = None
            out.append(f"{name}: scene_to_text fails ({type(exc).__name__}: {exc})")
        if again is not None and again != r.scene:
            out.append(f"{name}: scene_to_text does not round-trip")
        formatted, errors = format_text(text)
        if errors or formatted is None or _compile(formatted, True).scene != r.scene:
            out.append(f"{name}: fddc fmt does not round-trip")
        elif format_text(formatted)[0] != formatted:
            out.append(f"{name}: fddc fmt is not idempotent")
    # the docs row
    row = next((line for line in kinds.markdown().splitlines() if line.startswith(f"| `{name}` |")), "")
    for part in (kind.keyword, kind.ir_class.__name__, *(p.name for p in kind.params),
                 *([kind.generator] if kind.generator else [])):
        if part not in row:
            out.append(f"{name}: the docs table's row lacks '{part}'")
    return out


@pytest.mark.parametrize("name", kinds.BUILTIN_KINDS)
def test_every_builtin_kind_is_known_everywhere(name):
    assert missing_pieces(kinds.by_name(name)) == []


def test_every_ir_geometry_class_has_a_kind():
    classes = {k.ir_class for k in kinds.KINDS.values()}
    missing = [c.__name__ for c in typing.get_args(ir.Geometry) if c not in classes]
    assert missing == [], f"IR geometry classes without a kind table entry: {missing}"


def test_docs_language_md_holds_the_generated_table():
    text = DOC.read_text(encoding="utf-8")
    assert kinds.with_table(text) == text, (
        "docs/language.md disagrees with the kind table: run `python -m fdd_lang.kinds_table --write`"
    )


def test_the_grammar_file_is_what_the_table_gives():
    text = (ROOT / "fdd_lang" / "grammars" / "fdd.lark").read_text(encoding="utf-8")
    assert parser.fill_grammar(text) == text, (
        "fdd.lark disagrees with the kind table: run `python -m fdd_lang.kinds_table --write`"
    )


def test_the_docs_table_names_every_displacement_and_texture():
    md = kinds.markdown()
    for d in kinds.DISPLACEMENTS.values():
        assert f"| `{d.name}` |" in md and all(p.name in md for p in d.params)
    for t in kinds.TEXTURES.values():
        assert f"| `{t.name}` | {t.doc} |" in md


# --------------------------------------------------------------------------- the torus


def test_a_registered_torus_is_known_everywhere(torus):
    assert missing_pieces(torus) == []


@pytest.mark.parametrize("fast", [True, False])
def test_torus_statements_lower_to_the_torus_on_every_path(torus, fast):
    text = "torus t radius 2 tube 0.5\ntorus u\n"
    r = _compile(text, fast)
    assert [d.code for d in r.diagnostics] == ["W501"]  # drawable, and no light: the role flag counts
    got = [(o.name, o.geometry) for o in r.scene.objects]
    assert got == [("t", ir.Torus(2.0, 0.5)), ("u", ir.Torus(1.0, 0.25))]
    assert ir.Scene.loads(r.scene.dumps()) == r.scene


def test_torus_round_trips_through_text_and_fmt(torus):
    text = "torus t radius 2 tube 0.5 {\n  track {\n    at 0: p (1, 0, 0)\n  }\n}\n"
    scene = _compile(text, True).scene
    out = scene_to_text(scene)
    assert "torus t radius 2 tube 0.5" in out
    assert _compile(out, True).scene == scene
    formatted, errors = format_text(text)
    assert errors == [] and formatted == text


def test_torus_values_are_checked_and_its_mistakes_reported(torus):
    r = _compile("torus t radius -1\ntorus u radius 1 tube 2\ntorus v height 2\n", True)
    assert [(d.code, d.message) for d in r.diagnostics if d.is_error] == [
        ("E404", "torus radius of 't' must be positive, got -1"),
        ("E404", "torus tube of 'u' must be less than its radius 1, got 2"),
        ("E205", "a torus has no parameter 'height' (it takes radius, tube, at, rotate)"),
    ]


@pytest.fixture
def no_torus(torus):
    kinds.unregister("torus")
    yield
    kinds.register(torus)


@pytest.mark.parametrize("fast", [True, False])
def test_an_unregistered_torus_is_unknown_again(no_torus, fast):
    assert "torus" not in STATEMENT_WORDS and "Torus" not in ir._CLASSES
    r = _compile("torus t radius 2 tube 0.5\n", fast)
    assert [d.code for d in r.diagnostics] == ["E101"]
    with pytest.raises(kinds.UnknownKind):
        kinds.build("torus", {})


def _break_decoder(monkeypatch):
    monkeypatch.delitem(ir._CLASSES, "Torus")


def _break_keyword(monkeypatch):
    STATEMENT_WORDS.discard("torus")  # as if the reserved words were written out by hand again
    return keywords._refresh


def _break_grammar(monkeypatch):
    fill = parser.fill_grammar  # as if the object rule were written by hand, without the torus
    monkeypatch.setattr(parser, "fill_grammar", lambda text: fill(text).replace(" | TORUS", ""))
    monkeypatch.setattr(parser, "_LARK", None)


def _break_unparse(monkeypatch):
    def refuse(p, v):
        raise ValueError("no word form")

    monkeypatch.setattr("fdd_lang.unparse._value", refuse)


def _break_checks(monkeypatch):
    torus = kinds.by_name("torus")
    torus.validators  # noqa: B018 - computed once, then held by the entry
    monkeypatch.setitem(torus.__dict__, "validators", ())


@pytest.mark.parametrize("brk,named", [
    (_break_decoder, "JSON decoder"),
    (_break_keyword, "statement word"),
    (_break_grammar, "object_kind rule"),
    (_break_unparse, "scene_to_text"),
    (_break_checks, "validator"),
])
def test_taking_a_piece_away_is_named(torus, monkeypatch, brk, named):
    restore = brk(monkeypatch)
    found = missing_pieces(torus)
    assert any(named in m for m in found), found
    monkeypatch.undo()
    if restore is not None:
        restore()
    parser._LARK = None  # the monkeypatched grammar may have built one
    assert missing_pieces(torus) == []


def test_registration_refuses_what_the_language_could_not_say():
    with pytest.raises(ValueError, match="already"):
        kinds.register(kinds.by_name("sphere"))
    bad = kinds.Kind("blob", ir.Torus, "blob", (), "wrong class")
    with pytest.raises(ValueError, match="kind must default to 'blob'"):
        kinds.register(bad)
    two = kinds.Kind("torus", ir.Torus, "torus", (
        kinds.Param("radius", "number", 1.0, word="radii"), kinds.Param("tube", "number", 1.0, word="radii")),
        "two values for one word")
    with pytest.raises(ValueError, match="only 'size'"):
        kinds.register(two)
    assert kinds.by_name("torus") is not two


def test_lookups_and_editor_data():
    assert [k.name for k in kinds.by_keyword("curve")] == ["hermite", "bspline"]
    assert kinds.by_shape("chain", "parabola") is kinds.by_name("parabola")
    assert kinds.by_generator("FDDObj.ReadCamera").params[1].name == "magnification"
    assert kinds.displacement_by_generator("FDDDis.NewWheel") is kinds.DISPLACEMENTS["wheel"]
    assert kinds.DISPLACEMENTS["wheel"].signature == ("v", "n")
    assert kinds.snippet(kinds.by_name("sphere")) == "sphere ${1:name} radius ${2:1}"
    assert kinds.snippet(kinds.by_name("plane")) == "plane ${1:name} size ${2:2} ${3:2}"
    with pytest.raises(kinds.UnknownKind):
        kinds.by_name("teapot")


def test_the_statement_list_of_messages_names_a_registered_kind(torus):
    (d,) = _compile("oops\n", True).diagnostics
    assert d.code == "E101" and ", torus, curve" in d.message
