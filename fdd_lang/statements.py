"""Cutting a file into top-level statements, each parsed on its own and cached by its text.

Every statement starts with a statement keyword. A keyword starts a new statement when it stands
at bracket depth 0, or when it is the first token of its line whatever the depth: keywords are
reserved words that are never valid inside another statement, so an unclosed `{` or `(` costs one
error in its own statement and never swallows the rest of the file. `~` ends the scene (the
thesis's terminator): everything after it is ignored.
"""

from __future__ import annotations

from typing import NamedTuple

from fdd_lang.keywords import STATEMENT_WORDS
from fdd_lang.lexer import (
    COMMENT,
    DOTTED,
    HEADER_PREFIX,
    PUNCT,
    WORD,
    LineScan,
    LineTok,
    is_statement_start,
)

__all__ = [
    "HEADER_PREFIX", "Split", "Stmt", "is_statement_start", "split", "statement_text", "statement_tokens",
]


class Stmt(NamedTuple):
    """A statement's place: first token (line, index) and last significant token (line, index)."""

    line: int
    index: int
    end_line: int
    end_index: int
    junk: bool  # text before the first statement keyword: not a statement at all
    fast: bool = False  # a whole line in fdd_lang.fastpath's form (index and end_index are -1)


class Split(NamedTuple):
    statements: list[Stmt]
    tilde: tuple[int, int] | None  # (line, col) of the terminating `~`
    open_comment: tuple[int, int, int] | None  # (line, col, end) of a `(*` never closed


def split(scans: list[LineScan]) -> Split:
    stmts: list[Stmt] = []
    depth = 0
    cur: list[int] | None = None  # [line, index, end_line, end_index, junk]
    tilde = None
    words = STATEMENT_WORDS
    for li, scan in enumerate(scans):
        if scan.fast is not None:
            if cur is not None:
                stmts.append(Stmt(cur[0], cur[1], cur[2], cur[3], bool(cur[4])))
                cur = None
            stmts.append(Stmt(li, -1, li, -1, False, True))
            depth = 0
            continue
        first = True
        for ti, tok in enumerate(scan.tokens):
            kind = tok.kind
            if kind is COMMENT:
                continue
            if kind is PUNCT:
                t = tok.text
                if t == "(" or t == "{":
                    depth += 1
                elif t == ")" or t == "}":
                    if depth:
                        depth -= 1
                elif t == "~" and (depth == 0 or first):
                    tilde = (li, tok.col)
                    break
            elif (kind is WORD and tok.text in words) or (
                kind is DOTTED and tok.text.startswith(HEADER_PREFIX)
            ):
                if depth == 0 or first:
                    if cur is not None:
                        stmts.append(Stmt(cur[0], cur[1], cur[2], cur[3], bool(cur[4])))
                    cur = [li, ti, li, ti, 0]
                    depth = 0
                    first = False
                    continue
            if cur is None:
                cur = [li, ti, li, ti, 1]
            else:
                cur[2] = li
                cur[3] = ti
            first = False
        if tilde is not None:
            break
    if cur is not None:
        stmts.append(Stmt(cur[0], cur[1], cur[2], cur[3], bool(cur[4])))
    open_comment = None
    if tilde is None and scans and scans[-1].in_comment_after:
        open_comment = _find_open_comment(scans)
    return Split(stmts, tilde, open_comment)


def _find_open_comment(scans: list[LineScan]) -> tuple[int, int, int] | None:
    """The `(*` that opened the comment still open at the end of the file."""
    li = len(scans) - 1
    while li >= 0:
        s = scans[li]
        if s.open_comment_col >= 0:
            return (li, s.open_comment_col, s.open_comment_col + 2)
        li -= 1
    return None


def statement_text(lines: list[str], scans: list[LineScan], st: Stmt) -> tuple[int, str]:
    """(start column, exact source text) of a statement: the key of the parse cache."""
    start = scans[st.line].tokens[st.index].col
    end = scans[st.end_line].tokens[st.end_index].end
    if st.line == st.end_line:
        return start, lines[st.line][start:end]
    parts = [lines[st.line][start:]]
    parts.extend(lines[st.line + 1 : st.end_line])
    parts.append(lines[st.end_line][:end])
    return start, "\n".join(parts)


def statement_tokens(scans: list[LineScan], st: Stmt) -> list[tuple[int, LineTok]]:
    """(relative line, token) pairs of a statement, comments included."""
    if st.line == st.end_line:
        return [(0, t) for t in scans[st.line].tokens[st.index : st.end_index + 1]]
    out = [(0, t) for t in scans[st.line].tokens[st.index :]]
    for li in range(st.line + 1, st.end_line):
        out.extend((li - st.line, t) for t in scans[li].tokens)
    out.extend((st.end_line - st.line, t) for t in scans[st.end_line].tokens[: st.end_index + 1])
    return out
