"""The plain LALR pass (no recovery) builds exactly what Lark's interactive parser builds.

Every statement goes first through `_parse_plain`; only the ones it rejects reach the interactive
parser with recovery. Here both run on the same statements: well-formed ones must give equal nodes
(spans included: syntax nodes are tuples holding their spans), and the plain pass may reject only
statements in which the interactive parser finds a syntax error.
"""

from __future__ import annotations

import glob
import importlib.util
import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lark import Transformer

from fdd_lang import compile_text
from fdd_lang.compiler import IncrementalParser
from fdd_lang.lexer import normalize, scan_line, scan_lines
from fdd_lang.native import cparse
from fdd_lang.parser import _MISS, _parse_plain, convert, parse_tokens
from fdd_lang.statements import split, statement_tokens

ROOT = os.path.join(os.path.dirname(__file__), "..")
EXAMPLES = sorted(glob.glob(os.path.join(ROOT, "examples", "*.fdd")))

# the benchmark's scene generators (benchmarks/ is not a package on the test path)
_spec = importlib.util.spec_from_file_location(
    "bench_frontend", os.path.join(ROOT, "benchmarks", "bench_frontend.py")
)
_bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_bench)
classic_scene, extended_scene = _bench.classic_scene, _bench.extended_scene


def _statements(text: str):
    lines = normalize(text).split("\n")
    scans = []
    in_comment = False
    for line in lines:
        s = scan_line(line, in_comment)
        scans.append(s)
        in_comment = s.in_comment_after
    return [statement_tokens(scans, st) for st in split(scans).statements if not st.junk]


def _compare(text: str) -> tuple[int, int]:
    """(statements the plain pass parsed, statements it left to recovery); asserts they agree."""
    plain = rejected = 0
    for rel in _statements(text):
        first = next((t for _, t in rel if t.kind != "COMMENT"), None)
        classic = first is not None and first.text == "NEW"
        tokens, lex, tainted = convert(rel, classic)
        if not tokens:
            continue
        ref = parse_tokens(tokens, classic, lex, tainted)
        node = _parse_plain(tokens)
        if node is _MISS:
            rejected += 1
            assert len(ref.diags) > len(lex) or ref.end_error is not None, rel
        else:
            plain += 1
            assert len(ref.diags) == len(lex) and ref.end_error is None and ref.damage is None
            assert node == ref.node
    return plain, rejected


def _compare_at(text: str) -> int:
    """`Table.parse_at` (tokens made objects only where Python takes them) against conversion and the
    plain pass over Token objects, statement by statement; the statements it parsed."""
    from fdd_lang.parser import _CLASSIC_TYPES, _EXTENDED_TYPES, _PUNCT_TYPES, _table

    scans = scan_lines(normalize(text).split("\n"))
    parsed = 0
    for stmt in split(scans).statements:
        if stmt.junk or stmt.fast:
            continue
        where = (scans, stmt.line, stmt.index, stmt.end_line, stmt.end_index, _CLASSIC_TYPES, _EXTENDED_TYPES,
                 _PUNCT_TYPES)
        node, tokens, diags, tainted, classic = _table().parse_at(*where)
        ref_tokens, ref_diags, ref_tainted, ref_classic = cparse.convert_range(*where)
        ref = _parse_plain(ref_tokens) if ref_tokens else _MISS
        assert (diags, tainted, classic) == (ref_diags, ref_tainted, ref_classic)
        if ref is _MISS:
            assert node is _MISS and tokens == ref_tokens
            assert [(t.type, t.line, t.column, t.end_line, t.end_column) for t in tokens] == [
                (t.type, t.line, t.column, t.end_line, t.end_column) for t in ref_tokens]
        else:
            assert node == ref and tokens is None
            parsed += 1
    return parsed


@pytest.mark.parametrize("path", EXAMPLES)
def test_plain_pass_equals_lark_on_examples(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    plain, rejected = _compare(text)
    assert plain > 0 and rejected == 0
    assert _compare_at(text) == plain


@pytest.mark.parametrize(
    "text",
    [
        extended_scene(30),
        extended_scene(30, hierarchy=True),
        extended_scene(30, displacements=False),
        classic_scene(30),
    ],
    ids=["extended", "hierarchy", "no-displacements", "classic"],
)
def test_plain_pass_equals_lark_on_benchmark_scenes(text):
    plain, rejected = _compare(text)
    assert plain > 30 and rejected == 0
    assert _compare_at(text) == plain
    assert compile_text(text).ok


def test_plain_pass_rejects_a_broken_statement_and_recovery_reports_it():
    text = "sphere s radius 1 { track { at 0 p (1, 2, 3) } }\n"
    plain, rejected = _compare(text)
    assert (plain, rejected) == (0, 1)
    r = compile_text(text)
    assert [(d.code, d.message) for d in r.diagnostics if d.code[0] == "E"] == [
        ("E101", "expected ':' before 'p'")
    ]


_WORDS = [
    "sphere", "s", "radius", "1", "2.5", "{", "}", "(", ")", ",", ":", "..", "track", "surface", "at", "p",
    "d", "l", "rotate", "wheel", "C0", "C1", "va", "in", "let", "=", "x", "+", "-", "*", "^", "color",
    "diffuse", "curve", "hermite", "tangent", "chain", "parabola", "times", "displacement", "cut", "scene",
    "fps", "size", "title", '"t"', "NEW", '"FDDObj.ReadSphere"', "t(", "0", "#c\n", "\n", "@",
]


@settings(max_examples=int(os.environ.get("FDD_HYPOTHESIS_EXAMPLES", "60")), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_WORDS), max_size=50).map(" ".join))
def test_plain_pass_equals_lark_on_any_text(text):
    plain, _ = _compare(text)
    assert _compare_at(text) == plain
    a = IncrementalParser(fast=True).update(text)
    b = IncrementalParser(fast=False).update(text)
    assert a.scene == b.scene and a.diagnostics == b.diagnostics


