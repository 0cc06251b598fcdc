r"""The tokenizer: one pass per line, cached by line text, shared by the splitter, parser and formatter.

Tokenizing line by line (with the block-comment state carried from line to line) lets the
incremental parser reuse the tokens of every unchanged line after an edit. Tokens are plain tuples
for speed; words are classified into keywords later, per statement, because the classic and the
extended language reserve different words.

The scanner itself is C (`scan_line` in fdd_lang/native/_cparse.c, the only one). Per token, after white
space (space, tab, form feed, vertical tab, U+001C-U+001F, U+0085, U+00A0, U+2028, U+2029, U+FEFF):
`# ...` to the line's end and `(* ... *)` (which may span lines) are COMMENT; `"..."` is STRING, a
`"` without its closing quote on the line USTRING (to the line's end); a word is a letter or `_`
(any script: Python's `[^\W\d]`) then letters, digits and `_`, and words joined by dots
(`FDDObj.Sphere`) are DOTTED; NUMBER is `[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?`; `..` is DOTDOT; one of
`(){},:=+-*/^~` is PUNCT; any other character is BAD (E102).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from fdd_lang.syntax import ClassicNew

from fdd_lang.fastpath import classic_line
from fdd_lang.keywords import HEADER_PREFIX, STATEMENT_WORDS
from fdd_lang.native import cparse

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


cparse.configure_lexer(
    LineTok, LineScan, (WORD, DOTTED, NUMBER, STRING, USTRING, DOTDOT, PUNCT, COMMENT, BAD)
)
_scan_line = cparse.scan_line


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
    return _scan_line(line, in_comment)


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
        """Every line's scan; the cache keeps only these lines afterwards."""
        fresh: dict[tuple[str, bool], LineScan] = {}
        out = self._scan(lines, 0, len(lines), False, fresh)
        self._cache = fresh
        return out

    def scan_range(self, lines: list[str], start: int, stop: int, in_comment: bool) -> list[LineScan]:
        """The scans of lines[start:stop], the first read in comment state `in_comment`; the cache
        keeps what it had (the lines outside the range are still in use) and grows by these."""
        return self._scan(lines, start, stop, in_comment, self._cache)

    def release(self) -> None:
        """Keep no scans (a one-shot parse lets each go once its statements are parsed); the
        counters stay."""
        self._cache = {}
        self._slow = {}

    def __len__(self) -> int:
        """Distinct (line, comment state) scans kept, and slow rescans of fast lines kept."""
        return len(self._cache) + len(self._slow)

    def _scan(
        self,
        lines: list[str],
        start: int,
        stop: int,
        in_comment: bool,
        into: dict[tuple[str, bool], LineScan],
    ) -> list[LineScan]:
        # the loop is C (cparse.scan_lines): a Python loop cost 1.2 us a line, as much as the scans
        out, scanned, fresh_fast = cparse.scan_lines(
            lines, start, stop, in_comment, into, self._cache, classic_line if self.fast else None, {}
        )
        self.scanned += scanned
        self.fresh_fast = fresh_fast
        return out

    def unfast(
        self, lines: list[str], scans: list[LineScan], start: int = 0, stop: int | None = None
    ) -> None:
        """Rescan, as tokens, fast lines whose statement goes on in the next line. Over the whole file
        (no `start`, `stop`) the kept rescans are pruned to its lines; over a range they are kept."""
        n = len(scans)
        if start == 0 and stop is None:
            slow_old, self._slow = self._slow, {}
        else:
            slow_old = self._slow
        end = n if stop is None else stop
        i = cparse.next_fast(scans, start, end)  # C: an extended file has none, and 80,000 lines cost 5 ms
        while i < end:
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
            i = cparse.next_fast(scans, i + 1, end)
