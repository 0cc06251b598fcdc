"""Hover: timeline previews (docs/lsp.md, "Hover"). The content is computed in a worker thread,
the pictures come from the image cache (fdd_lsp.hovercache) within a time budget."""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_engine.time import scene_duration
from fdd_lang.lexer import normalize
from fdd_lang.span import Span
from fdd_lsp.hovercache import ImageCache, Prewarmer, Stale
from fdd_lsp.hovertext import HoverContent, PictureSizes, hover_content
from fdd_lsp.positions import from_client_position, span_to_range

if TYPE_CHECKING:
    from fdd_lsp.analysis import Analysis
    from fdd_lsp.server import FddServer

#: How long a hover waits for pictures that are not cached yet (the rest comes with the next hover).
WAIT_S = 0.25


def _content(a: Analysis, lines: list[str], pos, sizes: PictureSizes) -> HoverContent | None:
    return hover_content(a.scene, a.path, lines, pos, scene_duration(a.scene), sizes)


def markdown(content: HoverContent, uris: list[str | None], errors: tuple[str, ...] = ()) -> str:
    """The hover's Markdown: the text, then the pictures that are ready, a note for those still
    rendering (`uris` None) and the reasons of those that failed (`errors`)."""
    parts = [content.markdown]
    pairs = zip(content.pictures, uris, strict=True)
    shown = [(p.key[0], f"![{p.alt}]({u})") for p, u in pairs if u is not None]
    scenes = [img for kind, img in shown if kind == "scene"]  # the views at ta and tb side by side
    if scenes:
        parts.append(" ".join(scenes))
    parts.extend(img for kind, img in shown if kind != "scene")
    missing = sum(u is None for u in uris) - len(errors)
    if missing > 0:
        parts.append(f"_{missing} preview{'s' if missing > 1 else ''} still rendering: hover again_")
    parts.extend(f"_preview unavailable: {e}_" for e in errors)
    if content.caption and shown:
        parts.append(f"_{content.caption}_")
    return "\n\n".join(parts)


def register(server: FddServer) -> None:
    cache = ImageCache()
    warm = Prewarmer(cache)
    store = server.documents

    def closed(uri: str) -> None:
        warm.forget(uri)
        cache.forget(uri)

    store.on_update.append(lambda uri, a: warm.changed(uri, a.version, a))  # pre-warm after every change
    store.on_close.append(closed)
    server.hover_images = cache  # type: ignore[attr-defined]  # read by tests and the benchmark

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    async def hover(ls: FddServer, params: types.HoverParams) -> types.Hover | None:
        uri = params.text_document.uri
        a = await ls.scheduler.latest(uri)  # the version the client sees, not an older analysis
        if a.scene is None:
            return None
        loop = asyncio.get_running_loop()
        lines = normalize(a.text).split("\n")
        codec = ls.workspace.position_codec
        pos = from_client_position(lines, params.position, codec)
        cfg = ls.settings
        sizes = PictureSizes(cfg.hover_timeline_size, cfg.hover_path_size)
        content = await loop.run_in_executor(None, _content, a, lines, pos, sizes)
        if content is None:
            return None
        futures = [cache.request(uri, a.version, p) for p in content.pictures]
        pending = [asyncio.wrap_future(f) for f in futures if not f.done()]
        if pending:
            await asyncio.wait(pending, timeout=WAIT_S)
        done = [f for f in futures if f.done() and not f.cancelled()]
        uris = [f.result() if f in done and f.exception() is None else None for f in futures]
        errors = tuple(str(f.exception()) for f in done
                       if f.exception() is not None and not isinstance(f.exception(), Stale))
        if content.pictures:
            warm.remember_hover(uri, lambda b, pos=pos, sizes=sizes: _pictures(b, pos, sizes))
        rng = None
        if content.span is not None:
            rng = span_to_range(lines, Span(a.path, *content.span), codec)
        value = markdown(content, uris, errors)
        return types.Hover(types.MarkupContent(types.MarkupKind.Markdown, value), rng)


def _pictures(a: Analysis, pos, sizes: PictureSizes) -> tuple:
    """The pictures of a hover at `pos` in another version of the document (for pre-warming)."""
    if a.scene is None:
        return ()
    c = _content(a, normalize(a.text).split("\n"), pos, sizes)
    return c.pictures if c is not None else ()
