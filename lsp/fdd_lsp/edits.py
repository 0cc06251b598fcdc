"""`fdd/edit`: the text edit for one gesture of the track view, the preview or the director.

Every operation rewrites the document's own text in its own dialect (a classic `NEW` line gets a
classic `( ta tb C1 p x y z )` state, an extended object an `at t: p (x, y, z)` line), in the
layout `fddc fmt` writes, and is then checked by compiling the result: a gesture that would add
an error (two states overlapping, E302; a state ending before it starts, E301; anything else the
checker finds) is refused with the checker's own message and nothing is written. The edit handed
back is the one changed stretch of text (common prefix and suffix left out).

AddAT (thesis B.3.4): adding a state at t to an object that has none there inserts a zero-length
state holding the object's world transform at t, expressed in its parent's CS (the point, and in
the extended language the orientation as a constant `rotate`). A drag by a world
vector at t moves the point of the state that holds t, or adds such a state (AddAT with the moved
position) when none does. A rotation at t about a world axis through the object's origin turns the
state that holds t by a constant `d rotate` at the end of its displacement stack (applied first, in
the object's own CS, so the origin stays put), merged into a `rotate` already there; with no state at
t it is AddAT with the turned orientation.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from fdd_engine.space import at
from fdd_engine.time import EvalError, evaluate_objects
from fdd_engine.time.rotations import exp, log
from fdd_lang import ir
from fdd_lang.compiler import CompileResult, compile_text
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.lexer import NUMBER, PUNCT, WORD, normalize
from fdd_lang.span import Pos, Span
from fdd_lang.unparse import num
from fdd_lsp.locate import tokens

TIME_DECIMALS = 6
POSITION_DECIMALS = 6
_INDENT = "  "


class EditError(ValueError):
    """An invalid gesture; the message says why, for a person. Nothing is written."""


@dataclass(frozen=True)
class TextEdit:
    """Replace [start, end) (0-based lines, code-point columns of the document) by `new_text`."""

    start: Pos
    end: Pos
    new_text: str


@dataclass(frozen=True)
class Outcome:
    edit: TextEdit
    text: str  # the whole document after the edit
    result: CompileResult  # its compilation


# --------------------------------------------------------------------------- text plumbing


class _Text:
    """The document as lines (line ends normalised) with offsets, and the edits of one gesture."""

    def __init__(self, text: str) -> None:
        self.text = normalize(text)
        self.lines = self.text.split("\n")
        self.starts = [0]
        for line in self.lines[:-1]:
            self.starts.append(self.starts[-1] + len(line) + 1)
        self.changes: list[tuple[int, int, str]] = []

    def off(self, p: Pos) -> int:
        return self.starts[p.line] + p.character

    def slice(self, span: Span) -> str:
        return self.text[self.off(span.start):self.off(span.end)]

    def replace(self, a: int, b: int, s: str) -> None:
        for c0, c1, _ in self.changes:
            if a < c1 and c0 < b or (a == b == c0 == c1):
                raise EditError("internal: overlapping edits in one gesture")
        self.changes.append((a, b, s))

    def result(self) -> str:
        out = self.text
        for a, b, s in sorted(self.changes, key=lambda c: (c[0], c[1]), reverse=True):
            out = out[:a] + s + out[b:]
        return out

    def indent_of(self, line: int) -> str:
        s = self.lines[line]
        return s[: len(s) - len(s.lstrip(" \t"))]


def _pos_at(text: str, offset: int) -> Pos:
    line = text.count("\n", 0, offset)
    start = text.rfind("\n", 0, offset) + 1
    return Pos(line, offset - start)


def minimal_edit(old: str, new: str) -> TextEdit:
    """One replacement turning `old` into `new`: everything but the common prefix and suffix."""
    n = min(len(old), len(new))
    i = 0
    while i < n and old[i] == new[i]:
        i += 1
    j = 0
    while j < n - i and old[len(old) - 1 - j] == new[len(new) - 1 - j]:
        j += 1
    return TextEdit(_pos_at(old, i), _pos_at(old, len(old) - j), new[i:len(new) - j])


def _t(x: float) -> str:
    return num(round(float(x), TIME_DECIMALS) + 0.0)


def _c(x: float) -> str:
    return num(round(float(x), POSITION_DECIMALS) + 0.0)


def _number(x: object, what: str) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(float(x)):
        raise EditError(f"{what} must be a finite number, got {x!r}")
    return float(x)


# --------------------------------------------------------------------------- the scene's facts


class _Doc:
    def __init__(self, text: str, file: str, base_dir: str, result: CompileResult) -> None:
        if result.scene is None:
            raise EditError("the document has no scene to edit (fix its syntax errors first)")
        self.file, self.base_dir = file, base_dir
        self.scene = result.scene
        self.result = result
        self.t = _Text(text)

    def obj(self, name: object) -> ir.Object:
        o = self.scene.object(name) if isinstance(name, str) else None
        if o is None:
            raise EditError(f"no object named {name!r}")
        if o.span.file != self.file:
            raise EditError(f"'{o.name}' is declared in {o.span.file}; edit it there")
        return o

    def classic(self, o: ir.Object) -> bool:
        return o.auto_named and o.generator is not None

    def shorthand(self, st: ir.ATState | ir.SurfaceState) -> bool:
        """The declaration's `at (x, y, z)` / `rotate` shorthand: a state whose text has no `:`."""
        s = self.t.slice(st.span)
        return not s.startswith("(") and ":" not in s

    def states(self, o: ir.Object, track: object) -> tuple[ir.ATState, ...] | tuple[ir.SurfaceState, ...]:
        if track == "at":
            return o.track
        if track == "surface":
            return o.surface
        raise EditError(f"track must be 'at' or 'surface', got {track!r}")

    def state(self, o: ir.Object, track: object, index: object) -> ir.ATState | ir.SurfaceState:
        states = self.states(o, track)
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(states):
            raise EditError(f"'{o.name}' has no {track} state {index!r} (it has {len(states)})")
        st = states[index]
        if st.span.file != self.file:
            raise EditError(f"that state of '{o.name}' is written in {st.span.file}; edit it there")
        if self.shorthand(st):
            raise EditError(f"that state of '{o.name}' is the `at`/`rotate` shorthand of its declaration "
                            "(its state at time 0); write it as a track state to edit it in time")
        pos = getattr(st, "position", None)
        if pos is not None and pos.span.file == self.file and not (st.span.start <= pos.span.start
                                                                    and pos.span.end <= st.span.end):
            raise EditError(f"that state of '{o.name}' takes its position from the declaration's `at` "
                            "shorthand (they are one state at time 0); write the position into the state "
                            "to edit it in time")
        return st

    def world(self, name: str, t: float) -> tuple[np.ndarray, bool]:
        try:
            arr = evaluate_objects(self.scene, [name], np.array([t]))
        except EvalError as exc:
            raise EditError(f"cannot evaluate the scene: {exc}") from None
        return arr.world[0, 0], bool(arr.exists[0, 0])

    def parent_world(self, o: ir.Object, t: float) -> np.ndarray:
        if o.parent is None:
            return np.eye(4)
        w, ok = self.world(o.parent.name, t)
        if not ok:
            raise EditError(f"the parent '{o.parent.name}' of '{o.name}' does not exist at t = {_t(t)}")
        return w


