"""What the server knows about one open document at one version.

Every feature reads a document through `DocumentStore.analysis(uri)`: the text, its version and the
compiled scene with its diagnostics, computed once per version by the document's own
`IncrementalParser` (so an edit re-parses only the statements it touched).
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, field

from pygls.uris import to_fs_path

from fdd_lang.compiler import CompileResult, IncrementalParser


@dataclass(frozen=True)
class Analysis:
    uri: str
    version: int | None
    text: str
    path: str  # the file-system path ("<uri>" for documents without one)
    result: CompileResult

    @property
    def scene(self):
        return self.result.scene


@dataclass
class _Doc:
    parser: IncrementalParser
    current: Analysis | None = None
    lock: threading.Lock = field(default_factory=threading.Lock)


class DocumentStore:
    """One incremental parser per open document; the analysis of its latest version."""

    def __init__(self) -> None:
        self._docs: dict[str, _Doc] = {}
        self._lock = threading.Lock()

    def _doc(self, uri: str) -> _Doc:
        with self._lock:
            doc = self._docs.get(uri)
            if doc is None:
                path = to_fs_path(uri) or f"<{uri}>"
                base = os.path.dirname(path) if not path.startswith("<") else os.getcwd()
                doc = self._docs[uri] = _Doc(IncrementalParser(path, base))
            return doc

    def update(self, uri: str, text: str, version: int | None) -> Analysis:
        """Compile `text` as version `version` of `uri` (a no-op when that version is current)."""
        doc = self._doc(uri)
        with doc.lock:
            cur = doc.current
            if cur is not None and cur.version == version and cur.text == text:
                return cur
            result = doc.parser.update(text)
            doc.current = Analysis(uri, version, text, doc.parser.file, result)
            return doc.current

    def analysis(self, uri: str) -> Analysis | None:
        doc = self._docs.get(uri)
        return doc.current if doc is not None else None

    def close(self, uri: str) -> None:
        with self._lock:
            self._docs.pop(uri, None)

    def uris(self) -> list[str]:
        return list(self._docs)
