"""The statement under the cursor in the editor's current text, found without scanning the file.

Completion and signature help answer from the text as it is now (the last analysis may be a
version behind while the user types): they need only the statement around the cursor, found by
walking back to the nearest line that starts with a statement keyword, then tokenized alone.
"""

from __future__ import annotations

from dataclasses import dataclass

from fdd_lang.lexer import COMMENT, LineTok, scan_line, scan_lines
from fdd_lang.span import Pos
from fdd_lang.statements import is_statement_start, split, statement_tokens

_MAX_BACK = 400  # lines: a statement longer than this is completed as if it started there


@dataclass(frozen=True)
class Cursor:
    start_line: int  # the first line of the window the statement was found in
    lines: list[str]  # the window's lines, the text before the statement on its first line blanked
    before: list[tuple[int, LineTok]]  # (absolute line, token) of the statement before the cursor
    word: str  # the part of a word the cursor is in that is before it (what is being typed)

    @property
    def first(self) -> str | None:
        return self.before[0][1].text if self.before else None

    @property
    def prev(self) -> LineTok | None:
        return self.before[-1][1] if self.before else None

    def prev_text(self, k: int = 1) -> str | None:
        return self.before[-k][1].text if len(self.before) >= k else None

    @property
    def classic(self) -> bool:
        return self.first == "NEW"

    def window_text(self) -> str:
        return "\n".join(self.lines)


def cursor_at(lines: list[str], pos: Pos) -> Cursor:
    """The statement around `pos` (0-based line, code-point column) in `lines`."""
    line = min(max(pos.line, 0), len(lines) - 1) if lines else 0
    start = line
    for li in range(line, max(line - _MAX_BACK, -1), -1):
        toks = scan_line(lines[li], False).tokens
        t = next((t for t in toks if t.kind is not COMMENT), None)
        if t is not None and is_statement_start(t) and (li < line or t.col < pos.character):
            start = li
            break
    window = list(lines[start : line + 1])
    if not window:
        return Cursor(start, [""], [], "")
    window[-1] = window[-1][: pos.character]
    scans = scan_lines(window)
    sp = split(scans)
    current = None
    for st in sp.statements:
        if not st.junk and not st.fast:
            current = st
    before: list[tuple[int, LineTok]] = []
    word = ""
    if current is not None:
        toks = [(start + current.line + rel, t) for rel, t in statement_tokens(scans, current)]
        toks = [(li, t) for li, t in toks if t.kind is not COMMENT]
        if toks and toks[-1][0] == line and toks[-1][1].end == pos.character and toks[-1][1].kind == "WORD":
            word = toks[-1][1].text
            toks = toks[:-1]
        before = toks
        blank = scans[current.line].tokens[current.index].col if current.index >= 0 else 0
        window = window[current.line :]
        window[0] = " " * blank + window[0][blank:]
        start += current.line
    return Cursor(start, window, before, word)