# --------------------------------------------------------------------------- state text


def _time_tokens(d: _Doc, st: ir.ATState | ir.SurfaceState) -> tuple[int, int, bool]:
    """Offsets [a, b) of the time part of a state's text and whether the state is classic.
    Extended: from after `at` to the `:`; classic: the first two numbers after `(`."""
    toks = [tk for tk in tokens(d.t.lines, st.span.start.line, st.span.end.line)
            if st.span.start <= tk.span[0] and tk.span[1] <= st.span.end]
    if toks and toks[0].tok.text == "(":
        nums = []
        k = 1
        while k < len(toks) and len(nums) < 2:
            tk = toks[k]
            if tk.tok.kind is PUNCT and tk.tok.text in "+-" and k + 1 < len(toks):
                nums.append((tk, toks[k + 1]))
                k += 2
                continue
            if tk.tok.kind is not NUMBER:
                raise EditError("a classic state's times must be plain numbers to be edited")
            nums.append((tk, tk))
            k += 1
        if len(nums) < 2:
            raise EditError("a classic state needs its two times to be edited")
        return d.t.off(nums[0][0].span[0]), d.t.off(nums[1][1].span[1]), True
    if not toks or toks[0].tok.text != "at":
        raise EditError("internal: a state's text does not start with `at` or `(`")
    depth = 0
    for tk in toks[1:]:
        x = tk.tok.text
        if x in "({":
            depth += 1
        elif x in ")}":
            depth -= 1
        elif x == ":" and depth == 0:
            return d.t.off(toks[0].span[1]), d.t.off(tk.span[0]), False
    raise EditError("internal: an extended state without `:`")


