"""Code actions: did-you-mean for unknown names, add a missing light, convert a classic `NEW` line
to the extended syntax and back (when the classic syntax can say it and nothing changes meaning),
and move an overlapping state to start where the state it overlaps ends.

`actions(analysis, first_line, last_line)` is the plain function: it returns (title, kind,
diagnostic or None, edits) with edits as (span, new text) in the document.
"""

from __future__ import annotations

import difflib
from dataclasses import replace
from typing import TYPE_CHECKING, NamedTuple

from lsprotocol import types

from fdd_lang import ir
from fdd_lang.diagnostics import Diagnostic
from fdd_lang.lexer import DOTDOT, NUMBER, PUNCT, WORD
from fdd_lang.span import Pos, Span
from fdd_lang.unparse import UnparseError, num, scene_to_text
from fdd_lsp import vocabulary as V
from fdd_lsp.analysis import Analysis
from fdd_lsp.common import Ctx, context
from fdd_lsp.diagnostics import to_lsp

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


class Action(NamedTuple):
    title: str
    kind: str
    diagnostic: Diagnostic | None
    edits: list[tuple[Span, str]]
    preferred: bool = False


def _text(a: Analysis, span: Span) -> str:
    if span.start.line != span.end.line:
        return ""
    return a.lines[span.start.line][span.start.character : span.end.character]


def _candidates(a: Analysis, d: Diagnostic) -> list[str]:
    idx = a.index
    scene = a.scene
    if d.code == "E210":
        objs = [o for o in scene.objects] if scene is not None else []
        is_cut = scene is not None and any(c.camera.span == d.span for c in scene.cuts)
        return sorted({o.name for o in objs if not is_cut or o.kind == "camera"})
    if d.code == "E206":
        return sorted(idx.names("constant")) + list(V.BUILTIN_CONSTANTS) + list(V.FUNCTION_NAMES)
    if d.code == "E202":
        return sorted(idx.names("displacement")) + [e.word for e in V.entries("displacement")] + [
            e.word for e in V.entries("classic-displacement")
        ]
    if d.code == "E203":
        return list(V.TEXTURES)
    if d.code == "E201":
        return [e.word for e in V.entries("generator")]
    return []


def _distance(a: str, b: str) -> int:
    """Levenshtein distance (short names: a few hundred cells)."""
    if abs(len(a) - len(b)) > 3:
        return 99
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


def _quote(word: str, quoted: bool) -> str:
    return f'"{word}"' if quoted else word


