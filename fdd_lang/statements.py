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
from fdd_lang.lexer import HEADER_PREFIX, LineScan, LineTok, is_statement_start
from fdd_lang.native import cparse

__all__ = [
    "HEADER_PREFIX", "LineSummary", "Split", "Stmt", "is_statement_start", "open_comment_of",
    "split", "statement_text", "statement_tokens", "summarize", "walk",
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


#: one line's part in the split, for a given bracket depth at its start: (first and last
#: significant token before its first statement keyword or -1, -1; (first, last token) of each
#: statement that starts on it; the depth at its end; the column of a terminating `~` or -1)
LineSummary = tuple[int, int, tuple[tuple[int, int], ...], int, int]


def summarize(scan: LineScan, depth: int) -> LineSummary:
    """What `split` needs of one tokenized line that starts at bracket depth `depth`: a walk over its
    tokens (C, fdd_lang/native/_cparse.c: this runs for every token of a file). A statement keyword or a
    classic header starts a statement at depth 0 or as the line's first significant token (the
    depth is then 0 again); brackets count depth (a closer never below 0); `~` at depth 0 or first
    on the line ends the scene; comments are skipped."""
    return cparse.summarize(scan.tokens, depth, STATEMENT_WORDS)


def split(scans: list[LineScan]) -> Split:
    """The statements of a file."""
    stmts, tilde, _ = walk(scans, 0)
    return Split(stmts, tilde, open_comment_of(scans, tilde))


def walk(
    scans: list[LineScan], start: int, sync_from: int | None = None
) -> tuple[list[Stmt], tuple[int, int] | None, int | None]:
    """The statements from line `start` on, which must be the start of a file or a line whose first
    significant token starts a statement (the split there depends on nothing before it).

    With `sync_from`, the walk stops at the first line from `sync_from` on that begins with a
    statement (a fast line, or a statement keyword as its first significant token) and returns that
    line as the third value, its statements not included: from such a line on, the split of an
    unchanged tail is the one an earlier split found there (DocumentParser splices it in). Otherwise
    the third value is None. The second is the (line, col) of a terminating `~`.
    """
    # C (cparse.walk, with summarize's walk over each line): a Python loop over the lines cost as much
    return cparse.walk(scans, start, -1 if sync_from is None else sync_from, STATEMENT_WORDS, Stmt)


def open_comment_of(scans: list[LineScan], tilde: tuple[int, int] | None) -> tuple[int, int, int] | None:
    """The `(*` of a comment still open at the end of the file (none after a `~`)."""
    if tilde is None and scans and scans[-1].in_comment_after:
        return _find_open_comment(scans)
    return None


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
