"""Settings through `workspace/configuration` (section `fdd`, fdd_lsp.settings), fetched after
`initialized` and on every `workspace/didChangeConfiguration`; and the file watcher for `.fdd`
files, registered where the client allows it (included files changed on disk re-check their
includers)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lsp.settings import SECTION, Settings

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


async def fetch_settings(ls: FddServer) -> None:
    caps = ls.client_capabilities.workspace
    if caps is None or not caps.configuration:
        return
    got = await ls.workspace_configuration_async(
        types.ConfigurationParams(items=[types.ConfigurationItem(section=SECTION)])
    )
    try:
        new = Settings.from_json(got[0] if got else None)
    except ValueError as exc:
        ls.window_show_message(types.ShowMessageParams(types.MessageType.Error, f"fdd-lsp settings: {exc}"))
        return
    old, ls.settings = ls.settings, new
    if new.max_file_size != old.max_file_size:
        for uri in list(ls.workspace.text_documents):
            ls.scheduler.schedule(uri, force=True)
    inlay = ls.client_capabilities.workspace.inlay_hint if ls.client_capabilities.workspace else None
    if inlay is not None and inlay.refresh_support and new != old:
        ls.workspace_inlay_hint_refresh(None)


def register(server: FddServer) -> None:
    @server.feature(types.INITIALIZED)
    async def initialized(ls: FddServer, params: types.InitializedParams) -> None:
        caps = ls.client_capabilities.workspace
        watched = caps.did_change_watched_files if caps is not None else None
        if watched is not None and watched.dynamic_registration:
            opts = types.DidChangeWatchedFilesRegistrationOptions(
                watchers=[types.FileSystemWatcher(glob_pattern="**/*.fdd")]
            )
            try:
                await ls.client_register_capability_async(
                    types.RegistrationParams(
                        registrations=[
                            types.Registration("fdd-watch", types.WORKSPACE_DID_CHANGE_WATCHED_FILES, opts)
                        ]
                    )
                )
            except Exception as exc:  # noqa: BLE001 - the client refused: include changes on disk go unseen
                ls.log_error("could not register the .fdd file watcher", exc)
        await fetch_settings(ls)

    @server.feature(types.WORKSPACE_DID_CHANGE_CONFIGURATION)
    async def did_change_configuration(ls: FddServer, params: types.DidChangeConfigurationParams) -> None:
        await fetch_settings(ls)