def did_you_mean(a: Analysis, d: Diagnostic) -> list[Action]:
    word = _text(a, d.span)
    quoted = word.startswith('"') and word.endswith('"') and len(word) >= 2
    bare = word[1:-1] if quoted else word
    if not bare:
        return []
    cands = [c for c in _candidates(a, d) if c != bare]
    lower = {c.lower(): c for c in cands}
    picks = [lower[bare.lower()]] if bare.lower() in lower else []
    near = sorted((n, c) for c in cands if (n := _distance(bare, c)) <= max(1, len(bare) // 3))
    picks += [c for _, c in near if c not in picks]
    picks += [c for c in difflib.get_close_matches(bare, cands, n=3, cutoff=0.6) if c not in picks]
    return [
        Action(f"Did you mean '{p}'?", types.CodeActionKind.QuickFix, d, [(d.span, _quote(p, quoted))], not i)
        for i, p in enumerate(picks[:3])
    ]


def add_light(a: Analysis, d: Diagnostic) -> list[Action]:
    names = a.index.names()
    name = "lamp"
    n = 1
    while name in names:
        n += 1
        name = f"lamp_{n}"
    last = len(a.lines) - 1
    end = Pos(last, len(a.lines[last]))
    lead = "" if a.lines[last] == "" else "\n"
    return [Action("Add a light", types.CodeActionKind.QuickFix, d,
                   [(Span(a.path, end, end), f"{lead}light {name} at (0, -5, 5)\n")], True)]


def _classic_free(o: ir.Object) -> ir.Object:
    """An auto-named classic object as a named extended one (same name, same meaning)."""
    track = tuple(
        replace(st, displacements=tuple(replace(x, generator="") for x in st.displacements)) for st in o.track
    )
    return replace(o, auto_named=False, generator=None, track=track)


def to_extended(a: Analysis, o: ir.Object) -> Action | None:
    try:
        text = scene_to_text(ir.Scene(objects=(_classic_free(o),))).rstrip("\n")
    except UnparseError:
        return None
    return Action(f"Convert '{o.name}' to the extended syntax", types.CodeActionKind.RefactorRewrite, None,
                  [(o.span, text)])


def to_classic(a: Analysis, o: ir.Object) -> Action | None:
    """Only when nothing refers to the object (its name goes) and no classic object of its kind comes
    after it (their automatic numbers would shift)."""
    scene = a.scene
    gen = V.generator_of_kind(o.kind)
    if scene is None or gen is None or o.parent is not None or o.surface:
        return None
    occs = a.index.of(("object", o.name, 0))
    if any(not x.definition for x in occs) or sum(1 for x in scene.objects if x.name == o.name) > 1:
        return None
    after = scene.objects[scene.objects.index(o) + 1 :]
    if any(x.auto_named and x.kind == o.kind for x in after):
        return None
    track = []
    for st in o.track:
        dis = []
        for x in st.displacements:
            g = V.classic_displacement_of(x.kind)
            if g is None:
                return None
            dis.append(replace(x, generator=g))
        track.append(replace(st, displacements=tuple(dis)))
    c = replace(o, auto_named=True, generator=gen, track=tuple(track))
    try:
        text = scene_to_text(ir.Scene(objects=(c,))).rstrip("\n")
    except UnparseError:
        return None
    return Action(f"Convert '{o.name}' to a classic NEW line", types.CodeActionKind.RefactorRewrite, None,
                  [(o.span, text)])


def _overlaps(states: list[tuple[float, float]]) -> bool:
    """The checker's rule (fdd_lang.checks, E302) over (ta, tb) pairs."""
    v = sorted(states)
    if len(v) < 2:
        return False
    h_ta, h_tb = v[0]
    for ta, tb in v[1:]:
        if ta < h_tb or (ta == h_tb and (ta == tb or h_ta == h_tb)):
            return True
        if tb > h_tb:
            h_ta, h_tb = ta, tb
    return False


def _time_tokens(a: Analysis, st) -> tuple[Span, bool] | None:
    """The span of a state's times in the text (`0 .. 2` or classic `0 2`) when they are plain numbers."""
    li, col = st.span.start.line, st.span.start.character
    toks = [t for t in a.scans[li].tokens if t.col >= col]
    if len(toks) >= 3 and toks[0].kind is WORD and toks[0].text == "at" and toks[1].kind is NUMBER:
        if toks[2].kind is DOTDOT and len(toks) >= 4 and toks[3].kind is NUMBER:
            return Span(a.path, Pos(li, toks[1].col), Pos(li, toks[3].end)), False
        if toks[2].kind is PUNCT and toks[2].text == ":":
            return Span(a.path, Pos(li, toks[1].col), Pos(li, toks[1].end)), False
    if len(toks) >= 3 and toks[0].text == "(" and toks[1].kind is NUMBER and toks[2].kind is NUMBER:
        return Span(a.path, Pos(li, toks[1].col), Pos(li, toks[2].end)), True
    return None


def move_overlapping(a: Analysis, d: Diagnostic) -> list[Action]:
    scene = a.scene
    if scene is None:
        return []
    for o in scene.objects:
        for track in (o.track, o.surface):
            for i, st in enumerate(track):
                if st.span != d.span:
                    continue
                others = [(s.ta, s.tb) for j, s in enumerate(track) if j != i]
                earlier = [s for j, s in enumerate(track) if j != i and (s.ta, s.tb, j) < (st.ta, st.tb, i)]
                if not earlier:
                    return []
                h = max(earlier, key=lambda s: s.tb)
                ta = h.tb
                if h.ta == h.tb or st.ta == st.tb:
                    ta += 1.0 / (scene.settings.fps or 25.0)  # instants may not touch: one frame later
                tb = ta + (st.tb - st.ta)
                if _overlaps(others + [(ta, tb)]):
                    return []
                where = _time_tokens(a, st)
                if where is None:
                    return []
                span, classic = where
                if classic:
                    text = f"{num(ta)} {num(tb)}"
                else:
                    text = num(ta) if ta == tb else f"{num(ta)} .. {num(tb)}"
                return [Action(f"Move the state to start at {num(ta)}", types.CodeActionKind.QuickFix, d,
                               [(span, text)], True)]
    return []


def actions(a: Analysis, first: int, last: int) -> list[Action]:
    out: list[Action] = []
    for d in a.result.diagnostics:
        if d.span.file != a.path or d.span.end.line < first or d.span.start.line > last:
            continue
        if d.code in ("E201", "E202", "E203", "E206", "E210"):
            out.extend(did_you_mean(a, d))
        elif d.code == "W501":
            out.extend(add_light(a, d))
        elif d.code == "E302":
            out.extend(move_overlapping(a, d))
    scene = a.scene
    if scene is not None:
        for o in scene.objects:
            if o.span.file != a.path or o.span.end.line < first or o.span.start.line > last:
                continue
            act = to_extended(a, o) if o.auto_named else to_classic(a, o)
            if act is not None:
                out.append(act)
    return out


def _lsp(c: Ctx, act: Action, diags: dict) -> types.CodeAction:
    edit = types.WorkspaceEdit(changes={c.a.uri: [types.TextEdit(c.range(s), t) for s, t in act.edits]})
    d = diags.get(id(act.diagnostic)) if act.diagnostic is not None else None
    return types.CodeAction(act.title, kind=act.kind, diagnostics=[d] if d is not None else None, edit=edit,
                            is_preferred=act.preferred or None)


def register(server: FddServer) -> None:
    @server.feature(
        types.TEXT_DOCUMENT_CODE_ACTION,
        types.CodeActionOptions(
            code_action_kinds=[types.CodeActionKind.QuickFix, types.CodeActionKind.RefactorRewrite]
        ),
    )
    async def code_action(ls: FddServer, params: types.CodeActionParams):
        c = await context(ls, params.text_document.uri)
        found = actions(c.a, params.range.start.line, params.range.end.line)
        wanted = params.context.only
        if wanted:
            found = [x for x in found if any(x.kind == w or x.kind.startswith(w + ".") for w in wanted)]
        lsp_diags = to_lsp(c.a, c.codec, ls.documents.open_texts)
        here = [d for d in c.a.result.diagnostics if d.span.file == c.a.path]
        by_id = {id(d): ld for d, ld in zip(here, lsp_diags, strict=False)}
        return [_lsp(c, x, by_id) for x in found]