_COMPILE = "from fdd_lang import compile_text; print(compile_text('sphere s radius 1').ok)"
_LARK_LOADED = "import sys; print('lark' in sys.modules)"
_CACHES = ["grammar-py{0}{1}-lark{2}.lark-cache", "table-py{0}{1}-{3}.marshal"]


def _cache_names() -> list[str]:
    import lark

    from fdd_lang.parser import _tree_tag

    return sorted(n.format(*sys.version_info[:2], lark.__version__, _tree_tag()) for n in _CACHES)


def test_two_checkouts_keep_a_table_each():
    """One cache folder, two trees (a worktree and the main checkout): one file would be rebuilt by
    each in turn, every process paying Lark's import and the table's rebuild."""
    import fdd_lang.parser as P

    here = P._tree_tag()
    try:
        P.__file__, saved = "/elsewhere/fdd_lang/parser.py", P.__file__
        other = P._tree_tag()
    finally:
        P.__file__ = saved
    assert here != other and len(here) == 8 and P._tree_tag() == here


def test_the_compiled_grammar_and_table_are_cached_in_the_user_cache_folder(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    loaded = []
    for _ in range(2):  # the first run writes the caches, the second reads the table
        p = subprocess.run([sys.executable, "-c", f"{_COMPILE}; {_LARK_LOADED}"], env=env,
                           capture_output=True, text=True)
        assert p.stderr == ""
        ok, lark_loaded = p.stdout.split()
        assert ok == "True"
        loaded.append(lark_loaded == "True")
    assert sorted(f.name for f in (tmp_path / "fdd").iterdir()) == _cache_names()
    assert loaded == [True, False]  # with the table stored, a well-formed file never imports Lark


def test_a_syntax_error_loads_lark_for_the_recovery(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    code = "from fdd_lang import compile_text; print(compile_text('sphere s radius {').ok); " + _LARK_LOADED
    for _ in range(2):
        p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert (p.stdout, p.stderr) == ("False\nTrue\n", "")


def test_an_unusable_cache_folder_costs_nothing_but_time(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    env = {**os.environ, "XDG_CACHE_HOME": str(blocker / "below-a-file")}
    p = subprocess.run([sys.executable, "-c", _COMPILE], env=env, capture_output=True, text=True)
    assert (p.stdout, p.stderr) == ("True\n", "")


@pytest.mark.parametrize("damage", ["truncate", "garbage", "other key"])
def test_a_damaged_or_stale_cache_is_rebuilt(tmp_path, damage):
    import marshal

    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    subprocess.run([sys.executable, "-c", _COMPILE], env=env, check=True, capture_output=True)
    caches = sorted((tmp_path / "fdd").iterdir())
    good = {c.name: c.read_bytes() for c in caches}
    for c in caches:
        if damage == "truncate":
            c.write_bytes(good[c.name][:200])
        elif damage == "garbage":
            c.write_bytes(b"\x00garbage" * 30)
        elif c.suffix == ".marshal":  # a table stored for another grammar: same shape, other key
            key, data = marshal.loads(good[c.name])
            c.write_bytes(marshal.dumps((key + b" changed", data)))
    p = subprocess.run([sys.executable, "-c", _COMPILE], env=env, capture_output=True, text=True)
    assert (p.stdout, p.stderr) == ("True\n", "")
    table = next(c for c in caches if c.suffix == ".marshal")
    # rebuilt for this grammar (Lark's state numbers may differ between builds, so not byte for byte)
    assert marshal.loads(table.read_bytes())[0] == marshal.loads(good[table.name])[0]
    assert all(c.stat().st_size > 200 for c in caches)
    assert sorted(f.name for f in (tmp_path / "fdd").iterdir()) == _cache_names()  # no temporary left


# A grammar with every shape Lark's tree builder handles: an inlined `_rule`, `x*` and `x+` helpers,
# `?rules` (pass-through and not), aliases, a rule without a transformer method (a Tree), and
# anonymous tokens ("let", "=", ";"), which Lark filters out of the children.
_TOY = r"""
start: stmt+
?stmt: "let" NAME "=" expr ";"   -> let
     | expr ";"
     | "group" "{" stmt* "}"     -> group
     | "pair" _two ";"           -> pair
     | "raw" NAME NAME ";"       -> raw
_two: expr expr
?expr: expr "+" term             -> add
     | term
?term: NUMBER                    -> num
     | NAME                      -> var
     | "(" expr ")"
     | "[" (expr ("," expr)*)? "]" -> items
%import common.CNAME -> NAME
%import common.NUMBER
%import common.WS
%ignore WS
"""


class _ToyBuild(Transformer):
    def start(self, c):
        return ("start", c)

    def let(self, c):
        return ("let", str(c[0]), c[1])

    def group(self, c):
        return ("group", c)

    def pair(self, c):
        return ("pair", c)

    def add(self, c):
        return ("add", c[0], c[1])

    def num(self, c):
        return float(c[0])

    def var(self, c):
        return ("var", str(c[0]))

    def items(self, c):
        return ("items", c)


@pytest.mark.parametrize(
    "text",
    [
        "1;",
        "let x = 1 + 2 + (3 + y);",
        "group { } group { 1; group { let a = b; } 2 + 3; }",
        "pair 1 (2 + 3); pair [ ] [1, 2, x];",
        "raw a b; [[1], [2, [3, 4]]];",
    ],
)
def test_recoded_callbacks_build_what_lark_builds(text):
    from lark import Lark

    from fdd_lang.parser import recode

    toy = Lark(_TOY, parser="lalr", lexer="basic", transformer=_ToyBuild())
    expected = toy.parse(text)
    got = _parse_plain(list(toy.lex(text)), recode(toy))
    assert got == expected
    if "raw" in text:  # no method for `raw`: Lark's Tree, the same in both
        assert "Tree" in repr(got)


def test_the_plain_pass_misses_where_the_toy_grammar_rejects():
    from lark import Lark

    from fdd_lang.parser import recode

    toy = Lark(_TOY, parser="lalr", lexer="basic", transformer=_ToyBuild())
    table = recode(toy)
    assert _parse_plain(list(toy.lex("let x = ;")), table) is _MISS
    assert _parse_plain(list(toy.lex("group { 1;")), table) is _MISS


def _decimal(sign: str, digits: str, point: int) -> str:
    return sign + (digits[:point] + "." + digits[point:] if 0 < point < len(digits) else digits)


_DECIMALS = st.builds(
    _decimal,
    st.sampled_from(["", "-", "+"]),
    st.text("0123456789", min_size=1, max_size=19),
    st.integers(0, 20),
)


@settings(max_examples=int(os.environ.get("FDD_HYPOTHESIS_EXAMPLES", "60")) * 50, deadline=None)
@given(_DECIMALS)
def test_a_number_node_holds_what_float_reads(text):
    """The C number builder's fast path (m / 10^k for up to 15 digits) and its fallback to float()."""
    from fdd_lang.parser import _BUILD, Token

    node = _BUILD.num([Token("NUMBER", text, 2, 3, 2, 3 + len(text))])
    assert repr(node.value) == repr(float(text)) and node.span == (2, 3, 2, 3 + len(text))


@pytest.mark.parametrize("text", ["0", "-0", "0.1", "123456789012345", "1234567890123456", "9007199254740993",
                                  "12345678901234567890123.5",
                                  "0.000000000000001", "1e5", "2.5E-3", "1e400", "007.50", "+3"])
def test_a_number_node_holds_what_float_reads_at_the_edges(text):
    from fdd_lang.parser import _BUILD, Token

    assert repr(_BUILD.num([Token("NUMBER", text, 0, 0, 0, len(text))]).value) == repr(float(text))


def test_a_native_builder_refuses_children_of_the_wrong_shape():
    from fdd_lang.native import cparse
    from fdd_lang.parser import _BUILD, Token

    with pytest.raises(TypeError, match="vector takes 7 children, got 1"):
        _BUILD.vector([Token("LPAR", "(", 0, 0, 0, 1)])
    with pytest.raises(TypeError, match="a token was expected"):
        _BUILD.num([("not", "a token")])
    with pytest.raises(ValueError, match="no node builder of kind nothing"):
        cparse.Builder("nothing", tuple, "nothing")
    with pytest.raises(ValueError, match="a block builder needs 1 to 6 fixed fields"):
        cparse.Builder("block", tuple, "track_block")
    with pytest.raises(ValueError, match="a block builder needs 1 to 6 fixed fields"):
        cparse.Builder("block", tuple, "track_block", tuple("seven!!"))
    with pytest.raises(ValueError, match="a vector builder takes no fixed fields"):
        cparse.Builder("vector", tuple, "vector", ("x",))
