"""Pull diagnostics (`textDocument/diagnostic`): the same diagnostics as the pushed ones, for the
document's current version, with `resultId` = the version so an unchanged document answers
`unchanged`."""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lsp.diagnostics import to_lsp

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


def result_id(version: int | None, text: str) -> str:
    return f"{version}:{hash(text) & 0xFFFFFFFF:08x}"


def register(server: FddServer) -> None:
    @server.feature(
        types.TEXT_DOCUMENT_DIAGNOSTIC,
        types.DiagnosticOptions(identifier="fdd", inter_file_dependencies=True, workspace_diagnostics=False),
    )
    async def diagnostic(ls: FddServer, params: types.DocumentDiagnosticParams):
        a = await ls.scheduler.latest(params.text_document.uri)
        rid = result_id(a.version, a.text)
        if params.previous_result_id == rid:
            return types.UnchangedDocumentDiagnosticReport(result_id=rid)
        items = to_lsp(a, ls.workspace.position_codec, ls.documents.open_texts)
        return types.FullDocumentDiagnosticReport(items=items, result_id=rid)
