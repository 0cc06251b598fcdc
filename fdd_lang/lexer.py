"""The regex tokenizer: one pass per line, cached by line text, shared by the splitter, parser and formatter.

Tokenizing line by line (with the block-comment state carried from line to line) lets the
incremental parser reuse the tokens of every unchanged line after an edit. Tokens are plain tuples
for speed; words are classified into keywords later, per statement, because the classic and the
extended language reserve different words.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from fdd_lang.syntax import ClassicNew

from fdd_lang.fastpath import classic_line
from fdd_lang.keywords import HEADER_PREFIX, STATEMENT_WORDS

# Token kinds produced here (raw kinds; the parser maps them to grammar terminals).
WORD = "WORD"
DOTTED = "DOTTED"
NUMBER = "NUMBER"
STRING = "STRING"
USTRING = "USTRING"  # a string without its closing quote (E104)
DOTDOT = "DOTDOT"
PUNCT = "PUNCT"
COMMENT = "COMMENT"  # line comment or a block comment (or the part of one on this line)
BAD = "BAD"  # a character no token starts with (E102)

# One match per token: leading white space is eaten (possessively) by the same match, so a line is
# walked by one finditer. Trailing white space matches nothing, which finditer skips.
_TOKEN_RE = re.compile(
    r"""[ \t\f\v\x1c-\x1f\x85\xa0\u2028\u2029\ufeff]*+
      (?:(?P<lc>\#[^\n]*)
      |(?P<bc>\(\*)
      |(?P<str>"[^"\n]*")
      |(?P<ustr>"[^"\n]*)
      |(?P<dotted>[^\W\d]\w*(?:\.[^\W\d]\w*)+)
      |(?P<word>[^\W\d]\w*)
      |(?P<num>[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?)
      |(?P<dotdot>\.\.)
      |(?P<punct>[(){},:=+\-*/^~])
      |(?P<bad>.))""",
    re.VERBOSE,
)
_KIND = {
    "lc": COMMENT,
    "str": STRING,
    "ustr": USTRING,
    "dotted": DOTTED,
    "word": WORD,
    "num": NUMBER,
    "dotdot": DOTDOT,
    "punct": PUNCT,
    "bad": BAD,
}
_COMMENT_END = re.compile(r"\*\)")


class LineTok(NamedTuple):
    """A token of one line: its raw kind, its text and its code-point columns [col, end)."""

    kind: str
    text: str
    col: int
    end: int


class LineScan(NamedTuple):
    tokens: tuple[LineTok, ...]
    in_comment_after: bool  # the line ends inside an unterminated (* block comment
    open_comment_col: int  # column of the `(*` that is still open at the line's end, or -1
    fast: ClassicNew | None = None  # a whole classic statement read by fdd_lang.fastpath (no tokens kept)


def is_statement_start(tok: LineTok) -> bool:
    """A statement keyword or a classic header: where fdd_lang.statements may cut."""
    kind = tok.kind
    return (kind is WORD and tok.text in STATEMENT_WORDS) or (
        kind is DOTTED and tok.text.startswith(HEADER_PREFIX)
    )


def normalize(text: str) -> str:
    """Line ends become \\n: the editor, Lark and Python's splitlines otherwise disagree on line numbers."""
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text


def scan_lines(lines: list[str]) -> list[LineScan]:
    """The tokens of every line, each read in the comment state the line before left (no cache)."""
    out: list[LineScan] = []
    in_comment = False
    for line in lines:
        scan = scan_line(line, in_comment)
        out.append(scan)
        in_comment = scan.in_comment_after
    return out


def scan_line(line: str, in_comment: bool) -> LineScan:
    """Tokens of one line given whether it starts inside a block comment."""
    out: list[LineTok] = []
    append = out.append
    new = tuple.__new__  # LineTok(...) without the Python-level __new__ of a NamedTuple
    kinds = _KIND
    pos = 0
    n = len(line)
    if in_comment:
        m = _COMMENT_END.search(line)
        if m is None:
            return LineScan((LineTok(COMMENT, line, 0, n),) if n else (), True, -1)
        append(LineTok(COMMENT, line[: m.end()], 0, m.end()))
        pos = m.end()
    while True:
        for m in _TOKEN_RE.finditer(line, pos):
            group = m.lastgroup
            text = m[group]  # type: ignore[index]
            end = m.end()
            if group == "bc":
                col = end - 2
                close = _COMMENT_END.search(line, end)
                if close is None:
                    append(LineTok(COMMENT, line[col:], col, n))
                    return LineScan(tuple(out), True, col)
                pos = close.end()
                append(LineTok(COMMENT, line[col:pos], col, pos))
                break  # go on after the comment
            append(new(LineTok, (kinds[group], text, end - len(text), end)))
        else:
            return LineScan(tuple(out), False, -1)


class LineCache:
    """Scans of lines keyed by (text, starts-in-comment); kept across edits, pruned to the lines in use.

    With `fast`, a line that is a well-formed standalone classic statement is kept as the syntax
    node fdd_lang.fastpath reads from it instead of as tokens (see `unfast` for when that
    assumption fails).
    """

    def __init__(self, fast: bool = False) -> None:
        self._cache: dict[tuple[str, bool], LineScan] = {}
        self._slow: dict[str, LineScan] = {}
        self.fast = fast
        self.scanned = 0
        self.fresh_fast = 0  # fast lines scanned by the last call

    def scan(self, lines: list[str]) -> list[LineScan]:
        old = self._cache
        new: dict[tuple[str, bool], LineScan] = {}
        out: list[LineScan] = []
        in_comment = False
        fast = self.fast
        fresh_fast = 0
        states_seen: dict = {}  # shared state nodes of this scan (fdd_lang.fastpath.classic_line)
        for line in lines:
            key = (line, in_comment)
            s = new.get(key)
            if s is None:
                s = old.get(key)
                if s is None:
                    fl = (
                        classic_line(line, states_seen)
                        if fast and not in_comment and line.lstrip().startswith("NEW")
                        else None
                    )
                    if fl is not None:
                        s = LineScan((), False, -1, fl)
                        fresh_fast += 1
                    else:
                        s = scan_line(line, in_comment)
                    self.scanned += 1
                new[key] = s
            out.append(s)
            in_comment = s.in_comment_after
        self._cache = new
        self.fresh_fast = fresh_fast
        return out

    def unfast(self, lines: list[str], scans: list[LineScan]) -> None:
        """Rescan, as tokens, fast lines whose statement goes on in the next line."""
        n = len(scans)
        slow_old, self._slow = self._slow, {}
        for i in range(n):
            if scans[i].fast is None:
                continue
            j = i + 1
            while j < n:
                sj = scans[j]
                if sj.fast is not None:
                    break
                sig = [t for t in sj.tokens if t.kind is not COMMENT]
                if sig:
                    first = sig[0]
                    if not (is_statement_start(first) or (first.kind is PUNCT and first.text == "~")):
                        scans[i] = slow_old.get(lines[i]) or scan_line(lines[i], False)
                        self._slow[lines[i]] = scans[i]
                    break
                if sj.in_comment_after:
                    scans[i] = scan_line(lines[i], False)
                    break
                j += 1
