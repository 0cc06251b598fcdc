"""What the feature handlers share: the analysis at a request's position, spans as locations."""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types
from pygls.workspace.position_codec import PositionCodec

from fdd_lang.lexer import normalize
from fdd_lang.span import Pos, Span
from fdd_lsp.analysis import Analysis, path_to_uri
from fdd_lsp.positions import from_client_position, span_to_range

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


class Texts:
    """The lines of any file a result points into: the analysed document, an open editor, the disk."""

    def __init__(self, analysis: Analysis, open_texts: dict[str, tuple[int | None, str]]) -> None:
        self.analysis = analysis
        self.open_texts = open_texts
        self._cache: dict[str, list[str]] = {analysis.path: analysis.lines}

    def lines(self, path: str) -> list[str]:
        got = self._cache.get(path)
        if got is None:
            t = self.open_texts.get(path)
            if t is not None:
                got = normalize(t[1]).split("\n")
            else:
                try:
                    with open(path, encoding="utf-8") as f:
                        got = normalize(f.read()).split("\n")
                except (OSError, UnicodeDecodeError):
                    got = []
            self._cache[path] = got
        return got


class Ctx:
    """One request's view: the analysis, the negotiated codec and the files it may point into."""

    def __init__(self, ls: FddServer, analysis: Analysis) -> None:
        self.ls = ls
        self.a = analysis
        self.codec: PositionCodec = ls.workspace.position_codec
        self.texts = Texts(analysis, ls.documents.open_texts)

    def pos(self, position: types.Position) -> Pos:
        return from_client_position(self.a.lines, position, self.codec)

    def range(self, span: Span) -> types.Range:
        return span_to_range(self.texts.lines(span.file), span, self.codec)

    def location(self, span: Span) -> types.Location:
        return types.Location(path_to_uri(span.file), self.range(span))


async def context(ls: FddServer, uri: str) -> Ctx:
    return Ctx(ls, await ls.scheduler.latest(uri))
