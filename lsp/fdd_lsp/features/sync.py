"""Document synchronisation (incremental): every open or change schedules an analysis, whose
diagnostics are pushed when it is still the newest version; a change to a file (open or on disk)
re-checks every open document that includes it."""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lsp.analysis import uri_to_path

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


def _touch(ls: FddServer, uri: str) -> None:
    doc = ls.workspace.text_documents.get(uri)
    path = uri_to_path(uri)
    if doc is not None:
        ls.documents.open_texts[path] = (doc.version, doc.source)
    ls.scheduler.schedule(uri)
    ls.scheduler.changed_path(path)


def register(server: FddServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: FddServer, params: types.DidOpenTextDocumentParams) -> None:
        _touch(ls, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: FddServer, params: types.DidChangeTextDocumentParams) -> None:
        _touch(ls, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: FddServer, params: types.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        path = uri_to_path(uri)
        ls.documents.open_texts.pop(path, None)
        box = [ls.documents.close(uri)]  # held by the box alone
        ls.scheduler.forget(uri)
        ls.published.pop(uri, None)
        ls.scheduler.release(box)  # last: every other holder has let go
        ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))
        ls.scheduler.changed_path(path)  # its includers now read the file from the disk

    @server.feature(types.WORKSPACE_DID_CHANGE_WATCHED_FILES)
    def did_change_watched(ls: FddServer, params: types.DidChangeWatchedFilesParams) -> None:
        for change in params.changes:
            path = uri_to_path(change.uri)
            if path not in ls.documents.open_texts:  # an open editor's text wins over the disk
                ls.scheduler.changed_path(path)