def _times_text(ta: float, tb: float, classic: bool) -> str:
    if classic:
        return f"{_t(ta)} {_t(tb)}"
    return f" {_t(ta)}" + (f" .. {_t(tb)}" if _t(tb) != _t(ta) else "")


def _retimed(d: _Doc, st: ir.ATState | ir.SurfaceState, ta: float, tb: float) -> str:
    a, b, classic = _time_tokens(d, st)
    s0, s1 = d.t.off(st.span.start), d.t.off(st.span.end)
    return d.t.text[s0:a] + _times_text(ta, tb, classic) + d.t.text[b:s1]


def _vector(p: np.ndarray, classic: bool) -> str:
    if classic:
        return " ".join(_c(x) for x in p)
    return "(" + ", ".join(_c(x) for x in p) + ")"


def _new_at_state(t: float, p: np.ndarray, classic: bool) -> str:
    if classic:
        return f"( {_t(t)} {_t(t)} C1 p {_vector(p, True)} )"
    return f"at {_t(t)}: p {_vector(p, False)}"


# --------------------------------------------------------------------------- inserting and removing


def _real(d: _Doc, states) -> list[tuple[int, object]]:
    """(index, state) of the states written in a track block / classic list of this file, text order."""
    out = [(i, st) for i, st in enumerate(states) if st.span.file == d.file and not d.shorthand(st)]
    out.sort(key=lambda x: (x[1].span.start.line, x[1].span.start.character))
    return out


def _insert_state(d: _Doc, o: ir.Object, track: str, text: str, key: tuple[float, float],
                  skip: int | None = None) -> None:
    """Insert a state's text where its time `key` sorts among the states (`skip`: one being moved)."""
    states = d.states(o, track)
    real = [(i, st) for i, st in _real(d, states) if i != skip]
    before = [st for i, st in real if (st.ta, st.tb) <= key]
    after = [st for i, st in real if (st.ta, st.tb) > key]
    if d.classic(o):
        if before:
            d.t.replace(d.t.off(before[-1].span.end), d.t.off(before[-1].span.end), " " + text)
        elif after:
            a = d.t.off(after[0].span.start)
            d.t.replace(a, a, text + " ")
        else:
            a = _classic_t_end(d, o)
            d.t.replace(a, a, text)
        return
    if before or after:
        anchor = before[-1] if before else after[0]
        line = anchor.span.start.line
        ind = d.t.indent_of(line)
        if d.t.lines[line].strip() != d.t.slice(anchor.span).strip():
            raise EditError("states that share a line cannot be reordered here; run `fddc fmt` first")
        if before:
            end = d.t.off(Pos(anchor.span.end.line, len(d.t.lines[anchor.span.end.line])))
            d.t.replace(end, end, "\n" + ind + text)
        else:
            start = d.t.starts[line]
            d.t.replace(start, start, ind + text + "\n")
        return
    _insert_block(d, o, track, text)


def _classic_t_end(d: _Doc, o: ir.Object) -> int:
    toks = [tk for tk in tokens(d.t.lines, o.span.start.line, o.span.end.line)
            if o.span.start <= tk.span[0] and tk.span[1] <= o.span.end]
    for tk in toks:
        if tk.tok.kind is WORD and tk.tok.text == "t":
            return d.t.off(tk.span[1])
    raise EditError(f"'{o.name}' has no `t` to put its states after")


