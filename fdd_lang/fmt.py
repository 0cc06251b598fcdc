"""`fddc fmt`: one canonical layout, computed from the token stream so that nothing but layout changes.

The formatter never rebuilds text from the IR: it re-spaces and re-indents the tokens the lexer
found, keeps every comment where it was (trailing a line or on a line of its own), keeps one
blank line where there were blank lines, and leaves the text after `~` untouched. The layout is
a function of the tokens alone, so formatting formatted text changes nothing (idempotence).
Classic statements keep the thesis's own style: one line, single spaces, `t(`.
"""

from __future__ import annotations

from fdd_lang import kinds
from fdd_lang.compiler import DocumentParser
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.keywords import EXTENDED_KEYWORDS, OBJECT_WORDS
from fdd_lang.lexer import COMMENT, DOTDOT, PUNCT, STRING, WORD, LineTok, normalize, scan_lines
from fdd_lang.statements import split

_SETTING_WORDS = frozenset(
    {"duration", "fps", "frames", "spp", "ambient", "cyclic", "shading", "size", "title"}
)
_OPENERS = {"scene": "scene", "track": "states", "surface": "states"} | {
    w: "points" for w in kinds.curve_keywords()
}
_OPERATORS = frozenset("+-*/^")
_INDENT = "  "


def format_text(text: str, file: str = "<text>") -> tuple[str | None, list[Diagnostic]]:
    """The canonical layout of `text`, or None and the syntax errors that prevent formatting."""
    text = normalize(text)
    src = DocumentParser(file).parse(text, ".")
    errors = [d for d in src.diagnostics if d.severity is Severity.ERROR]
    if errors:
        return None, errors
    return _Formatter(text).run(), []


