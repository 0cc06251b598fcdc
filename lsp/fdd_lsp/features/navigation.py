"""Definition, references, document highlights and rename (with prepareRename), across includes.

The logic is in plain functions over an `Index` (fdd_lsp.symbols); rename refuses reserved words,
invalid names, names that are taken, and classic objects, whose names are not in the text.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams

from fdd_lang.span import Pos, Span
from fdd_lsp.analysis import path_to_uri
from fdd_lsp.common import Ctx, context
from fdd_lsp.symbols import Index, Occurrence, Symbol
from fdd_lsp.vocabulary import valid_name

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


class RenameRefused(ValueError):
    """The rename cannot be done; the message says why (shown to the user)."""


def definition(idx: Index, file: str, pos: Pos) -> Symbol | None:
    occ = idx.at(file, pos)
    return idx.symbols.get(occ.key) if occ is not None else None


def references(idx: Index, file: str, pos: Pos, include_declaration: bool = True) -> list[Occurrence]:
    occ = idx.at(file, pos)
    if occ is None:
        return []
    return [o for o in idx.of(occ.key) if include_declaration or not o.definition]


def check_rename(idx: Index, file: str, pos: Pos, new_name: str | None = None) -> tuple[Symbol, Occurrence]:
    """The symbol to rename at `pos`, or RenameRefused saying why not."""
    occ = idx.at(file, pos)
    if occ is None:
        raise RenameRefused("no name here to rename (objects, constants and displacements can be renamed)")
    sym = idx.symbols[occ.key]
    if sym.auto_named:
        raise RenameRefused(
            f"'{sym.name}' is a classic object's automatic name; convert its NEW line to the extended "
            "syntax first (a code action) to give it a name"
        )
    if new_name is not None:
        why = valid_name(new_name)
        if why is not None:
            raise RenameRefused(why)
        if new_name != sym.name and new_name in idx.names():
            raise RenameRefused(f"'{new_name}' is already the name of something in this scene")
    return sym, occ


def rename_edits(idx: Index, file: str, pos: Pos, new_name: str) -> dict[str, list[Span]]:
    """file -> the spans to replace by `new_name`."""
    sym, _ = check_rename(idx, file, pos, new_name)
    out: dict[str, list[Span]] = {}
    for o in idx.of(sym.key):
        out.setdefault(o.span.file, []).append(o.span)
    return out


def register(server: FddServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    async def goto_definition(ls: FddServer, params: types.DefinitionParams):
        c = await context(ls, params.text_document.uri)
        sym = definition(c.a.index, c.a.path, c.pos(params.position))
        if sym is None or not sym.definition.file:
            return None
        return c.location(sym.definition)

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    async def find_references(ls: FddServer, params: types.ReferenceParams):
        c = await context(ls, params.text_document.uri)
        occs = references(c.a.index, c.a.path, c.pos(params.position), params.context.include_declaration)
        return [c.location(o.span) for o in occs]

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    async def highlight(ls: FddServer, params: types.DocumentHighlightParams):
        c = await context(ls, params.text_document.uri)
        occs = references(c.a.index, c.a.path, c.pos(params.position))
        return [
            types.DocumentHighlight(
                c.range(o.span),
                types.DocumentHighlightKind.Write if o.definition else types.DocumentHighlightKind.Read,
            )
            for o in occs
            if o.span.file == c.a.path
        ]

    @server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
    async def prepare_rename(ls: FddServer, params: types.PrepareRenameParams):
        c = await context(ls, params.text_document.uri)
        try:
            sym, occ = check_rename(c.a.index, c.a.path, c.pos(params.position))
        except RenameRefused as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        return types.PrepareRenamePlaceholder(c.range(occ.span), sym.name)

    @server.feature(types.TEXT_DOCUMENT_RENAME, types.RenameOptions(prepare_provider=True))
    async def rename(ls: FddServer, params: types.RenameParams):
        c: Ctx = await context(ls, params.text_document.uri)
        try:
            edits = rename_edits(c.a.index, c.a.path, c.pos(params.position), params.new_name)
        except RenameRefused as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        return types.WorkspaceEdit(
            changes={
                path_to_uri(f): [types.TextEdit(c.range(s), params.new_name) for s in spans]
                for f, spans in edits.items()
            }
        )
