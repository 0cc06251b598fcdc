"""The server's open documents: pygls's `TextDocument` with an incremental change that costs the
edit, not the document.

pygls applies a change by walking every line of the document in Python and writing it into a
buffer (about 3 ms a keystroke at 10,000 lines, before any analysis), and it splits lines with
`str.splitlines`, which also breaks at form feeds, `\\x1c`-`\\x1e`, NEL and U+2028/9, where LSP
clients do not (LSP lines end at `\\n`, `\\r\\n` or `\\r`): a document holding one of those got
later edits applied to the wrong line. Here a document keeps the offsets its lines start at;
a change is two slices and a join, and the offsets after it move by its length.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from collections.abc import Sequence
from itertools import accumulate
from typing import Any

from lsprotocol import types
from pygls.protocol import LanguageServerProtocol
from pygls.workspace import TextDocument, Workspace

_BREAK = re.compile(r"\r\n?|\n")


def line_starts(text: str) -> list[int]:
    """The offset each line of `text` starts at, LSP's way (a line ends at \\n, \\r\\n or \\r)."""
    if "\r" not in text:
        return [0, *accumulate(len(line) + 1 for line in text.split("\n")[:-1])]
    return [0, *(m.end() for m in _BREAK.finditer(text))]


def _column(line: str, character: int, encoding: str) -> int:
    """A client column (in `encoding`'s code units) as a code-point index into `line`; past the
    end clamps to the end, inside a character's units rounds up to the next character."""
    if encoding == types.PositionEncodingKind.Utf32:
        return min(character, len(line))
    wide = 2 if encoding == types.PositionEncodingKind.Utf16 else 4
    units = 0
    for i, c in enumerate(line):
        if units >= character:
            return i
        o = ord(c)
        if encoding == types.PositionEncodingKind.Utf16:
            units += 1 if o < 0x10000 else wide
        else:
            units += 1 if o < 0x80 else 2 if o < 0x800 else 3 if o < 0x10000 else 4
    return len(line)


class FddTextDocument(TextDocument):
    """A TextDocument whose incremental change slices the text at two offsets."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._starts: list[int] | None = None  # line_starts(self._source), while it is current

    def starts(self) -> list[int]:
        if self._starts is None:
            self._starts = line_starts(self.source)
        return self._starts

    def offset(self, position: types.Position) -> int:
        """The text offset of a client position (a line past the end is the end of the text)."""
        text = self.source
        starts = self.starts()
        if position.line >= len(starts):
            return len(text)
        a = starts[position.line]
        b = starts[position.line + 1] if position.line + 1 < len(starts) else len(text)
        line = text[a:b].rstrip("\r\n")
        encoding = self.position_codec.encoding or types.PositionEncodingKind.Utf16
        return a + _column(line, position.character, encoding)

    def _apply_incremental_change(self, change: types.TextDocumentContentChangePartial) -> None:
        text = self.source
        a, b = self.offset(change.range.start), self.offset(change.range.end)
        if b < a:
            a, b = b, a
        new = change.text
        self._source = text[:a] + new + text[b:]
        starts = self._starts
        if starts is None or "\r" in text or "\r" in new:
            self._starts = None  # \r\n may be split or joined at the edges: counted again when needed
            return
        la, lb = bisect_right(starts, a) - 1, bisect_right(starts, b) - 1
        moved = starts[:la + 1]
        i = new.find("\n")
        while i >= 0:
            moved.append(a + i + 1)
            i = new.find("\n", i + 1)
        delta = len(new) - (b - a)
        moved.extend([s + delta for s in starts[lb + 1 :]])
        self._starts = moved

    def _apply_full_change(self, change: types.TextDocumentContentChangeEvent) -> None:
        super()._apply_full_change(change)
        self._starts = None

    @property
    def lines(self) -> Sequence[str]:
        """The lines with their ends, LSP's way (not `str.splitlines`'s); as pygls's, without the
        empty line after a final line end."""
        text = self.source
        starts = self.starts()
        out = [text[s:e] for s, e in zip(starts, [*starts[1:], len(text)], strict=True)]
        if out and not out[-1]:
            out.pop()
        return tuple(out)


class FddWorkspace(Workspace):
    """pygls's Workspace, whose text documents are FddTextDocuments."""

    def _create_text_document(self, doc_uri: str, source: str | None = None, version: int | None = None,
                              language_id: str | None = None) -> TextDocument:
        return FddTextDocument(doc_uri, source=source, version=version, language_id=language_id,
                               sync_kind=self._sync_kind, position_codec=self.position_codec)


class FddProtocol(LanguageServerProtocol):
    """pygls's protocol, whose workspace (made on `initialize`) is an FddWorkspace."""

    @property
    def _workspace(self) -> Workspace | None:
        return self.__dict__.get("_fdd_workspace")

    @_workspace.setter
    def _workspace(self, ws: Workspace | None) -> None:
        if ws is not None and not isinstance(ws, FddWorkspace):  # the server syncs incrementally
            ws = FddWorkspace(ws.root_uri, types.TextDocumentSyncKind.Incremental,
                              list(ws.folders.values()), ws.position_encoding)
        self.__dict__["_fdd_workspace"] = ws
