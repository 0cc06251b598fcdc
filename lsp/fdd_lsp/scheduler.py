"""Analyses run off the event loop, newest version only.

One worker thread runs every analysis (an `IncrementalParser` is not shared between threads), so
the event loop keeps reading messages while a document is compiled; the same thread frees what
a closed document held, a step at a time, and runs the cycle collector's rare full collection,
while no analysis waits (`_housekeep`). A document has at most one
analysis in flight; when it finishes and the editor has moved on, the next round takes the newest
text, so a burst of edits costs one analysis per round, not one per edit, and only the newest
version's diagnostics are published. Requests that need the analysis of the current version
await it (`latest`); a cancelled request never cancels the analysis others wait for.
"""

from __future__ import annotations

import asyncio
import logging
import time
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from typing import TYPE_CHECKING, Any, Protocol

from fdd_lsp.analysis import Analysis, DocumentStore, uri_to_path
from fdd_lsp.release import Releaser

if TYPE_CHECKING:
    from pygls.workspace import Workspace

    from fdd_lsp.settings import Settings


class Host(Protocol):
    """What the scheduler needs of the server (the server owns the scheduler, not the reverse)."""

    documents: DocumentStore
    settings: Settings

    @property
    def workspace(self) -> Workspace: ...

    def publish(self, a: Analysis) -> None: ...

    def log_error(self, what: str, exc: BaseException) -> None: ...

log = logging.getLogger(__name__)


class DocumentClosed(Exception):
    """The document is not open (any more): there is nothing to analyse."""


class Scheduler:
    def __init__(self, server: Host) -> None:
        self.server = server
        self.executor = ThreadPoolExecutor(1, thread_name_prefix="fdd-analysis")
        self.tasks: dict[str, asyncio.Task] = {}
        self.forced: set[str] = set()  # documents whose includes changed: analyse even if unchanged
        self.rounds = 0  # analyses run (for tests and the benchmark)
        self.releaser = Releaser()  # what closed documents left, freed a step at a time
        self._tidying: asyncio.Task | None = None  # see `_housekeep`
        self._last_analysis = 0.0  # loop time when the last analysis ended
        self._release_since = 0.0  # loop time when the release now pending began
        self.release_quiet = 0.05  # seconds without analyses before a release step
        self.release_patience = 2.0  # seconds after which steps go on between analyses
        self.release_pause = 0.0005  # seconds between two steps (the GIL free for the event loop)
        self.collect_quiet = 1.0  # seconds without analyses before a due full collection
        self.collect_patience = 30.0  # seconds after which a due collection runs anyway

    def schedule(self, uri: str, force: bool = False) -> asyncio.Task:
        if force:
            self.forced.add(uri)
        task = self.tasks.get(uri)
        if task is None or task.done():
            task = asyncio.get_running_loop().create_task(self._run(uri))
            task.add_done_callback(partial(self._done, uri))
            self.tasks[uri] = task
        return task

    def _done(self, uri: str, task: asyncio.Task) -> None:
        if task.cancelled():
            return
        exc = task.exception()
        if isinstance(exc, DocumentClosed):  # closed mid-analysis: nothing to say, nothing to keep
            if self.tasks.get(uri) is task:
                del self.tasks[uri]
        elif exc is not None:
            self.server.log_error("analysis failed", exc)

    async def _run(self, uri: str) -> Analysis:
        await asyncio.sleep(0)  # let the notifications already read land first
        loop = asyncio.get_running_loop()
        ws = self.server.workspace
        while True:
            doc = ws.text_documents.get(uri)
            if doc is None:
                raise DocumentClosed(uri)
            version, text = doc.version, doc.source
            force = uri in self.forced
            self.forced.discard(uri)
            limit = self.server.settings.max_file_size
            a = await loop.run_in_executor(
                self.executor, self.server.documents.update, uri, text, version, limit, force
            )
            self.rounds += 1
            self._last_analysis = loop.time()
            self._tidy()  # the analysis may have made a full collection due
            doc = ws.text_documents.get(uri)
            if doc is None:
                raise DocumentClosed(uri)
            if doc.version == version and doc.source is text and uri not in self.forced:
                self.server.publish(a)
                return a

    async def latest(self, uri: str) -> Analysis:
        """The analysis of the document's current version (waiting for it when it is not ready)."""
        doc = self.server.workspace.text_documents.get(uri)
        if doc is None:
            raise DocumentClosed(f"{uri} is not open")
        a = self.server.documents.analysis(uri)
        task = self.tasks.get(uri)
        if (
            a is not None
            and a.version == doc.version
            and a.text == doc.source
            and uri not in self.forced
            and (task is None or task.done())
        ):
            return a
        return await asyncio.shield(self.schedule(uri))

    def forget(self, uri: str) -> None:
        """A closed document: its finished task (which holds its last analysis) goes too."""
        task = self.tasks.get(uri)
        if task is not None and task.done():
            del self.tasks[uri]
        self.forced.discard(uri)

    def release(self, box: list[Any]) -> None:
        """Free what `box` holds (a closed document's state) a step of about 2 ms at a time on the
        analysis thread, while no analysis is in flight or waiting (fdd_lsp.release): dropped at
        once it would hold up the next analysis by up to 90 ms. The caller must hold no other
        reference to it: the box is emptied."""
        if not self.releaser.pending:
            self._release_since = asyncio.get_running_loop().time()
        self.releaser.add(box)
        self._tidy()

    def busy(self) -> bool:
        return any(not t.done() for t in self.tasks.values())

    def _tidy(self) -> None:
        """Start the housekeeping task if it has work (a release, a due collection) and is not running."""
        if not (self.releaser.pending or self.server.documents.collector.due):
            return
        if self._tidying is None or self._tidying.done():
            self._tidying = asyncio.get_running_loop().create_task(self._housekeep())

    async def _housekeep(self) -> None:
        """What may not hold up an analysis, on the analysis thread while the analyses are quiet.

        Release steps run once no analysis has run for `release_quiet` s; once a release has
        waited `release_patience` s, one step every `release_quiet` s even while they are not
        (the analyses lose about 4 %), so that a server that is never quiet frees it too. After
        each step the event loop gets the GIL (a step holds it throughout). Then a due full
        collection (analysis.Collector) runs once no analysis has run for `collect_quiet` s, or
        when it has been due for `collect_patience` s."""
        loop = asyncio.get_running_loop()
        r, collector = self.releaser, self.server.documents.collector
        while True:
            idle = 0.0 if self.busy() else loop.time() - self._last_analysis
            if r.pending:
                quiet = idle >= self.release_quiet
                if quiet or loop.time() - self._release_since >= self.release_patience:
                    try:
                        await loop.run_in_executor(self.executor, r.step)
                    except RuntimeError:  # the executor is shut down (the server is exiting)
                        return
                await asyncio.sleep(self.release_pause if quiet else self.release_quiet)
            elif (due := collector.due_since) is not None:
                if idle >= self.collect_quiet or time.monotonic() - due >= self.collect_patience:
                    try:
                        await loop.run_in_executor(self.executor, collector.collect)
                    except RuntimeError:
                        return
                else:
                    await asyncio.sleep(self.release_quiet)
            else:
                return

    def changed_path(self, path: str) -> None:
        """A file changed (in the editor or on disk): re-check every open document that includes it."""
        for uri in self.server.documents.includers(path):
            if uri_to_path(uri) != path:
                self.schedule(uri, force=True)
