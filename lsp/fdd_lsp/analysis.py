"""What the server knows about one open document at one version.

Every feature reads a document through `DocumentStore`: the text, its version and the compiled
scene with its diagnostics, computed once per version by the document's own `IncrementalParser`
(so an edit re-parses only the statements it touched). Included files are read from the editor
when they are open there (their unsaved text), from the disk otherwise.
"""

from __future__ import annotations

import gc
import os
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

from pygls.uris import from_fs_path, to_fs_path

from fdd_lang.compiler import CompileResult, IncrementalParser
from fdd_lang.lexer import LineScan, normalize, scan_lines
from fdd_lang.lower import SourceFile
from fdd_lang.parser import freeze_until_exit, gc_paused
from fdd_lang.statements import Stmt, split


def uri_to_path(uri: str) -> str:
    """The file-system path of a URI, or `<uri>` for one without (an untitled editor)."""
    path = to_fs_path(uri)
    return os.path.normpath(path) if path else f"<{uri}>"


def path_to_uri(path: str) -> str:
    if path.startswith("<") and path.endswith(">"):
        return path[1:-1]
    uri = from_fs_path(path)
    if uri is None:
        raise ValueError(f"no URI for path {path!r}")
    return uri


@dataclass(frozen=True, eq=False)
class Analysis:
    uri: str
    version: int | None
    text: str
    path: str  # the file-system path ("<uri>" for documents without one)
    result: CompileResult
    source: SourceFile | None  # the parsed document (None when it was too large to analyse)
    included: dict[str, SourceFile] = field(default_factory=dict)  # path -> parsed included file
    too_large: bool = False

    @property
    def scene(self):
        return self.result.scene

    @cached_property
    def lines(self) -> list[str]:
        """The analysed text's lines, as the parser and LSP count them."""
        return normalize(self.text).split("\n")

    @cached_property
    def scans(self) -> list[LineScan]:
        """The tokens of every line (the lexer's), for the token-level features."""
        return scan_lines(self.lines)

    @cached_property
    def statements(self) -> list[Stmt]:
        """The top-level statements of the analysed text (fdd_lang.statements.split over `scans`)."""
        return split(self.scans).statements

    @cached_property
    def index(self):
        """Definitions and references of every name (fdd_lsp.symbols), built on first use."""
        from fdd_lsp.symbols import build_index

        return build_index(self)


class Collector:
    """Keeps Python's cycle collector off the analyses: after each one, every object alive is moved
    to the permanent generation (`gc.freeze`), so a full collection scans only what is new since.

    Without it a full collection walks every span, state and token of every open document (about
    0.2 s per 2,000-line document on an idle core), once per few edits (each edit leaves a few
    thousand new long-lived objects). Frozen objects are still freed by reference counting (the
    IR and the caches hold no cycles); only cyclic garbage made before a freeze stays, so when the
    interpreter's allocated blocks have grown to twice what they were after the last full
    collection (plus `slack`), a full collection is `due`: the scheduler runs it (`collect`) on
    the analysis thread once no analysis has run for a second, or after half a minute whatever
    the editor does (it walks every live object: 0.2-0.5 s with two 2,000-line documents, a
    pause no keystroke should wait for). The rest is frozen again after it, and memory
    stays within about twice the live set. (`sys.getallocatedblocks` walks the arenas, well under
    a millisecond; `gc.get_freeze_count` would walk every frozen object, 40 ms for one document.)
    """

    def __init__(self, slack: int = 200_000) -> None:
        self.slack = slack
        self.base: int | None = None  # allocated blocks after the last full collection
        self.full_collections = 0
        self.due_since: float | None = None  # time.monotonic() when a full collection became due

    @property
    def due(self) -> bool:
        return self.due_since is not None

    def after_analysis(self) -> None:
        if self.base is None:
            self.base = sys.getallocatedblocks()
        elif self.due_since is None and sys.getallocatedblocks() > 2 * self.base + self.slack:
            self.due_since = time.monotonic()
        freeze_until_exit()  # handed back at exit (no nanobind leak reports)

    def collect(self) -> None:
        """The full collection that is due (on the analysis thread: never beside an analysis)."""
        gc.unfreeze()
        gc.collect()
        self.full_collections += 1
        self.base = sys.getallocatedblocks()
        self.due_since = None
        freeze_until_exit()  # handed back at exit (no nanobind leak reports)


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
        #: the editor's text of every open document, by path: included files are read from here
        self.open_texts: dict[str, tuple[int | None, str]] = {}
        #: called after every new analysis (uri, analysis) and every close (uri): features that keep
        #: per-version work (the hover's picture pre-warmer) follow the documents through these
        self.on_update: list[Callable[[str, Analysis], None]] = []
        self.on_close: list[Callable[[str], None]] = []
        self.collector = Collector()

    def _reader(self, path: str) -> tuple[object, str] | None:
        got = self.open_texts.get(path)
        if got is None:
            return None
        return ("editor", got[0], len(got[1]), hash(got[1])), got[1]

    def _doc(self, uri: str) -> _Doc:
        with self._lock:
            doc = self._docs.get(uri)
            if doc is None:
                path = uri_to_path(uri)
                base = os.path.dirname(path) if not path.startswith("<") else os.getcwd()
                doc = self._docs[uri] = _Doc(IncrementalParser(path, base, reader=self._reader))
            return doc

    def update(
        self, uri: str, text: str, version: int | None, max_size: int | None = None, force: bool = False
    ) -> Analysis:
        """Compile `text` as version `version` of `uri`: a no-op when that exact text is current,
        unless `force` (an included file changed)."""
        doc = self._doc(uri)
        # the collector stays off until the new objects are frozen (after_analysis): a collection
        # triggered by any allocation in between, in this thread or the event loop's, walked the
        # whole new version first (15-27 ms a keystroke at 10,000 lines, all of it in vain)
        with doc.lock, gc_paused():
            cur = doc.current
            if not force and cur is not None and cur.version == version and cur.text == text:
                return cur
            p = doc.parser
            if max_size is not None and len(text) > max_size:
                doc.current = Analysis(uri, version, text, p.file, CompileResult(None, ()), None, {}, True)
                return doc.current
            result = p.update(text)
            doc.current = a = Analysis(uri, version, text, p.file, result, p.source, dict(p.included))
            self.collector.after_analysis()
        for listener in self.on_update:
            listener(uri, a)
        return a

    def analysis(self, uri: str) -> Analysis | None:
        doc = self._docs.get(uri)
        return doc.current if doc is not None else None

    def close(self, uri: str) -> object | None:
        """Forget `uri`. Returns its state (the parser with its caches, the last analysis) for the
        caller to free: done here, that would be one pause of ~90 ms at 10,000 lines
        (Scheduler.release frees it a step at a time)."""
        with self._lock:
            state = self._docs.pop(uri, None)
        for listener in self.on_close:
            listener(uri)
        return state

    def uris(self) -> list[str]:
        return list(self._docs)

    def includers(self, path: str) -> list[str]:
        """The open documents whose last analysis read `path` (directly or through another include)."""
        out = []
        for uri, doc in list(self._docs.items()):
            a = doc.current
            if a is not None and path in a.included:
                out.append(uri)
        return out
