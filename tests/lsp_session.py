"""A pytest-lsp client for the real `fdd-lsp` over stdio, with diagnostics recorded by version.

The default pytest-lsp client keeps only the last diagnostics per URI; the tests here must wait
for the diagnostics of one exact document version, so this client keeps every publication and
wakes the waiters.
"""

from __future__ import annotations

import asyncio
import os
import sys
from pathlib import Path

from lsprotocol import types
from pygls.protocol import default_converter
from pytest_lsp import ClientServerConfig, LanguageClient
from pytest_lsp.client import DEFAULT_CLIENT_FEATURES, register_lsp_features

SERVER = str(Path(sys.executable).with_name("fdd-lsp"))


class FddClient(LanguageClient):
    def __init__(self) -> None:
        super().__init__(converter_factory=default_converter)
        self.published: list[types.PublishDiagnosticsParams] = []
        self.changed = asyncio.Event()
        self.versions: dict[str, int] = {}
        self.registrations: list[types.Registration] = []

    async def diagnostics_for(
        self, uri: str, version: int | None, timeout: float = 30.0
    ) -> list[types.Diagnostic]:
        """The diagnostics published for `uri` at `version` (waiting for them)."""
        async def wait() -> list[types.Diagnostic]:
            while True:
                for p in reversed(self.published):
                    if p.uri == uri and p.version == version:
                        return list(p.diagnostics)
                self.changed.clear()
                await self.changed.wait()

        return await asyncio.wait_for(wait(), timeout)

    async def next_publication(
        self, uri: str, after: int, timeout: float = 30.0
    ) -> types.PublishDiagnosticsParams:
        """The first publication for `uri` with index >= `after` in `published`."""
        async def wait() -> types.PublishDiagnosticsParams:
            while True:
                for p in self.published[after:]:
                    if p.uri == uri:
                        return p
                self.changed.clear()
                await self.changed.wait()

        return await asyncio.wait_for(wait(), timeout)

    async def wait_until(self, uri: str, pred, timeout: float = 30.0) -> types.PublishDiagnosticsParams:
        """The first publication for `uri`, from the latest one on, whose diagnostics satisfy `pred`."""
        start = max((i for i, p in enumerate(self.published) if p.uri == uri), default=0)

        async def wait() -> types.PublishDiagnosticsParams:
            while True:
                for p in self.published[start:]:
                    if p.uri == uri and pred(list(p.diagnostics)):
                        return p
                self.changed.clear()
                await self.changed.wait()

        return await asyncio.wait_for(wait(), timeout)

    def open(self, uri: str, text: str, version: int = 1) -> None:
        self.versions[uri] = version
        self.text_document_did_open(
            types.DidOpenTextDocumentParams(types.TextDocumentItem(uri, "fdd", version, text))
        )

    def edit(self, uri: str, start: tuple[int, int], end: tuple[int, int], text: str) -> int:
        """One incremental change; returns the new version."""
        v = self.versions[uri] = self.versions[uri] + 1
        rng = types.Range(types.Position(*start), types.Position(*end))
        self.text_document_did_change(
            types.DidChangeTextDocumentParams(
                types.VersionedTextDocumentIdentifier(version=v, uri=uri),
                [types.TextDocumentContentChangePartial(range=rng, text=text)],
            )
        )
        return v

    def replace_all(self, uri: str, text: str) -> int:
        v = self.versions[uri] = self.versions[uri] + 1
        self.text_document_did_change(
            types.DidChangeTextDocumentParams(
                types.VersionedTextDocumentIdentifier(version=v, uri=uri),
                [types.TextDocumentContentChangeWholeDocument(text=text)],
            )
        )
        return v


def _publish(client: FddClient, params: types.PublishDiagnosticsParams) -> None:
    client.diagnostics[params.uri] = params.diagnostics
    client.published.append(params)
    client.changed.set()


def _register(client: FddClient, params: types.RegistrationParams) -> None:
    client.registrations.extend(params.registrations)


def make_client() -> FddClient:
    client = FddClient()
    register_lsp_features(
        client,
        {
            **DEFAULT_CLIENT_FEATURES,
            types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS: _publish,
            types.CLIENT_REGISTER_CAPABILITY: _register,
        },
    )
    return client


CONFIG = ClientServerConfig(server_command=[SERVER], client_factory=make_client, server_env=dict(os.environ))


def capabilities(encodings: list[str] | None = None) -> types.ClientCapabilities:
    """A client like VS Code's, as far as these tests need."""
    return types.ClientCapabilities(
        general=types.GeneralClientCapabilities(position_encodings=encodings) if encodings else None,
        workspace=types.WorkspaceClientCapabilities(
            configuration=True,
            did_change_watched_files=types.DidChangeWatchedFilesClientCapabilities(dynamic_registration=True),
            workspace_edit=types.WorkspaceEditClientCapabilities(document_changes=False),
        ),
        text_document=types.TextDocumentClientCapabilities(
            publish_diagnostics=types.PublishDiagnosticsClientCapabilities(
                related_information=True, version_support=True, code_description_support=True
            ),
            completion=types.CompletionClientCapabilities(
                completion_item=types.ClientCompletionItemOptions(
                    snippet_support=True, documentation_format=[types.MarkupKind.Markdown]
                )
            ),
            document_symbol=types.DocumentSymbolClientCapabilities(hierarchical_document_symbol_support=True),
            rename=types.RenameClientCapabilities(prepare_support=True),
        ),
    )


async def start(client: FddClient, encodings: list[str] | None = None) -> types.InitializeResult:
    return await client.initialize_session(
        types.InitializeParams(capabilities=capabilities(encodings), root_uri=None)
    )
