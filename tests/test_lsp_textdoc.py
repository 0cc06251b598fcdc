"""The server's documents apply incremental changes by offsets (fdd_lsp.textdoc): the same text
as pygls's own line walk wherever that one is right, LSP's line ends where it is not, and line
offsets kept in step."""

from __future__ import annotations

import random

import pytest
from fdd_lsp.textdoc import FddTextDocument, line_starts
from lsprotocol import types
from pygls.workspace import PositionCodec, TextDocument

ENC = types.PositionEncodingKind
ENCODINGS = [ENC.Utf16, ENC.Utf8, ENC.Utf32]
PIECES = ["a", "sphere", " ", "😀", "é", "\n", "\r\n", "\r", "🎈x", "\n\n", "(* c *)", ""]


def _units(s: str, encoding: str) -> int:
    if encoding == types.PositionEncodingKind.Utf32:
        return len(s)
    return len(s.encode("utf-16-le" if encoding == types.PositionEncodingKind.Utf16 else "utf-8")) // (
        2 if encoding == types.PositionEncodingKind.Utf16 else 1)


def _lsp_lines(text: str) -> list[str]:
    starts = line_starts(text)
    return [text[s:e].rstrip("\r\n") for s, e in zip(starts, [*starts[1:], len(text)], strict=True)]


def _position(rnd: random.Random, text: str, encoding: str) -> types.Position:
    """A position on a character boundary within a line (where pygls's conversion is right)."""
    lines = _lsp_lines(text)
    li = rnd.randrange(len(lines))
    col = rnd.randrange(len(lines[li]) + 1)
    return types.Position(li, _units(lines[li][:col], encoding))


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("seed", range(4))
def test_random_edits_give_pyglss_text(encoding: str, seed: int) -> None:
    rnd = random.Random(seed)
    text = "".join(rnd.choice(PIECES) for _ in range(60))
    codec = PositionCodec(encoding=encoding)
    ours = FddTextDocument("file:///x.fdd", text, 1, position_codec=codec)
    theirs = TextDocument("file:///x.fdd", text, 1, position_codec=codec)
    for _ in range(150):
        cur = ours.source
        a, b = _position(rnd, cur, encoding), _position(rnd, cur, encoding)
        if (b.line, b.character) < (a.line, a.character):
            a, b = b, a
        new = "".join(rnd.choice(PIECES) for _ in range(rnd.randrange(4)))
        for doc in (ours, theirs):
            # pygls changes the positions it is given; each document gets its own
            rng = types.Range(types.Position(a.line, a.character), types.Position(b.line, b.character))
            doc.apply_change(types.TextDocumentContentChangePartial(range=rng, text=new))
        assert ours.source == theirs.source
        assert ours.starts() == line_starts(ours.source)
        assert ours.lines == theirs.lines


def test_lsp_line_ends_only() -> None:
    """A form feed or U+2028 inside a line is no line end: an edit on the line after lands there
    (pygls's splitlines would count an extra line)."""
    text = "# page\x0cbreak\n# a\u2028b\nsphere s radius 1\n"
    doc = FddTextDocument("file:///x.fdd", text, 1)
    rng = types.Range(types.Position(2, 16), types.Position(2, 17))
    doc.apply_change(types.TextDocumentContentChangePartial(range=rng, text="2"))
    assert doc.source == "# page\x0cbreak\n# a\u2028b\nsphere s radius 2\n"
    assert len(doc.lines) == 3 and doc.lines[1] == "# a\u2028b\n"


def test_past_the_end_clamps() -> None:
    doc = FddTextDocument("file:///x.fdd", "ab\ncd", 1)
    rng = types.Range(types.Position(0, 9), types.Position(7, 0))  # past line 0's end, past the last line
    doc.apply_change(types.TextDocumentContentChangePartial(range=rng, text="!"))
    assert doc.source == "ab!"
    assert doc.starts() == [0]
