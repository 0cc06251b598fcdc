"""The document's shape: symbols (the CS tree), workspace symbols, folding ranges, selection ranges
and document links (`include "…"`, `picture "…"`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lang import ir
from fdd_lang.lexer import COMMENT, PUNCT, LineScan
from fdd_lang.span import Pos, Span
from fdd_lang.statements import split
from fdd_lsp.analysis import Analysis
from fdd_lsp.common import Ctx, context

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer

_KINDS = {
    "key": types.SymbolKind.Key,
    "camera": types.SymbolKind.Event,
    "light": types.SymbolKind.Constant,
    "hermite": types.SymbolKind.Function,
    "bspline": types.SymbolKind.Function,
    "parabola": types.SymbolKind.Function,
}


def _when(ta: float, tb: float) -> str:
    return f"at {ta:g}" if ta == tb else f"at {ta:g} .. {tb:g}"


def _param_tracks(c: Ctx, tracks: tuple[ir.ParamTrack, ...]) -> list[types.DocumentSymbol]:
    """A symbol per parameter track (`radius { … }`), its states as its children."""
    out = []
    for tr in tracks:
        if tr.span.file != c.a.path:
            continue
        states = [
            types.DocumentSymbol(_when(st.ta, st.tb), types.SymbolKind.Event, c.range(st.span),
                                 c.range(st.span), detail=tr.param)
            for st in tr.states if st.span.file == c.a.path
        ]
        n = len(tr.states)
        sel = c.range(tr.name_span) if tr.name_span.file == c.a.path else c.range(tr.span)
        out.append(types.DocumentSymbol(tr.param, types.SymbolKind.Property, c.range(tr.span), sel,
                                        detail=f"parameter track, {n} state{'s' if n != 1 else ''}",
                                        children=states))
    return out


def document_symbols(c: Ctx) -> list[types.DocumentSymbol]:
    """Objects as the CS tree (children by `in`), each with its states and parameter tracks; then
    constants, displacements, cuts and the scene settings (with their parameter tracks)."""
    a = c.a
    scene = a.scene
    out: list[types.DocumentSymbol] = []
    if scene is None:
        return out
    here = [o for o in scene.objects if o.span.file == a.path]
    names = {o.name for o in here}
    children: dict[str, list[ir.Object]] = {}
    roots: list[ir.Object] = []
    seen: set[str] = set()
    for o in here:
        parent = o.parent.name if o.parent is not None else None
        if parent is not None and parent in names and parent != o.name and o.name not in seen:
            children.setdefault(parent, []).append(o)
        else:
            roots.append(o)
        seen.add(o.name)
    idx = a.index

    def symbol(o: ir.Object, depth: int) -> types.DocumentSymbol:
        kids = [symbol(k, depth + 1) for k in children.get(o.name, ()) if depth < 64]
        for what, states in (("track", o.track), ("surface", o.surface)):
            for st in states:
                if st.span.file == a.path:
                    kids.append(
                        types.DocumentSymbol(
                            _when(st.ta, st.tb), types.SymbolKind.Event, c.range(st.span),
                            c.range(st.span), detail=what,
                        )
                    )
        kids.extend(_param_tracks(c, o.param_tracks))
        sym = idx.symbols.get(("object", o.name, 0))
        detail = sym.detail if sym is not None else o.kind
        rng = c.range(o.span)
        sel = c.range(o.name_span) if o.name_span.file == a.path else rng
        return types.DocumentSymbol(
            o.name, _KINDS.get(o.kind, types.SymbolKind.Object), rng, sel, detail=detail, children=kids
        )

    out.extend(symbol(o, 0) for o in roots)
    for s in idx.symbols.values():
        if s.category != "object" and s.definition.file == a.path:
            kind = types.SymbolKind.Constant if s.category == "constant" else types.SymbolKind.Function
            out.append(types.DocumentSymbol(s.name, kind, c.range(s.span), c.range(s.definition), s.detail))
    for cut in scene.cuts:
        if cut.span.file == a.path:
            r = c.range(cut.span)
            name = f"cut {cut.time:g} {cut.camera.name}"
            out.append(types.DocumentSymbol(name, types.SymbolKind.Event, r, r))
    st = scene.settings.span
    if st.file == a.path:
        r = c.range(st)
        out.append(types.DocumentSymbol("scene", types.SymbolKind.Namespace, r, r, detail="settings",
                                        children=_param_tracks(c, scene.settings.param_tracks) or None))
    out.sort(key=lambda d: (d.range.start.line, d.range.start.character))
    return out


def workspace_symbols(ctxs: list[Ctx], query: str) -> list[types.WorkspaceSymbol]:
    q = query.lower()
    out: list[types.WorkspaceSymbol] = []
    seen: set[tuple[str, Span]] = set()
    for c in ctxs:
        for s in c.a.index.symbols.values():
            if not s.definition.file or (q and q not in s.name.lower()):
                continue
            k = (s.name, s.definition)
            if k in seen:
                continue
            seen.add(k)
            kind = (
                types.SymbolKind.Object
                if s.category == "object"
                else types.SymbolKind.Constant if s.category == "constant" else types.SymbolKind.Function
            )
            out.append(
                types.WorkspaceSymbol(
                    name=s.name, kind=kind, location=c.location(s.definition), container_name=s.detail
                )
            )
    return out


def _pairs(scans: list[LineScan]) -> list[tuple[int, int, int, int]]:
    """Matching brackets as (line, col, end_line, end_col) of the opener and the closer."""
    out = []
    stack: list[tuple[str, int, int]] = []
    close = {")": "(", "}": "{"}
    for li, s in enumerate(scans):
        for t in s.tokens:
            if t.kind is not PUNCT:
                continue
            if t.text in "({":
                stack.append((t.text, li, t.col))
            elif t.text in close:
                while stack and stack[-1][0] != close[t.text]:
                    stack.pop()
                if stack:
                    _, l0, c0 = stack.pop()
                    out.append((l0, c0, li, t.end))
    return out


def folding_ranges(a: Analysis) -> list[types.FoldingRange]:
    scans = a.scans
    out = [
        types.FoldingRange(l0, l1 - 1 if scans[l1].tokens[0].col == c1 - 1 else l1)
        for l0, _c0, l1, c1 in _pairs(scans)
        if l1 > l0
    ]
    out = [f for f in out if f.end_line > f.start_line]
    start = None
    for li, s in enumerate(scans):
        if s.in_comment_after and start is None:
            start = li
        elif not s.in_comment_after and start is not None:
            out.append(types.FoldingRange(start, li, kind=types.FoldingRangeKind.Comment))
            start = None
    # runs of line comments
    run = None
    for li, s in enumerate(scans + [LineScan((), False, -1)]):
        is_comment = len(s.tokens) == 1 and s.tokens[0].kind is COMMENT and s.tokens[0].text.startswith("#")
        if is_comment and run is None:
            run = li
        elif not is_comment and run is not None:
            if li - 1 > run:
                out.append(types.FoldingRange(run, li - 1, kind=types.FoldingRangeKind.Comment))
            run = None
    return sorted(out, key=lambda f: (f.start_line, f.end_line))


def selection_chain(a: Analysis, pos: Pos) -> list[tuple[Pos, Pos]]:
    """Ranges around `pos`, innermost first: the token, each bracket pair, the statement, the file."""
    scans = a.scans
    out: list[tuple[Pos, Pos]] = []
    line = scans[pos.line] if 0 <= pos.line < len(scans) else None
    if line is not None:
        for t in line.tokens:
            if t.col <= pos.character <= t.end and t.kind is not PUNCT:
                out.append((Pos(pos.line, t.col), Pos(pos.line, t.end)))
                break
    pairs = [
        (Pos(l0, c0), Pos(l1, c1)) for l0, c0, l1, c1 in _pairs(scans) if Pos(l0, c0) <= pos <= Pos(l1, c1)
    ]
    pairs.sort(key=lambda p: (p[0], (-p[1].line, -p[1].character)), reverse=True)
    out.extend(pairs)
    for st in split(scans).statements:
        if st.junk:
            continue
        if st.fast:
            s0, s1 = Pos(st.line, 0), Pos(st.line, len(a.lines[st.line]))
        else:
            s0 = Pos(st.line, scans[st.line].tokens[st.index].col)
            s1 = Pos(st.end_line, scans[st.end_line].tokens[st.end_index].end)
        if s0 <= pos <= s1:
            out.append((s0, s1))
            break
    last = len(a.lines) - 1
    out.append((Pos(0, 0), Pos(last, len(a.lines[last]))))
    dedup: list[tuple[Pos, Pos]] = []
    for r in out:  # each range must contain the previous one
        if not dedup or (r[0] <= dedup[-1][0] and dedup[-1][1] <= r[1] and r != dedup[-1]):
            dedup.append(r)
    return dedup


def register(server: FddServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    async def doc_symbols(ls: FddServer, params: types.DocumentSymbolParams):
        return document_symbols(await context(ls, params.text_document.uri))

    @server.feature(types.WORKSPACE_SYMBOL)
    async def ws_symbols(ls: FddServer, params: types.WorkspaceSymbolParams):
        ctxs = [await context(ls, uri) for uri in list(ls.workspace.text_documents)]
        return workspace_symbols(ctxs, params.query)

    @server.feature(types.TEXT_DOCUMENT_FOLDING_RANGE)
    async def folding(ls: FddServer, params: types.FoldingRangeParams):
        return folding_ranges((await context(ls, params.text_document.uri)).a)

    @server.feature(types.TEXT_DOCUMENT_SELECTION_RANGE)
    async def selection(ls: FddServer, params: types.SelectionRangeParams):
        c = await context(ls, params.text_document.uri)
        result = []
        for p in params.positions:
            chain = selection_chain(c.a, c.pos(p))
            node = None
            for s0, s1 in reversed(chain):
                node = types.SelectionRange(c.range(Span(c.a.path, s0, s1)), parent=node)
            result.append(node)
        return result

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_LINK)
    async def links(ls: FddServer, params: types.DocumentLinkParams):
        c = await context(ls, params.text_document.uri)
        td = ls.client_capabilities.text_document
        tips = td is not None and td.document_link is not None and bool(td.document_link.tooltip_support)
        return [
            types.DocumentLink(
                c.range(lk.span),
                target=Path(lk.target).as_uri(),
                tooltip=f"{lk.what}: {lk.target}" if tips else None,
            )
            for lk in c.a.index.links
            if lk.span.file == c.a.path
        ]
