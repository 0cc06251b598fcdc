"""The custom requests `fdd/scene`, `fdd/frames` and `fdd/edit` (docs/lsp.md, "Custom requests");
the logic is in fdd_lsp.model and fdd_lsp.edits."""

from __future__ import annotations

import asyncio
import os
from typing import TYPE_CHECKING, Any

from pygls.exceptions import JsonRpcContentModified, JsonRpcInvalidParams

from fdd_lang.lexer import normalize
from fdd_lang.span import Span
from fdd_lsp import model
from fdd_lsp.edits import EditError, compute_edit
from fdd_lsp.positions import span_to_range
from fdd_lsp.scheduler import DocumentClosed

if TYPE_CHECKING:
    from fdd_lsp.analysis import Analysis
    from fdd_lsp.server import FddServer

SCENE, FRAMES, EDIT = "fdd/scene", "fdd/frames", "fdd/edit"


class JsonResult(dict):
    """A result that is JSON already (dicts, lists, str, numbers, None). pygls unstructures every
    response through cattrs, which walks a plain dict value by value (measured: ~1.9 s for a
    million numbers); this type is registered to pass through as it is, so `json.dumps` is all the
    serialisation it costs."""


def plain(x: Any) -> Any:
    """pygls hands custom requests' params over as nested namedtuples: back to dicts and lists."""
    if hasattr(x, "_asdict"):
        return {k: plain(v) for k, v in x._asdict().items()}
    if isinstance(x, list | tuple):
        return [plain(v) for v in x]
    return x


async def _analysis(ls: FddServer, p: dict) -> Analysis:
    """The analysis of the document's current version (waited for: the scheduler may still be
    compiling the editor's latest text)."""
    doc = p.get("textDocument") if isinstance(p, dict) else None
    uri = doc.get("uri") if isinstance(doc, dict) else None
    if not isinstance(uri, str):
        raise JsonRpcInvalidParams("params need textDocument.uri")
    try:
        a = await ls.scheduler.latest(uri)
    except DocumentClosed:
        raise JsonRpcInvalidParams(f"{uri} is not open") from None
    if a.scene is None:
        raise JsonRpcInvalidParams(f"{uri} has no scene (fix its syntax errors first)")
    return a


def _ranges(ls: FddServer, a: Analysis):
    lines = normalize(a.text).split("\n")
    codec = ls.workspace.position_codec

    def to_range(span: Span) -> dict | None:
        if span.file != a.path:
            return None
        r = span_to_range(lines, span, codec)
        return {"start": {"line": r.start.line, "character": r.start.character},
                "end": {"line": r.end.line, "character": r.end.character}}

    return to_range


def register(server: FddServer) -> None:
    server.protocol.fm.converter.register_unstructure_hook(JsonResult, lambda x: x)

    @server.feature(SCENE)
    async def scene(ls: FddServer, params: Any) -> dict:
        a = await _analysis(ls, plain(params))
        return JsonResult(model.scene_model(a.scene, a.result.diagnostics, a.version, _ranges(ls, a)))

    @server.feature(FRAMES)
    async def frames(ls: FddServer, params: Any) -> dict:
        p = plain(params)
        a = await _analysis(ls, p)
        return await asyncio.get_running_loop().run_in_executor(None, _frames, a, p)

    def _frames(a: Analysis, p: dict) -> dict:
        try:
            return JsonResult(model.frames(a.scene, a.version, p.get("start", 0.0), p.get("end", 0.0),
                                           p.get("count", 1), p.get("width", 640), p.get("height", 480),
                                           p.get("camera", {"kind": "active"}), p.get("options"),
                                           p.get("encoding", "json"), p.get("focus")))
        except model.ModelError as exc:
            raise JsonRpcInvalidParams(str(exc)) from None

    @server.feature(EDIT)
    async def edit(ls: FddServer, params: Any) -> dict:
        p = plain(params)
        a = await _analysis(ls, p)
        return await asyncio.get_running_loop().run_in_executor(None, _edit, ls, a, p)

    def _edit(ls: FddServer, a: Analysis, p: dict) -> dict:
        if "version" in p and p["version"] != a.version:
            raise JsonRpcContentModified(f"the document is at version {a.version}, the gesture was made on "
                                         f"version {p['version']}: nothing written")
        base = os.path.dirname(a.path) if not a.path.startswith("<") else os.getcwd()
        try:
            out = compute_edit(a.text, a.path, base, a.result, p)
        except EditError as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        lines = normalize(a.text).split("\n")
        r = span_to_range(lines, Span(a.path, out.edit.start, out.edit.end), ls.workspace.position_codec)
        uri = p["textDocument"]["uri"]
        te = {"range": {"start": {"line": r.start.line, "character": r.start.character},
                        "end": {"line": r.end.line, "character": r.end.character}},
              "newText": out.edit.new_text}
        return JsonResult({"edit": {"changes": {uri: [te]}}, "version": a.version})
