"""The scanner (fdd_lang/native/_cparse.c, called as lexer.scan_line) and what it hands the parser.

The scanner is the language's one lexer: the plain pass and Lark's recovery both read its tokens
through parser.convert, so every terminal of the grammar must come out of it (checked below against
the grammar Lark builds), and its character classes are Python's `\\w` and `\\d` (checked against
`re` over a spread of code points).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import pytest

from fdd_lang import lexer
from fdd_lang.lexer import (
    BAD,
    COMMENT,
    DOTDOT,
    DOTTED,
    NUMBER,
    PUNCT,
    STRING,
    USTRING,
    WORD,
    LineScan,
    LineTok,
    scan_line,
)
from fdd_lang.parser import _CLASSIC_TYPES, _EXTENDED_TYPES, _PUNCT_TYPES, _describe, convert, lark_parser


def toks(line: str, in_comment: bool = False) -> list[tuple[str, str, int, int]]:
    return [tuple(t) for t in scan_line(line, in_comment).tokens]


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ("", []),
        ("   \t ", []),
        ("sphere s1", [(WORD, "sphere", 0, 6), (WORD, "s1", 7, 9)]),
        ("_a9 é中", [(WORD, "_a9", 0, 3), (WORD, "é中", 4, 6)]),
        ("FDDObj.ReadSphere x", [(DOTTED, "FDDObj.ReadSphere", 0, 17), (WORD, "x", 18, 19)]),
        ("a.b.", [(DOTTED, "a.b", 0, 3), (BAD, ".", 3, 4)]),
        ("a..b", [(WORD, "a", 0, 1), (DOTDOT, "..", 1, 3), (WORD, "b", 3, 4)]),
        ("a.1", [(WORD, "a", 0, 1), (BAD, ".", 1, 2), (NUMBER, "1", 2, 3)]),
        ("12 1.5 2e-3 1.5E+10", [(NUMBER, "12", 0, 2), (NUMBER, "1.5", 3, 6), (NUMBER, "2e-3", 7, 11),
                                 (NUMBER, "1.5E+10", 12, 19)]),
        ("1.e5", [(NUMBER, "1", 0, 1), (BAD, ".", 1, 2), (WORD, "e5", 2, 4)]),
        ("1e", [(NUMBER, "1", 0, 1), (WORD, "e", 1, 2)]),
        ("1..2", [(NUMBER, "1", 0, 1), (DOTDOT, "..", 1, 3), (NUMBER, "2", 3, 4)]),
        ("٣", [(BAD, "٣", 0, 1)]),  # a decimal digit of another script starts nothing
        ("a٣", [(WORD, "a٣", 0, 2)]),  # ... but goes on a word, as Python's \w does
        ('"a b" "c', [(STRING, '"a b"', 0, 5), (USTRING, '"c', 6, 8)]),
        ("x # y (* z", [(WORD, "x", 0, 1), (COMMENT, "# y (* z", 2, 10)]),
        ("(){},:=+-*/^~", [(PUNCT, c, i, i + 1) for i, c in enumerate("(){},:=+-*/^~")]),
        ("a (* b *) c", [(WORD, "a", 0, 1), (COMMENT, "(* b *)", 2, 9), (WORD, "c", 10, 11)]),
        ("(*)", [(COMMENT, "(*)", 0, 3)]),  # `(*` then `)`: not closed
        ("\x1c\x85\xa0\u2028\u2029\ufeff\f\vx", [(WORD, "x", 8, 9)]),
        ("\r$\u3000", [(BAD, "\r", 0, 1), (BAD, "$", 1, 2), (BAD, "\u3000", 2, 3)]),
        ("😀a", [(BAD, "😀", 0, 1), (WORD, "a", 1, 2)]),  # columns are code points
    ],
)
def test_tokens(line, expected):
    scan = scan_line(line, False)
    assert [tuple(t) for t in scan.tokens] == expected
    assert type(scan) is LineScan and all(type(t) is LineTok for t in scan.tokens)
    assert all(t.kind is k for t, (k, *_) in zip(scan.tokens, expected, strict=True))  # the lexer's constants


def test_block_comments_across_lines():
    s = scan_line("a (* b", False)
    assert [tuple(t) for t in s.tokens] == [(WORD, "a", 0, 1), (COMMENT, "(* b", 2, 6)]
    assert s.in_comment_after and s.open_comment_col == 2
    s = scan_line("still", True)
    assert [tuple(t) for t in s.tokens] == [(COMMENT, "still", 0, 5)] and s.in_comment_after
    assert s.open_comment_col == -1
    s = scan_line("", True)
    assert s.tokens == () and s.in_comment_after
    s = scan_line("x *) y", True)
    assert [tuple(t) for t in s.tokens] == [(COMMENT, "x *)", 0, 4), (WORD, "y", 5, 6)]
    assert not s.in_comment_after and s.fast is None


def test_character_classes_are_pythons_word_and_digit():
    """A name starts with `[^\\W\\d]` and goes on with `\\w`, as Python's re has them for str."""
    start, word = re.compile(r"[^\W\d]"), re.compile(r"\w")
    points = [*range(0x800), *range(0x800, 0x110000, 97), 0x0663, 0x4E2D, 0x1F600, 0x10FFFF]
    for cp in points:
        ch = chr(cp)
        if ch == "\n":
            continue
        first = toks(ch)
        if start.fullmatch(ch):
            assert first == [(WORD, ch, 0, 1)], hex(cp)
        inside = toks("a" + ch)
        if word.fullmatch(ch):
            assert inside == [(WORD, "a" + ch, 0, 2)], hex(cp)
        else:
            assert inside[0] == (WORD, "a", 0, 1), hex(cp)