def _insert_block(d: _Doc, o: ir.Object, track: str, text: str) -> None:
    """The first state of a track: into its existing empty block, a new block in the object's braces,
    or new braces after the declaration."""
    toks = [tk for tk in tokens(d.t.lines, o.span.start.line, o.span.end.line)
            if o.span.start <= tk.span[0] and tk.span[1] <= o.span.end]
    base = d.t.indent_of(o.span.start.line)
    word = "track" if track == "at" else "surface"
    depth = 0
    body = None
    for k, tk in enumerate(toks):
        x = tk.tok.text
        if x == "{":
            depth += 1
            if depth == 1 and body is None:
                body = tk
            if depth == 2 and k > 0 and toks[k - 1].tok.text == word:
                close = next((c for c in toks[k + 1:] if c.tok.text == "}"), None)
                if close is not None and close.line == tk.line:
                    raise EditError(f"the empty one-line `{word} {{ }}` block of '{o.name}' cannot take "
                                    "a state here; run `fddc fmt` first")
                end = d.t.off(tk.span[1])
                d.t.replace(end, end, "\n" + d.t.indent_of(tk.line) + _INDENT + text)
                return
        elif x == "}":
            depth -= 1
    block = [f"{word} {{", _INDENT + text, "}"]
    if body is not None:
        if toks[-1].tok.text == "}" and toks[-1].line == body.line and not o.is_path:
            raise EditError(f"the one-line body of '{o.name}' cannot take a block here; run `fddc fmt` first")
        end = d.t.off(body.span[1])
        d.t.replace(end, end, "".join("\n" + base + _INDENT + b for b in block))
        return
    end = d.t.off(o.span.end)
    d.t.replace(end, end, " {" + "".join("\n" + base + _INDENT + b for b in block) + "\n" + base + "}")


def _remove(d: _Doc, span: Span, classic: bool) -> None:
    """Delete a state (or cut) and the blank its removal would leave."""
    a, b = d.t.off(span.start), d.t.off(span.end)
    line = span.start.line
    alone = span.start.line == span.end.line and d.t.lines[line].strip() == d.t.slice(span).strip()
    if not classic and alone:
        a = d.t.starts[line]
        b = a + len(d.t.lines[line]) + 1 if line + 1 < len(d.t.lines) else a + len(d.t.lines[line])
        if line + 1 >= len(d.t.lines) and a > 0:
            a -= 1
        d.t.replace(a, b, "")
        return
    text = d.t.text
    if a > 0 and text[a - 1] == " ":
        d.t.replace(a - 1, b, "")
    elif b < len(text) and text[b] == " ":
        d.t.replace(a, b + 1, "")
    else:
        d.t.replace(a, b, "")


# --------------------------------------------------------------------------- operations


def _move(d: _Doc, op: dict, retime) -> None:
    o = d.obj(op.get("object"))
    track = op.get("track", "at")
    index = op.get("index")
    st = d.state(o, track, index)
    ta, tb = retime(st)
    if ta > tb:
        raise EditError(f"a state cannot start ({_t(ta)}) after it ends ({_t(tb)})")
    if ta < 0:
        raise EditError(f"a state cannot start before time 0 (it would start at {_t(ta)})")
    new = _retimed(d, st, ta, tb)
    states = d.states(o, track)
    key = (round(ta, TIME_DECIMALS), round(tb, TIME_DECIMALS))
    real = [(i, s) for i, s in _real(d, states)]
    pos = [i for i, _ in real].index(index)
    others = [s for i, s in real if i != index]
    k = sum(1 for s in others if (s.ta, s.tb) <= key)
    if k == pos:  # still in its place among the others: rewrite in place
        d.t.replace(d.t.off(st.span.start), d.t.off(st.span.end), new)
        return
    _remove(d, st.span, d.classic(o))
    _insert_state(d, o, track, new, key, skip=index)


def _op_move(d: _Doc, op: dict) -> None:
    delta = _number(op.get("delta"), "delta")
    _move(d, op, lambda st: (st.ta + delta, st.tb + delta))


def _op_resize(d: _Doc, op: dict) -> None:
    ta, tb = _number(op.get("ta"), "ta"), _number(op.get("tb"), "tb")
    _move(d, op, lambda st: (ta, tb))


def _state_at(d: _Doc, o: ir.Object, t: float) -> tuple[int, ir.ATState] | None:
    for i, st in enumerate(o.track):
        if st.ta <= t <= st.tb:
            return i, st
    return None


def _local_point(d: _Doc, o: ir.Object, t: float, world_point: np.ndarray) -> np.ndarray:
    return at.apply_points(at.invert(d.parent_world(o, t)), world_point[None, :])[0]


