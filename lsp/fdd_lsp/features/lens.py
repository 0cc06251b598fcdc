"""Code lenses on every object of the document: "Preview", "Render frame at ta", "Cross-check with
Mitsuba". The VS Code extension implements the commands (`fdd.preview`, `fdd.renderFrame`,
`fdd.crosscheck`); each gets `[uri, object name, time]`, the time being the start of the object's
first state (0 without one)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lsp.common import Ctx, context

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer

COMMANDS = ("fdd.preview", "fdd.renderFrame", "fdd.crosscheck")


def _num(t: float) -> str:
    return f"{t:g}"


def lenses(c: Ctx) -> list[types.CodeLens]:
    scene = c.a.scene
    if scene is None:
        return []
    out = []
    for o in scene.objects:
        if o.span.file != c.a.path:
            continue
        t = o.track[0].ta if o.track else 0.0
        r = c.range(o.span)
        r = types.Range(r.start, r.start)
        args = [c.a.uri, o.name, t]
        for title, command in (
            ("Preview", "fdd.preview"),
            (f"Render frame at {_num(t)}", "fdd.renderFrame"),
            ("Cross-check with Mitsuba", "fdd.crosscheck"),
        ):
            out.append(types.CodeLens(r, types.Command(title, command, arguments=args)))
    return out


def register(server: FddServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_CODE_LENS, types.CodeLensOptions(resolve_provider=False))
    async def code_lens(ls: FddServer, params: types.CodeLensParams):
        return lenses(await context(ls, params.text_document.uri))
