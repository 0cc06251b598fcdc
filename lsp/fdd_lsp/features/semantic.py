"""Semantic tokens (full and delta): the lexer's tokens, classified with the name index.

Keywords, numbers, strings, comments, generators (`FDDObj.ReadSphere`) are lexical; a name is an
object (`variable`, `declaration` where defined), a constant (`variable readonly`), a displacement
or function (`function`), a texture or interpolation (`enumMember`), a parameter keyword such as
`radius` or a parameter track's name (`up {`, `tube {`) (`property`). Columns and lengths are in
the negotiated encoding. A delta is one edit: the common prefix and suffix of the previous and
the new data.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from lsprotocol import types
from pygls.workspace.position_codec import PositionCodec

from fdd_lang.lexer import BAD, COMMENT, DOTDOT, DOTTED, NUMBER, PUNCT, STRING, USTRING, WORD
from fdd_lang.span import Pos
from fdd_lsp import vocabulary as V
from fdd_lsp.analysis import Analysis

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer

TOKEN_TYPES = ["keyword", "number", "string", "comment", "variable", "function", "type", "enumMember",
               "property", "operator"]
TOKEN_MODIFIERS = ["declaration", "readonly", "defaultLibrary"]
LEGEND = types.SemanticTokensLegend(TOKEN_TYPES, TOKEN_MODIFIERS)
_T = {t: i for i, t in enumerate(TOKEN_TYPES)}
_DECL, _RO, _LIB = 1, 2, 4
_PROPERTIES = frozenset({"radius", "height", "size", "intensity", "distance", "magnification", "color",
                         "duration", "fps", "frames", "spp", "ambient", "cyclic", "shading", "title",
                         "diffuse", "specular", "emission", "exponent", "scale", "degree", "times",
                         "tangent"})
_INTERP = re.compile(r"C[0-9]+\Z")
_DIS = frozenset(e.word for e in V.entries("displacement"))
_GENERATORS = frozenset(e.word for e in V.entries("generator") + V.entries("classic-displacement"))


def classify(a: Analysis) -> list[tuple[int, int, int, int, int]]:
    """(line, col, end, type, modifiers) for every token, in order (code-point columns)."""
    idx = a.index
    out = []
    tracks = {}  # (line, col) of each parameter track's name (`up {`, `tube {`): a property
    if a.scene is not None:
        every = [tr for o in a.scene.objects for tr in o.param_tracks] + list(a.scene.settings.param_tracks)
        tracks = {(tr.name_span.start.line, tr.name_span.start.character) for tr in every
                  if tr.name_span.file == a.path}
    for li, scan in enumerate(a.scans):
        for t in scan.tokens:
            k = t.kind
            typ = mods = None
            if k is COMMENT:
                typ = "comment"
            elif k is NUMBER:
                typ = "number"
            elif k is STRING:
                typ = "type" if t.text[1:-1] in _GENERATORS else "string"
            elif k is USTRING:
                typ = "string"
            elif k is DOTTED:
                typ = "type"
            elif k is PUNCT or k is DOTDOT:
                if t.text in "+-*/^=":
                    typ = "operator"
            elif k is WORD:
                occ = idx.at(a.path, Pos(li, t.col))
                if occ is not None and occ.span.start == Pos(li, t.col):
                    cat = occ.key[0]
                    typ = "function" if cat == "displacement" else "variable"
                    mods = (_DECL if occ.definition else 0) | (_RO if cat == "constant" else 0)
                elif (li, t.col) in tracks:
                    typ = "property"
                elif _INTERP.match(t.text) or t.text in V.TEXTURES:
                    typ = "enumMember"
                elif t.text in _PROPERTIES:
                    typ = "property"
                elif t.text in V.KEYWORDS:
                    typ = "keyword"
                elif t.text in _DIS or t.text in V.FUNCTION_NAMES:
                    typ, mods = "function", _LIB
                elif t.text in V.BUILTIN_CONSTANTS:
                    typ, mods = "variable", _RO | _LIB
            elif k is BAD:
                continue
            if typ is not None:
                out.append((li, t.col, t.end, _T[typ], mods or 0))
    return out


def encode(a: Analysis, codec: PositionCodec) -> list[int]:
    """The LSP integer encoding: deltas of line and start, length, type, modifiers."""
    data: list[int] = []
    pl = pc = 0
    lines = a.lines
    for li, c0, c1, typ, mods in classify(a):
        text = lines[li]
        start = codec.client_num_units(text[:c0]) if not text.isascii() else c0
        length = codec.client_num_units(text[c0:c1]) if not text.isascii() else c1 - c0
        dl = li - pl
        data += [dl, start - pc if dl == 0 else start, length, typ, mods]
        pl, pc = li, start
    return data


def delta(old: list[int], new: list[int]) -> types.SemanticTokensEdit | None:
    """One edit turning `old` into `new` (None when equal); aligned to whole tokens."""
    if old == new:
        return None
    n = min(len(old), len(new))
    p = 0
    while p < n and old[p] == new[p]:
        p += 1
    p -= p % 5
    s = 0
    while s < n - p and old[len(old) - 1 - s] == new[len(new) - 1 - s]:
        s += 1
    s -= s % 5
    return types.SemanticTokensEdit(p, len(old) - p - s, new[p : len(new) - s])


def register(server: FddServer) -> None:
    last: dict[str, tuple[str, list[int]]] = {}
    serial = [0]

    def result(uri: str, data: list[int]) -> str:
        serial[0] += 1
        rid = str(serial[0])
        last[uri] = (rid, data)
        return rid

    @server.feature(
        types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL,
        types.SemanticTokensRegistrationOptions(
            legend=LEGEND, full=types.SemanticTokensFullDelta(delta=True)
        ),
    )
    async def full(ls: FddServer, params: types.SemanticTokensParams):
        a = await ls.scheduler.latest(params.text_document.uri)
        data = encode(a, ls.workspace.position_codec)
        return types.SemanticTokens(data, result_id=result(a.uri, data))

    @server.feature(types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL_DELTA)
    async def full_delta(ls: FddServer, params: types.SemanticTokensDeltaParams):
        a = await ls.scheduler.latest(params.text_document.uri)
        data = encode(a, ls.workspace.position_codec)
        prev = last.get(a.uri)
        rid = result(a.uri, data)
        if prev is None or prev[0] != params.previous_result_id:
            return types.SemanticTokens(data, result_id=rid)
        e = delta(prev[1], data)
        return types.SemanticTokensDelta(edits=[e] if e is not None else [], result_id=rid)