def _world_at(d: _Doc, o: ir.Object, t: float) -> np.ndarray:
    """The world transform of `o` at t; before its first state (where it does not exist yet), the
    one it appears with."""
    w, ok = d.world(o.name, t)
    if not ok and o.track:
        first = min(st.ta for st in o.track)
        if t < first:
            w, ok = d.world(o.name, first)
    if not ok:
        raise EditError(f"'{o.name}' does not exist at t = {_t(t)}")
    return np.array(w, dtype=np.float64)


def _origin_at(d: _Doc, o: ir.Object, t: float) -> np.ndarray:
    return _world_at(d, o, t)[:3, 3]


def _add_at(d: _Doc, o: ir.Object, t: float, world: np.ndarray) -> None:
    """AddAT: a zero-length state at t holding `world` (the object's CS -> world) in the parent's
    CS: its origin as the point, and in the extended language its orientation as a constant
    `rotate` displacement (classic FDDScript has no constant rotation: there the state holds the
    position only)."""
    local = at.invert(d.parent_world(o, t)) @ world
    classic = d.classic(o)
    text = _new_at_state(t, local[:3, 3], classic)
    rv = log(local[None, :3, :3])[0]
    angle = float(np.linalg.norm(rv))
    if not classic and round(np.degrees(angle), POSITION_DECIMALS) != 0.0:
        axis = rv / angle
        text += f" d rotate({_vector(axis, False)}, {_c(np.degrees(angle))})"
    _insert_state(d, o, "at", text, (round(t, TIME_DECIMALS),) * 2)


def _op_add_state(d: _Doc, op: dict) -> None:
    o = d.obj(op.get("object"))
    if op.get("track", "at") != "at":
        raise EditError("addState adds AT states (the thesis's AddAT); surface states are written by hand")
    t = _number(op.get("time"), "time")
    if t < 0:
        raise EditError(f"a state cannot start before time 0, got {_t(t)}")
    hit = _state_at(d, o, t)
    if hit is not None:
        i, st = hit
        raise EditError(f"'{o.name}' already has a state at t = {_t(t)} "
                        f"(state {i} [{_t(st.ta)}, {_t(st.tb)}]); drag it instead")
    _add_at(d, o, t, _world_at(d, o, t))


def _op_remove_state(d: _Doc, op: dict) -> None:
    o = d.obj(op.get("object"))
    st = d.state(o, op.get("track", "at"), op.get("index"))
    _remove(d, st.span, d.classic(o))


def _world_vector(op: dict, key: str, shape: str) -> np.ndarray:
    """The operation's 3-vector `key` (a drag's delta, a rotation's axis), or an EditError."""
    v = op.get(key)
    if not (isinstance(v, list | tuple) and len(v) == 3):
        raise EditError(f"{key} must be a world vector {shape}, got {v!r}")
    return np.array([_number(x, key) for x in v])


def _op_drag(d: _Doc, op: dict) -> None:
    o = d.obj(op.get("object"))
    t = _number(op.get("time"), "time")
    dv = _world_vector(op, "delta", "[dx, dy, dz]")
    hit = _state_at(d, o, t)
    if hit is None:
        w = _world_at(d, o, t)
        w[:3, 3] += dv
        _add_at(d, o, t, w)
        return
    i, st = hit
    classic = d.classic(o)
    lin = d.parent_world(o, t)[:3, :3]
    local_delta = np.linalg.solve(lin, dv)
    pos = st.position
    if isinstance(pos, ir.RefPosition):
        raise EditError(f"state {i} of '{o.name}' is positioned by '{pos.target.name}': move that instead, "
                        "or give the state a point")
    if isinstance(pos, ir.PointPosition):
        if pos.span.file != d.file:
            raise EditError(f"that position is written in {pos.span.file}; edit it there")
        head = d.t.slice(pos.span).split(None, 1)[0]  # `p`, or `at` for the declaration's shorthand
        new = np.asarray(pos.point, dtype=np.float64) + local_delta
        d.t.replace(d.t.off(pos.span.start), d.t.off(pos.span.end), f"{head} {_vector(new, classic)}")
        return
    # a state without a position: give it one, where the object is at t plus the drag
    target = _origin_at(d, o, t) + dv
    p = _local_point(d, o, t, target)
    a, b, _ = _time_tokens(d, st)
    if classic:
        toks = [tk for tk in tokens(d.t.lines, st.span.start.line, st.span.end.line)
                if st.span.start <= tk.span[0] and tk.span[1] <= st.span.end]
        interp = next((tk for tk in toks if tk.tok.text in ("C0", "C1")), None)
        where = d.t.off(interp.span[1]) if interp is not None else b
    else:
        where = b + 1  # after the `:`
    d.t.replace(where, where, f" p {_vector(p, classic)}")


