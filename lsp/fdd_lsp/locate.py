"""What the cursor is on, for the hover: an object, one of its states, a displacement, a texture,
a number of a classic positional list, or a cut.

The IR's spans say which object, state or cut contains the cursor; the tokens of the lines under
it (the lexer's, with the block-comment state carried from the statement's first line) say which
word or number. Nothing here depends on the server.
"""

from __future__ import annotations

from dataclasses import dataclass

from fdd_lang import ir
from fdd_lang.keywords import STATEMENT_WORDS
from fdd_lang.lexer import COMMENT, DOTTED, NUMBER, PUNCT, STRING, WORD, LineTok, scan_line
from fdd_lang.span import Pos, Span
from fdd_lsp import vocabulary as V

OBJECT_WORDS = frozenset({"sphere", "cylinder", "plane", "light", "camera", "key", "curve", "chain"})


@dataclass(frozen=True)
class Tok:
    line: int
    tok: LineTok

    @property
    def span(self) -> tuple[Pos, Pos]:
        return Pos(self.line, self.tok.col), Pos(self.line, self.tok.end)


@dataclass(frozen=True)
class ObjectHit:
    obj: ir.Object
    word: Tok | None  # the name, kind word or generator under the cursor (None: a reference elsewhere)


@dataclass(frozen=True)
class StateHit:
    obj: ir.Object
    track: str  # "at" | "surface" | "param:K" (the object's K-th parameter track)
    index: int
    state: ir.ATState | ir.SurfaceState | ir.ParamState


@dataclass(frozen=True)
class ParamTrackHit:
    """The name of a parameter track (`radius {`, `ambient {`): the track as a whole."""

    obj: ir.Object | None  # None: a scene setting's track
    index: int  # in obj.param_tracks, or in the scene settings' param_tracks
    track: ir.ParamTrack
    state: int | None = None  # a scene track's state under the cursor (an object's is a StateHit)


@dataclass(frozen=True)
class DisplacementHit:
    entry: V.Entry
    word: Tok
    displacement: ir.Displacement | None  # the IR entry when the cursor is in a state


@dataclass(frozen=True)
class StackHit:
    """`d NAME`: a named displacement stack (`displacement NAME = …`), inlined in the state."""

    name: str
    word: Tok
    displacements: tuple[ir.Displacement, ...]


@dataclass(frozen=True)
class TextureHit:
    entry: V.Entry
    word: Tok
    scale: float


@dataclass(frozen=True)
class NumberHit:
    role: str  # e.g. "radius", "ta", "p.y", "ax of FDDDis.NewSalto"
    where: str  # e.g. "parameter 1 of FDDObj.ReadSphere", "state 2 of sphere_1"
    word: Tok


@dataclass(frozen=True)
class CutHit:
    cut: ir.Cut
    index: int


Hit = ObjectHit | StateHit | ParamTrackHit | DisplacementHit | StackHit | TextureHit | NumberHit | CutHit


def _in(span: Span, file: str, pos: Pos) -> bool:
    return span.file == file and span.start <= pos < span.end


def _on(span: Span, file: str, pos: Pos) -> bool:
    """Like `_in` but the end position counts too (a cursor just after a word is on it)."""
    return span.file == file and span.start <= pos <= span.end


def tokens(lines: list[str], first: int, last: int) -> list[Tok]:
    """Significant tokens of lines [first, last]; `first` must start outside a block comment (a
    statement's first line does)."""
    out: list[Tok] = []
    in_comment = False
    for li in range(first, min(last, len(lines) - 1) + 1):
        scan = scan_line(lines[li], in_comment)
        in_comment = scan.in_comment_after
        out.extend(Tok(li, t) for t in scan.tokens if t.kind is not COMMENT)
    return out


def _at_cursor(toks: list[Tok], pos: Pos) -> int | None:
    best = None
    for i, t in enumerate(toks):
        if t.line == pos.line and t.tok.col <= pos.character <= t.tok.end:
            best = i
            if pos.character < t.tok.end:
                return i
    return best