class _Formatter:
    def __init__(self, text: str) -> None:
        self.lines = text.split("\n")
        self.scans = scan_lines(self.lines)
        self.out: list[str] = []
        self.cur: list[str] = []
        self.cur_indent = 0
        self.indent = 0

    # ----------------------------------------------------------------- output helpers

    def newline(self) -> None:
        if self.cur:
            self.out.append(_INDENT * self.cur_indent + "".join(self.cur).rstrip())
            self.cur = []

    def blank(self) -> None:
        self.newline()
        if self.out and self.out[-1] != "":
            self.out.append("")

    cont = 0  # 1 while a statement goes on after a comment broke its line: indent one more level

    def put(self, piece: str, space: bool) -> None:
        if not self.cur:
            self.cur_indent = self.indent + self.cont
            self.cur.append(piece)
        else:
            self.cur.append((" " if space else "") + piece)

    def has_blank(self, after_line: int, before_line: int) -> bool:
        return any(not self.lines[li].strip() for li in range(after_line + 1, before_line))

    # ----------------------------------------------------------------- driver

    def run(self) -> str:
        sp = split(self.scans)
        stmts = sp.statements
        # every token in file order, tagged with its statement (or -1 between statements)
        events: list[tuple[int, int, LineTok]] = []  # (line, statement index or -1, token)
        k = 0
        stop_line = sp.tilde[0] if sp.tilde else len(self.scans)
        for li in range(min(stop_line + 1, len(self.scans))):
            for ti, tok in enumerate(self.scans[li].tokens):
                if sp.tilde and li == sp.tilde[0] and tok.col >= sp.tilde[1]:
                    break
                while k < len(stmts) and (stmts[k].end_line, stmts[k].end_index) < (li, ti):
                    k += 1
                inside = k < len(stmts) and (stmts[k].line, stmts[k].index) <= (li, ti)
                events.append((li, k if inside else -1, tok))
        last_line = -1  # source line of the last emitted thing
        i = 0
        n = len(events)
        while i < n:
            li, si, tok = events[i]
            if si < 0:  # a comment between statements
                i = self.gap_comment(events, i, last_line)
                last_line = self.last_source_line
                continue
            j = i
            while j < n and events[j][1] == si:
                j += 1
            if self.out or self.cur:
                if self.has_blank(last_line, li) and last_line >= 0:
                    self.blank()
                else:
                    self.newline()
            self.statement(events[i:j], last_line)
            last_line = self.last_source_line
            i = j
        self.newline()
        if sp.tilde is not None:
            tl, tc = sp.tilde
            if self.out and last_line >= 0 and self.has_blank(last_line, tl):
                self.out.append("")
            rest = [self.lines[tl][tc:].rstrip()] + self.lines[tl + 1 :]
            while rest and not rest[-1].strip():
                rest.pop()
            self.out.extend(rest)
        while self.out and self.out[-1] == "":
            self.out.pop()
        return "\n".join(self.out) + "\n" if self.out else ""

    last_source_line = -1

    def comment_unit(self, events: list, i: int) -> tuple[str, int, int]:
        """A comment's text (a block comment over several lines joined verbatim), its end line, next event."""
        li, si, tok = events[i]
        if tok.text.startswith("(*") and self.scans[li].in_comment_after and tok is self.scans[li].tokens[-1]:
            parts = [tok.text]
            end = li
            while end + 1 < len(self.scans):
                end += 1
                s = self.scans[end]
                if s.tokens and s.tokens[0].kind is COMMENT and s.tokens[0].col == 0:
                    parts.append(s.tokens[0].text)
                else:
                    parts.append(self.lines[end])
                if not s.in_comment_after:
                    break
            j = i + 1
            while j < len(events) and (
                li < events[j][0] < end or (events[j][0] == end and events[j][2] is self.scans[end].tokens[0])
            ):
                j += 1
            return "\n".join(parts), end, j
        return tok.text, li, i + 1

    def gap_comment(self, events: list, i: int, last_line: int) -> int:
        li, _, tok = events[i]
        text, end, j = self.comment_unit(events, i)
        if li == last_line and (self.cur or self.out):
            if self.cur:
                self.cur.append("  " + text)
            else:
                self.out[-1] += "  " + text  # trailing the previous statement's last line
        else:
            if (self.out or self.cur) and last_line >= 0 and self.has_blank(last_line, li):
                self.blank()
            else:
                self.newline()
            self.indent = 0
            self.put(text, False)
        self.newline()
        self.last_source_line = end
        return j

    # ----------------------------------------------------------------- one statement

    def statement(self, events: list, last_line: int) -> None:
        first = next(t for _, _, t in events if t.kind is not COMMENT)
        classic = first.kind is WORD and first.text == "NEW"
        self.indent = 0
        blocks: list[str] = []  # the kind of each open `{`
        opener = "body"
        paren = 0
        prev: LineTok | None = None
        prev_line = -1
        unary_next = False
        after_tangent = False
        i = 0
        n = len(events)
        while i < n:
            li, _, tok = events[i]
            if tok.kind is COMMENT:
                text, end, i = self.comment_unit(events, i)
                inline_block = text.startswith("(*") and end == li
                if self.cur and li == prev_line and inline_block:
                    self.cur.append(" " + text)  # (* inline *) stays where it is, mid-line
                    prev_line = end
                    continue
                if self.cur and li == prev_line:
                    self.cur.append("  " + text)
                else:
                    self.newline()
                    self.put(text, False)
                self.newline()
                prev_line = end
                continue
            i += 1
            t = tok.text
            kind = tok.kind
            block = blocks[-1] if blocks else None
            if classic:
                space = not (prev is not None and prev.text == "t" and t == "(") and not (
                    prev is not None
                    and prev.kind is PUNCT
                    and prev.text in "+-"
                    and tok.col == prev.end
                    and li == prev_line
                )
                if self.cur == [] and prev is not None:
                    self.indent = 2  # a classic statement continued after a comment
                self.put(t, space)
                prev, prev_line = tok, li
                continue
            # extended: line structure
            if kind is PUNCT and t == "}":
                self.newline()
                if blocks:
                    blocks.pop()
                self.indent = max(0, self.indent - 1)
                self.put("}", False)
                prev, prev_line = tok, li
                continue
            starts_line = False
            if block == "scene" and kind is WORD and t in _SETTING_WORDS:
                starts_line = True
            elif block == "body" and kind is WORD and (t in ("track", "surface") or _opens(events, i)):
                starts_line = True  # a block: AT, surface or parameter track (`radius {`)
            elif block == "states" and kind is WORD and t == "at":
                starts_line = True
            elif block == "points" and paren == 0:
                if kind is WORD and t in ("track", "surface"):
                    starts_line = True
                elif not after_tangent and (
                    (kind is PUNCT and t == "(") or (kind is WORD and t not in EXTENDED_KEYWORDS)
                ):
                    starts_line = True
            if (
                prev is not None
                and prev.kind is PUNCT
                and prev.text == "}"
                and not (kind is WORD and t == "times")
            ):
                starts_line = True
            if starts_line:
                if self.cur and self.has_blank(prev_line, li):
                    self.blank()
                else:
                    self.newline()
            # spacing
            space = True
            if kind is PUNCT and t in "),:":
                space = False
            elif prev is not None and prev.kind is PUNCT and prev.text == "(":
                space = False
            elif unary_next:
                space = False
            elif (
                kind is PUNCT
                and t == "("
                and prev is not None
                and prev.kind is WORD
                and (
                    (prev.text not in EXTENDED_KEYWORDS or prev.text == "rotate")
                    and li == prev_line
                    and tok.col == prev.end
                )
            ):
                space = False  # a call: name(args)
            unary_next = False
            if kind is PUNCT and t in "+-":
                unary_next = _is_unary(prev)
            if kind is PUNCT and t == "{":
                self.put("{", True)
                blocks.append(opener)
                opener = "body"
                self.newline()
                self.indent += 1
                prev, prev_line = tok, li
                continue
            if kind is WORD:
                if t in _OPENERS:
                    opener = _OPENERS[t]
                elif t in OBJECT_WORDS:
                    opener = "body"
                elif block in ("body", "scene", "points") and _opens(events, i):
                    opener = "states"  # a parameter track: `radius {`, `ambient {`
            if kind is PUNCT and t == "(":
                paren += 1
            elif kind is PUNCT and t == ")":
                paren = max(0, paren - 1)
            if block == "points" and paren == 0 and not (kind is PUNCT and t == "("):
                after_tangent = kind is WORD and t == "tangent"
            elif block == "points" and kind is PUNCT and t == "(" and paren == 1:
                after_tangent = False
            self.cont = 1 if (not self.cur and prev is not None and not starts_line) else 0
            self.put(t if kind is not STRING else tok.text, space)
            self.cont = 0
            prev, prev_line = tok, li
        self.newline()
        self.last_source_line = prev_line


def _opens(events: list, i: int) -> bool:
    """Whether the next token that is not a comment, from events[i] on, is `{`."""
    for _, _, tok in events[i:]:
        if tok.kind is not COMMENT:
            return tok.kind is PUNCT and tok.text == "{"
    return False


def _is_unary(prev: LineTok | None) -> bool:
    if prev is None:
        return True
    if prev.kind is PUNCT:
        return prev.text != ")"
    if prev.kind is DOTDOT:
        return True
    if prev.kind is WORD:
        return prev.text in EXTENDED_KEYWORDS
    return False


__all__ = ["format_text"]