def _op_rotate(d: _Doc, op: dict) -> None:
    """Turn the object at t by `degrees` about the world direction `axis` through its origin."""
    o = d.obj(op.get("object"))
    t = _number(op.get("time"), "time")
    a = _world_vector(op, "axis", "[x, y, z]")
    if np.linalg.norm(a) < 1e-12:
        raise EditError("the rotation axis must not be the zero vector")
    a = a / np.linalg.norm(a)
    rad = math.radians(_number(op.get("degrees"), "degrees"))
    if d.classic(o):
        raise EditError(f"'{o.name}' is a classic FDDScript object, whose states hold no constant rotation "
                        "(`d rotate` is extended language only); write it as an extended declaration "
                        "to turn it")
    w = _world_at(d, o, t)
    hit = _state_at(d, o, t)
    if hit is None:
        w[:3, :3] = exp((a * rad)[None, :])[0] @ w[:3, :3]
        _add_at(d, o, t, w)
        return
    _, st = hit
    # W_R^-1 R_world W_R: the same turn written in the object's own CS, as the stack's last member.
    turn = exp((w[:3, :3].T @ a * rad)[None, :])[0]
    last = st.displacements[-1] if st.displacements else None
    text = d.t.slice(last.span) if last is not None and last.span.file == d.file else ""
    if last is not None and last.kind == "rotate" and text.startswith(("rotate", "d rotate")):
        old = exp((np.asarray(last.params[:3], dtype=np.float64) / np.linalg.norm(last.params[:3])
                   * math.radians(last.params[3]))[None, :])[0]
        rv = log((old @ turn)[None, :, :])[0]
        angle = float(np.linalg.norm(rv))
        ax = rv / angle if angle > 1e-12 else np.asarray(last.params[:3], dtype=np.float64)
        ax = ax / np.linalg.norm(ax)
        deg = _c(math.degrees(angle))
        new = (f"rotate {_vector(ax, False)} {deg}" if text.startswith("rotate")
               else f"d rotate({_vector(ax, False)}, {deg})")
        d.t.replace(d.t.off(last.span.start), d.t.off(last.span.end), new)
        return
    rv = log(turn[None, :, :])[0]
    angle = float(np.linalg.norm(rv))
    if angle < 1e-12:
        raise EditError("a rotation by 0 degrees changes nothing")
    ax, deg = _vector(rv / angle, False), _c(math.degrees(angle))
    end = d.t.off(st.span.end)
    d.t.replace(end, end, f" rotate {ax} {deg}" if d.shorthand(st) else f" d rotate({ax}, {deg})")


def _cut_here(d: _Doc, t: float) -> ir.Cut | None:
    for c in d.scene.cuts:
        if abs(c.time - t) <= 10 ** -TIME_DECIMALS:
            return c
    return None


def _op_add_cut(d: _Doc, op: dict) -> None:
    t = _number(op.get("time"), "time")
    cam = op.get("camera")
    o = d.scene.object(cam) if isinstance(cam, str) else None
    if o is None or o.kind != "camera":
        raise EditError(f"no camera named {cam!r}")
    if t < 0:
        raise EditError(f"a cut cannot be before time 0, got {_t(t)}")
    text = f"cut {_t(t)} {o.name}"
    old = _cut_here(d, t)
    if old is not None:
        if old.span.file != d.file:
            raise EditError(f"the cut at {_t(t)} is written in {old.span.file}; edit it there")
        d.t.replace(d.t.off(old.span.start), d.t.off(old.span.end), text)
        return
    mine = sorted((c for c in d.scene.cuts if c.span.file == d.file), key=lambda c: c.span.start)
    before = [c for c in mine if c.time < t]
    after = [c for c in mine if c.time > t]
    if before:
        end = d.t.off(Pos(before[-1].span.end.line, len(d.t.lines[before[-1].span.end.line])))
        d.t.replace(end, end, "\n" + text)
    elif after:
        start = d.t.starts[after[0].span.start.line]
        d.t.replace(start, start, text + "\n")
    else:
        _append_statement(d, text)


