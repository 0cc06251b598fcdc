"""Formatting and range formatting with the `fddc fmt` formatter (fdd_lang.fmt: only layout
changes, never meaning). The edits are the changed runs of lines (a line diff), so the cursor and
the undo history keep their places; range formatting keeps the runs that touch the range. A text
with syntax errors cannot be formatted: the request fails with the first error's position."""

from __future__ import annotations

import difflib
from typing import TYPE_CHECKING

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidRequest

from fdd_lang.fmt import format_text
from fdd_lang.lexer import normalize
from fdd_lang.span import Pos, Span
from fdd_lsp.positions import span_to_range

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


class CannotFormat(ValueError):
    pass


def line_edits(old: list[str], new: list[str]) -> list[tuple[int, int, list[str]]]:
    """(first old line, end old line, new lines) for each changed run."""
    sm = difflib.SequenceMatcher(a=old, b=new, autojunk=False)
    return [(i1, i2, new[j1:j2]) for tag, i1, i2, j1, j2 in sm.get_opcodes() if tag != "equal"]


def format_edits(text: str, line_range: tuple[int, int] | None = None) -> list[tuple[Span, str]]:
    """The edits that format `text` (all of it, or the runs touching lines [first, last])."""
    text = normalize(text)
    out, errors = format_text(text)
    if out is None:
        d = errors[0]
        raise CannotFormat(
            f"cannot format: {len(errors)} syntax error{'s' if len(errors) != 1 else ''}, the first at "
            f"line {d.span.start.line + 1}: {d.message}"
        )
    old = text.split("\n")
    new = out.split("\n")
    edits = []
    for i1, i2, lines in line_edits(old, new):
        if line_range is not None and (i2 <= line_range[0] and i1 != i2 or i1 > line_range[1]):
            continue
        if i1 < i2:
            end = Pos(i2, 0) if i2 < len(old) else Pos(i2 - 1, len(old[-1]))
            span = Span("", Pos(i1, 0), end)
            body = "".join(x + "\n" for x in lines)
            if i2 >= len(old):
                body = body[:-1] if body else ""
                if i1 > 0 and not lines:  # deleting the tail: take the line end before it too
                    span = Span("", Pos(i1 - 1, len(old[i1 - 1])), span.end)
        else:  # pure insertion before old line i1
            span = Span("", Pos(i1, 0), Pos(i1, 0))
            body = "".join(x + "\n" for x in lines)
        edits.append((span, body))
    return edits


def apply_edits(text: str, edits: list[tuple[Span, str]]) -> str:
    """Apply non-overlapping edits (for the tests and code actions' re-checks)."""
    lines = normalize(text).split("\n")
    offs = [0]
    for ln in lines:
        offs.append(offs[-1] + len(ln) + 1)
    flat = "\n".join(lines)
    for span, new in sorted(edits, key=lambda e: (e[0].start, e[0].end), reverse=True):
        a = offs[span.start.line] + span.start.character
        b = offs[span.end.line] + span.end.character
        flat = flat[:a] + new + flat[b:]
    return flat


def register(server: FddServer) -> None:
    def edits(ls: FddServer, uri: str, line_range: tuple[int, int] | None) -> list[types.TextEdit]:
        doc = ls.workspace.get_text_document(uri)
        lines = normalize(doc.source).split("\n")
        try:
            got = format_edits(doc.source, line_range)
        except CannotFormat as exc:
            raise JsonRpcInvalidRequest(str(exc)) from None
        codec = ls.workspace.position_codec
        return [types.TextEdit(span_to_range(lines, s, codec), t) for s, t in got]

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: FddServer, params: types.DocumentFormattingParams):
        return edits(ls, params.text_document.uri, None)

    @server.feature(types.TEXT_DOCUMENT_RANGE_FORMATTING)
    def range_formatting(ls: FddServer, params: types.DocumentRangeFormattingParams):
        r = params.range
        return edits(ls, params.text_document.uri, (r.start.line, r.end.line))