def locate(scene: ir.Scene, file: str, lines: list[str], pos: Pos) -> Hit | None:
    for k, c in enumerate(scene.cuts):
        if _in(c.span, file, pos):
            if _on(c.camera.span, file, pos):
                cam = scene.object(c.camera.name)
                return ObjectHit(cam, None) if cam is not None else CutHit(c, k)
            return CutHit(c, k)
    obj = next((o for o in scene.objects if _in(o.span, file, pos)), None)
    if obj is None:
        for k, tr in enumerate(scene.settings.param_tracks):
            if _on(tr.name_span, file, pos):
                return ParamTrackHit(None, k, tr)
            for j, pst in enumerate(tr.states):
                if _in(pst.span, file, pos):
                    return ParamTrackHit(None, k, tr, j)
        return _outside_objects(lines, pos)
    for k, tr in enumerate(obj.param_tracks):
        if _on(tr.name_span, file, pos):
            return ParamTrackHit(obj, k, tr)
    toks = tokens(lines, obj.span.start.line, pos.line)
    i = _at_cursor(toks, pos)
    tok = toks[i] if i is not None else None
    if tok is not None:
        hit = _word_hit(scene, obj, toks, i, pos)
        if hit is not None:
            return hit
    for track, states in (("at", obj.track), ("surface", obj.surface)):
        for j, st in enumerate(states):
            if _in(st.span, file, pos) and not _is_shorthand(st, lines):
                return StateHit(obj, track, j, st)
    for k, tr in enumerate(obj.param_tracks):
        for j, pst in enumerate(tr.states):
            if _in(pst.span, file, pos):
                return StateHit(obj, f"param:{k}", j, pst)
    return None


def _outside_objects(lines: list[str], pos: Pos) -> Hit | None:
    """Words of statements that are no object (`displacement dance = wheel(...) salto(...)`): a
    displacement function under the cursor. Only the cursor's line is read; a line that starts
    inside a block comment is read as code (the statement's own start line is not known here)."""
    if not 0 <= pos.line < len(lines):
        return None
    toks = tokens(lines, pos.line, pos.line)
    i = _at_cursor(toks, pos)
    if i is None or not toks or toks[0].tok.text != "displacement":
        return None
    t = toks[i]
    nxt = toks[i + 1].tok.text if i + 1 < len(toks) else None
    entry = V.displacement(t.tok.text) if t.tok.kind is WORD and nxt == "(" else None
    return DisplacementHit(entry, t, None) if entry is not None else None


def _is_shorthand(st: ir.ATState | ir.SurfaceState, lines: list[str]) -> bool:
    """The `at (x, y, z)` / `rotate` shorthand of a declaration: a state with no `:`."""
    s = st.span
    return s.start.line == s.end.line and ":" not in lines[s.start.line][s.start.character:s.end.character] \
        and not lines[s.start.line][s.start.character:].startswith("(")


def _word_hit(scene: ir.Scene, obj: ir.Object, toks: list[Tok], i: int, pos: Pos) -> Hit | None:
    t = toks[i]
    kind, text = t.tok.kind, t.tok.text
    start = t.span[0]
    file = obj.span.file
    if _on(obj.name_span, file, pos) and obj.name_span.start <= start:
        return ObjectHit(obj, t)
    if kind is WORD and i == 0 and (text in OBJECT_WORDS or text == "NEW"):
        return ObjectHit(obj, t)
    prev = toks[i - 1].tok.text if i > 0 else None
    if kind is WORD and prev == "texture":
        entry = V.texture(text)
        if entry is not None:
            return TextureHit(entry, t, _texture_scale(obj, file, pos))
    if kind in (STRING, DOTTED) or kind is WORD:
        entry = V.generator(text) if kind is not WORD else None
        if entry is None and kind is WORD and prev == "d":
            entry = V.displacement(text)
        if entry is not None and entry.what != "classic generator":
            return DisplacementHit(entry, t, _displacement_at(obj, file, pos))
        if entry is None and kind is WORD and prev == "d":
            stack = tuple(d for st in obj.track for d in st.displacements if _on(d.span, file, pos))
            if stack:
                return StackHit(text, t, stack)
    if kind is WORD and text not in STATEMENT_WORDS and prev not in ("texture", "d"):
        other = scene.object(text)
        if other is not None and other is not obj:
            return ObjectHit(other, t)
    if kind is NUMBER or (kind is PUNCT and text in "+-"):
        if obj.generator is not None and obj.auto_named:
            return classic_number(obj, toks, i)
    return None