def _append_statement(d: _Doc, text: str) -> None:
    """A new top-level statement at the end of the scene (before a `~` that ends it)."""
    toks = tokens(d.t.lines, 0, len(d.t.lines) - 1)
    tilde = next((tk for tk in toks if tk.tok.text == "~"), None)
    if tilde is not None and d.t.lines[tilde.line].strip() == "~":
        a = d.t.starts[tilde.line]
        d.t.replace(a, a, text + "\n")
        return
    end = len(d.t.text)
    body = d.t.text.rstrip("\n")
    if not body:
        d.t.replace(0, end, text + "\n")
        return
    d.t.replace(len(body), end, "\n" + text + "\n")


def _op_remove_cut(d: _Doc, op: dict) -> None:
    t = _number(op.get("time"), "time")
    c = _cut_here(d, t)
    if c is None:
        raise EditError(f"there is no cut at t = {_t(t)}")
    if c.span.file != d.file:
        raise EditError(f"the cut at {_t(t)} is written in {c.span.file}; edit it there")
    _remove(d, c.span, False)


def _op_clear_cuts(d: _Doc, op: dict) -> None:
    """Remove the whole cut list in one edit (the director's "Reset cut list": one undo step)."""
    if not d.scene.cuts:
        raise EditError("the scene has no cuts")
    elsewhere = next((c for c in d.scene.cuts if c.span.file != d.file), None)
    if elsewhere is not None:
        raise EditError(f"the cut at {_t(elsewhere.time)} is written in {elsewhere.span.file}; "
                        "remove it there, then reset the cut list")
    for c in d.scene.cuts:
        _remove(d, c.span, False)


OPERATIONS = {
    "moveState": _op_move,
    "resizeState": _op_resize,
    "addState": _op_add_state,
    "removeState": _op_remove_state,
    "drag": _op_drag,
    "rotate": _op_rotate,
    "addCut": _op_add_cut,
    "removeCut": _op_remove_cut,
    "clearCuts": _op_clear_cuts,
}


_LINE = re.compile(r"line \d+(, column \d+)?")


def _key(dg: Diagnostic) -> tuple[str, str]:
    """An error's identity across an edit: its code and message, line numbers left out."""
    return dg.code, _LINE.sub("line ?", dg.message)


def _errors(result: CompileResult) -> dict[tuple[str, str], int]:
    out: dict[tuple[str, str], int] = {}
    for dg in result.diagnostics:
        if dg.severity is Severity.ERROR:
            out[_key(dg)] = out.get(_key(dg), 0) + 1
    return out


def compute_edit(text: str, file: str, base_dir: str, result: CompileResult, op: dict) -> Outcome:
    """The edit for gesture `op` (docs/lsp.md, `fdd/edit`) on `text`, whose compilation is `result`.
    Raises EditError for an invalid gesture, and when the edited text would have an error the
    original does not have."""
    if not isinstance(op, dict) or op.get("op") not in OPERATIONS:
        known = ", ".join(OPERATIONS)
        raise EditError(f"op must be one of {known}, got {op.get('op') if isinstance(op, dict) else op!r}")
    d = _Doc(text, file, base_dir, result)
    OPERATIONS[op["op"]](d, op)
    new = d.t.result()
    after = compile_text(new, file, base_dir=base_dir)
    before = _errors(result)
    for dg in after.diagnostics:
        if dg.severity is Severity.ERROR:
            k = _key(dg)
            if before.get(k, 0) > 0:
                before[k] -= 1
                continue
            raise EditError(f"refused: the edit would cause {dg.code}: {dg.message}")
    edit = minimal_edit(d.t.text, new)
    if "\r\n" in text:  # keep the document's line ends
        edit = TextEdit(edit.start, edit.end, edit.new_text.replace("\n", "\r\n"))
    return Outcome(edit, new, after)