def _produced(words: dict[str, str]) -> set[str]:
    """Every terminal convert gives for the words, punctuation and values of one dialect."""
    samples = [*words, *_PUNCT_TYPES, "x", "C1", "1.5", '"s"', "FDDObj.Sphere", "FDDScript.Title", ".."]
    classic = words is _CLASSIC_TYPES
    out: set[str] = set()
    for text in samples:
        rel = [(0, t) for t in scan_line(text, False).tokens]
        tokens, diags, _ = convert(rel, classic)
        assert len(tokens) == 1 and not diags, text
        out.add(tokens[0].type)
    return out


def test_every_terminal_of_the_grammar_comes_from_the_lexer():
    table = _describe(lark_parser())  # the LALR table Lark builds from grammars/fdd.lark
    rules = {lhs for _, lhs, _ in table["rules"]}
    grammar = {name for state in table["states"] for name in state} - rules - {"$END"}
    assert len(grammar) > 60
    produced = _produced(_CLASSIC_TYPES) | _produced(_EXTENDED_TYPES)
    assert grammar <= produced, f"terminals no text produces: {sorted(grammar - produced)}"
    assert produced - grammar <= {"TILDE"}  # `~` ends the scene in the splitter, never a statement


def test_classic_signs_join_their_number():
    rel = [(0, t) for t in scan_line("- 1 -2 +3 (4", False).tokens]
    tokens, diags, tainted = convert(rel, True)
    assert [(t.type, str(t), t.column, t.end_column) for t in tokens] == [
        ("MINUS", "-", 0, 1), ("NUMBER", "1", 2, 3), ("NUMBER", "-2", 4, 6), ("NUMBER", "3", 7, 9),
        ("LPAR", "(", 10, 11), ("NUMBER", "4", 11, 12)]
    tokens, _, _ = convert(rel, False)
    assert [t.type for t in tokens][:4] == ["MINUS", "NUMBER", "MINUS", "NUMBER"]


def test_lexical_errors_and_taint():
    rel = [(0, t) for t in scan_line('a$b "x', False).tokens]
    tokens, diags, tainted = convert(rel, False)
    assert [str(t) for t in tokens] == ["a", "b", "x"]
    assert diags == [("E102", "unexpected character '$'", (0, 1, 0, 2)),
                     ("E104", "unterminated string: missing closing '\"'", (0, 4, 0, 6))]
    assert tainted == {0, 1, 2}


def test_a_module_older_than_its_source_is_refused(tmp_path):
    from fdd_lang import native

    source = tmp_path / "_cparse.c"
    source.write_text("/* newer */\n")
    future = time.time() + 3600
    os.utime(source, (future, future))
    with pytest.raises(ImportError, match="make setup"):
        native._load(str(source))
    os.utime(source, (0, 0))
    assert native._load(str(source)) is native.cparse


def test_without_the_module_the_import_says_what_to_run(tmp_path):
    """No fallback: a tree whose C module is not built stops at the import of the compiler (`import
    fdd_lang` alone loads only the IR, fdd_lang/__init__.py), naming `make setup`."""
    code = (
        "import sys, importlib.abc\n"
        "class Block(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path, target=None):\n"
        "        if name == 'fdd_lang.native._cparse':\n"
        "            raise ImportError('blocked for the test')\n"
        "sys.meta_path.insert(0, Block())\n"
        "from fdd_lang import compile_text\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "make setup" in r.stderr and "blocked for the test" in r.stderr


def test_a_table_that_does_not_fit_is_refused():
    from fdd_lang.native import cparse

    ok = (2, 2, bytes(16), [], {"$END": 0}, 0, 1, 0)
    cparse.Table(*ok)
    with pytest.raises(ValueError):
        cparse.Table(2, 2, bytes(12), [], {"$END": 0}, 0, 1, 0)  # wrong size of the action array
    with pytest.raises(ValueError):
        cparse.Table(2, 2, (5).to_bytes(4, sys.byteorder) + bytes(12), [], {"$END": 0}, 0, 1, 0)
    with pytest.raises(ValueError):
        cparse.Table(2, 2, bytes(16), [(3, 0, 0, None, False, (), ())], {"$END": 0}, 0, 1, 0)  # PASS of 3


def test_the_splitters_summary_refuses_a_token_whose_text_is_not_a_str():
    """The C summary reads a token's text as a str; anything else is a TypeError, never a crash."""
    from fdd_lang.keywords import STATEMENT_WORDS
    from fdd_lang.native import cparse

    toks = scan_line("sphere a { x }", False).tokens
    assert cparse.summarize(toks, 0, STATEMENT_WORDS)  # the real tokens are summarised
    bad = (toks[0]._replace(text=5),) + toks[1:]
    with pytest.raises(TypeError, match="must be a str"):
        cparse.summarize(bad, 0, STATEMENT_WORDS)


def test_scan_lines_uses_the_same_scanner():
    lines = ["a (* x", "y *) 1", "b"]
    assert lexer.scan_lines(lines) == [scan_line("a (* x", False), scan_line("y *) 1", True),
                                       scan_line("b", False)]