def _texture_scale(obj: ir.Object, file: str, pos: Pos) -> float:
    for st in obj.surface:
        if _in(st.span, file, pos):
            return st.scale
    return 1.0


def _displacement_at(obj: ir.Object, file: str, pos: Pos) -> ir.Displacement | None:
    for st in obj.track:
        for d in st.displacements:
            if _on(d.span, file, pos):
                return d
    return None


# --------------------------------------------------------------------------- classic positional lists


def classic_roles(toks: list[Tok]) -> dict[int, tuple[str, str]]:
    """Token index → (role, where) for every number of a classic `NEW` statement (a sign written
    before a number shares its role). Walks Table B.2's grammar; an unexpected token ends the walk
    (the parser reports it)."""
    roles: dict[int, tuple[str, str]] = {}
    n = len(toks)
    i = 1  # after NEW

    def num(k: int) -> int | None:
        """Index of the number at k (k may be a sign followed by a number) or None."""
        if k < n and toks[k].tok.kind is PUNCT and toks[k].tok.text in "+-" and k + 1 < n \
                and toks[k + 1].tok.kind is NUMBER:
            return k + 1
        return k if k < n and toks[k].tok.kind is NUMBER else None

    def take(k: int, role: str, where: str) -> int | None:
        j = num(k)
        if j is None:
            return None
        for m in range(k, j + 1):
            roles[m] = (role, where)
        return j + 1

    if i >= n:
        return roles
    gen = toks[i].tok.text.strip('"')
    i += 1
    params = V.primitive_params(gen) or ()
    if params == ("tips",):
        where = f"parameter of {gen}"
        nxt = take(i, "tips (number of points)", where)
        if nxt is None:
            return roles
        i = nxt
        point = 0
        while i < n and toks[i].tok.text == "(":
            point += 1
            i += 1
            for axis in "xyz":
                nxt = take(i, f"point {point}.{axis}", where)
                if nxt is None:
                    break
                i = nxt
            if i < n and toks[i].tok.text == ")":
                i += 1
    else:
        for k, p in enumerate(params):
            nxt = take(i, p, f"parameter {k + 1} of {gen}")
            if nxt is None:
                break
            i = nxt
    if i < n and toks[i].tok.text == "t":
        i += 1
    state = 0
    while i < n and toks[i].tok.text == "(":
        state += 1
        where = f"state {state}"
        i += 1
        for role in ("ta", "tb"):
            nxt = take(i, role, where)
            if nxt is None:
                return roles
            i = nxt
        while i < n and toks[i].tok.text != ")":
            word = toks[i].tok.text
            i += 1
            if word == "p":
                for axis in "xyz":
                    nxt = take(i, f"p.{axis} (position in the parent's CS)", where)
                    if nxt is None:
                        break
                    i = nxt
            elif word in ("va", "vb"):
                nxt = take(i, f"{word} ({'approach' if word == 'va' else 'leave'} velocity)", where)
                i = nxt if nxt is not None else i
            elif word == "d" and i < n:
                dgen = toks[i].tok.text.strip('"')
                i += 1
                for p in V.displacement_params(dgen) or ():
                    nxt = take(i, f"{p} of {dgen}", where)
                    if nxt is None:
                        break
                    i = nxt
        i += 1
    return roles


def classic_number(obj: ir.Object, toks: list[Tok], i: int) -> NumberHit | None:
    start = next((k for k, t in enumerate(toks) if t.tok.text == "NEW" and t.span[0] == obj.span.start), None)
    if start is None:
        return None
    stmt = toks[start:]
    role = classic_roles(stmt).get(i - start)
    if role is None:
        return None
    where = role[1].replace("state ", "state ", 1)
    if where.startswith("state"):
        where = f"{where} of {obj.name}"
    return NumberHit(role[0], where, toks[i])
