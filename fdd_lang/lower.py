"""Lowering syntax trees to the IR: constants folded, generators looked up, includes inlined.

Lowering keeps what the semantic checks (fdd_lang.checks) must see: duplicate names, dangling
references and overlapping states go into the IR as written, with spans. What it reports itself
is what cannot be put into the IR at all (E201-E206, E304, E306, E401, E402); the construct in
question is then left out, so a mistake is reported once.
"""

from __future__ import annotations

import os
import re
from bisect import bisect_left
from collections.abc import Callable
from dataclasses import replace
from itertools import repeat
from typing import Any, NamedTuple

from fdd_lang import ir, kinds
from fdd_lang import syntax as S
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.expr import EvalError, Evaluator, Poisoned, Value, hint
from fdd_lang.native import cparse
from fdd_lang.sources import MAX_INCLUDE_DEPTH, SourceError
from fdd_lang.span import Anchor, Span, anchored, fast_new, shifted
from fdd_lang.syntax import RSpan


class Unit:
    """A parsed statement placed in a file: its node, first line and damage (see parser).

    The line is read through `at`, which the document parser moves when an edit above the
    statement adds or removes lines: the unit itself is kept (compiler.DocumentParser)."""

    __slots__ = ("at", "damage", "key", "node")

    def __init__(self, node: S.Statement | None, at: Anchor, damage: tuple[int, int] | None,
                 key: tuple[int, str] | None = None) -> None:
        self.node = node
        self.at = at
        self.damage = damage
        self.key = key  # the statement's cache key (start column, text)

    @property
    def line(self) -> int:
        return self.at.line

    def __repr__(self) -> str:
        return f"Unit(line={self.at.line}, key={self.key!r})"


class Splice(NamedTuple):
    """How a file's units relate to the last version's (compiler.DocumentParser): `units[:head]`
    are `prev[:head]` themselves, the last `tail` units are `prev`'s last `tail` moved down by
    `lines`, and only the units between them are new."""

    prev: list[Unit]
    head: int
    tail: int
    lines: int


class SourceFile(NamedTuple):
    file: str  # the name spans carry
    base_dir: str  # where relative includes and pictures are resolved
    units: list[Unit]
    diagnostics: list[Diagnostic]  # syntax diagnostics of this file
    splice: Splice | None = None  # the units' relation to the last version's, where known


class Trace(NamedTuple):
    """What lowering a main file left, unit by unit, so that the next version's lowering can take
    over the objects of the units a Splice says are unchanged (`Lowering.spliced`)."""

    units: list[Unit]
    objs: list[int]  # len(objects) before each unit, and at the end (len(units) + 1 entries)
    diags: list[int]  # the same for the units' diagnostics (`unit_diags`)
    anchors: list[Anchor | None]  # the anchor each unit's objects and diagnostics count lines from
    others: list[int]  # indexes of the units that are not object statements, ascending
    objects: list[ir.Object]  # before auto names are made unique (Lowering.scene)
    unit_diags: list[Diagnostic]
    auto: list[int]  # indexes of auto-named objects, ascending


_OBJECT_NODES = (S.ClassicNew, S.ObjectDecl, S.CurveDecl)
#: the slot a renamed copy of an object differs in: `cparse.replaced` copies the rest as they are,
#: 0.1 us an object against ~1 us in Python (what `dataclasses.replace(o, name=...)` makes)
_NAME = ir.Object.__dict__["name"]
#: every field positionally, straight into the slots (span.fast_new): what each AT state makes
_ATSTATE, _POINT, _DISPLACEMENT = fast_new(ir.ATState), fast_new(ir.PointPosition), fast_new(ir.Displacement)


def overgrown(entries: int, used: int) -> bool:
    """Whether a cache kept across versions (lines, statements, lowered statements) holds too much
    the current version does not use: each keystroke can leave an entry behind, and a splice
    prunes nothing. Then the next update goes through every line and statement, keeping only what
    it uses. The slack, an eighth of what is used plus 1,024 (what undoing a large deletion
    finds again), keeps the caches within about 1.125x the document's own plus that, and costs
    one such update (about 0.1 s at 10,000 lines) every `used // 8 + 1024` edits at most."""
    return entries > used + used // 8 + 1024


Loader = Callable[[str], SourceFile]  # absolute path -> parsed file; raises OSError


class _Skip(Exception):
    """The construct is dropped (its diagnostic is already out)."""


class Lowering:
    def __init__(self, loader: Loader | None = None, cache: dict | None = None,
                 picture: Callable[[str], str] | None = None, *, trace: Trace | None = None,
                 tracing: bool = False) -> None:
        self.loader = loader
        #: the main file's Trace of the last update (for `spliced`), and whether to leave one
        self.old_trace = trace
        self.tracing = tracing or trace is not None
        self.trace: Trace | None = None
        self._entered = False
        self._live_from: tuple[list[Anchor | None], ...] | None = None  # see `live`
        self._live: set[int] | None = None
        self.kept = 0  # units a splice took over without lowering or visiting them
        self.picture_check = picture  # raises SourceError for a picture outside the project (sources.py)
        #: lowered objects by (file, statement key, environment, classic kind), with their auto
        #: number and the anchor their spans count from: reused across updates by the incremental
        #: parser, so an edit re-lowers only the statements it touched (a moved one's anchor is set)
        self.old_cache: dict = cache if cache is not None else {}
        self.new_cache: dict = {}
        #: id(copy) -> (the cached object it copies, lines it moved, renamed): for checks.CheckCache
        self.moved: dict[int, tuple[ir.Object, int, bool]] = {}
        self.env = 0  # a hash of the constants and displacements defined so far
        self.lowered = 0
        self.diags: list[Diagnostic] = []
        self.constants: dict[str, Value | None] = {}
        self.displacements: dict[str, tuple[ir.Displacement, ...] | None] = {}
        self.ev = Evaluator(self.constants)
        self.objects: list[ir.Object] = []
        self.auto: list[int] = []  # indexes of auto-named objects
        self.auto_count: dict[str, int] = {}
        self.cuts: list[ir.Cut] = []
        self.settings: dict[str, tuple[Any, Span]] = {}
        self.settings_span: Span | None = None
        self.header_title: str | None = None
        self.scene_title: str | None = None
        self.active: list[str] = []  # include stack (absolute paths)
        self.done: set[str] = set()
        # per-statement context
        self.file = ""
        self.base = 0
        self.base_dir = ""
        self.damage: tuple[int, int] | None = None
        self.anchor = Anchor(0)  # the statement's first line, which its spans count from

    # ----------------------------------------------------------------- plumbing

    def span(self, r: RSpan) -> Span:
        return anchored(self.file, self.anchor, r)

    def err(self, code: str, message: str, r: RSpan) -> None:
        d = self.damage
        if d is not None and (r[2], r[3]) > d:
            return  # inside the part of the statement a syntax error damaged
        self.diags.append(Diagnostic(Severity.ERROR, code, message, self.span(r)))

    def fail(self, code: str, message: str, r: RSpan) -> _Skip:
        self.err(code, message, r)
        return _Skip()

    def number(self, e: S.Expr) -> float:
        if type(e) is S.Num:
            return e.value  # type: ignore[union-attr]
        try:
            return self.ev.number(e)
        except EvalError as x:
            raise self.fail(x.code, x.message, x.span) from None
        except Poisoned:
            raise _Skip() from None

    def vector(self, e: S.Expr) -> tuple[float, float, float]:
        if type(e) is S.Vector:
            a, b, c = e.items  # type: ignore[union-attr]
            if type(a) is S.Num and type(b) is S.Num and type(c) is S.Num:
                return (a.value, b.value, c.value)
        try:
            return self.ev.vector(e)
        except EvalError as x:
            raise self.fail(x.code, x.message, x.span) from None
        except Poisoned:
            raise _Skip() from None

    def value(self, e: S.Expr) -> Value:
        """A number or a vector, whichever the expression is."""
        try:
            return self.ev.value(e)
        except EvalError as x:
            raise self.fail(x.code, x.message, x.span) from None
        except Poisoned:
            raise _Skip() from None

    def integer(self, e: S.Expr, what: str, minimum: int = 1, code: str = "E205") -> int:
        v = self.number(e)
        if v != v or v in (float("inf"), float("-inf")) or v != int(v) or v < minimum:
            raise self.fail(code, f"{what} must be a whole number >= {minimum}, got {v:g}", e.span)
        return int(v)

    # ----------------------------------------------------------------- files

    def lower_file(self, src: SourceFile, path: str | None = None) -> None:
        main = not self._entered
        self._entered = True
        if path is not None:
            self.active.append(path)
            self.done.add(path)
        self.diags.extend(src.diagnostics)
        if not (main and self.tracing):
            self.lower_units(src, 0, len(src.units), None)
        elif not (self.old_trace is not None and self.spliced(src, self.old_trace)):
            rec = _Marks([], [], [], [], len(self.diags))
            self.lower_units(src, 0, len(src.units), rec)
            self.trace = rec.trace(src.units, self)
        if path is not None:
            self.active.pop()

    def lower_units(self, src: SourceFile, i0: int, i1: int, rec: _Marks | None) -> None:
        """Lower `src.units[i0:i1]`, recording each unit's marks in `rec` (the main file's trace)."""
        units = src.units
        self.file = src.file
        self.base_dir = src.base_dir
        for i in range(i0, i1):
            unit = units[i]
            if rec is not None:
                rec.mark(i, self)
            node = unit.node
            if node is None:
                if rec is not None:
                    rec.anchors.append(None)
                continue
            self.base = unit.line
            self.anchor = Anchor(unit.line)
            self.damage = unit.damage
            t = type(node)
            if unit.key is not None and (t is S.ClassicNew or t is S.ObjectDecl or t is S.CurveDecl):
                anchor = self.cached_object(node, unit)
                if rec is not None:
                    rec.anchors.append(anchor)
                continue
            if rec is not None:
                rec.anchors.append(self.anchor)
                rec.others.append(i)
                if t is S.Include:
                    rec.include = True
            self.guarded(node)
            self.file = src.file  # an include lowered another file's units
            self.base_dir = src.base_dir

    def spliced(self, src: SourceFile, old: Trace) -> bool:
        """Lower a main file by its Splice with the last version: the unchanged units' objects and
        diagnostics are taken over from `old` (the moved ones' anchors set to their new lines),
        the units that are not object statements replayed for the state they leave (settings,
        cuts, constants), and only the new units lowered. False, having done nothing, where that
        does not apply: no splice against `old`, a statement other than an object's among the
        changed units (it could change what every later object means), or the cache `overgrown`
        (lowering unit by unit keeps only the entries it uses)."""
        sp = src.splice
        units = src.units
        n_new, n_old = len(units), len(old.units)
        if sp is None or sp.prev is not old.units:
            return False
        h, t, delta = sp.head, sp.tail, sp.lines
        if h + t > min(n_new, n_old) or overgrown(len(self.old_cache), n_new):
            return False
        others = old.others
        k_head = bisect_left(others, h)
        k_tail = bisect_left(others, n_old - t)
        if k_head != k_tail:
            return False
        for u in units[h : n_new - t]:
            if u.node is not None and (u.key is None or type(u.node) not in _OBJECT_NODES):
                return False
        d0 = len(self.diags)
        # the head, as it was, and the state its other statements leave
        oh = old.objs[h]
        self.objects = old.objects[:oh]
        self.diags.extend(old.unit_diags[: old.diags[h]])
        a_head = bisect_left(old.auto, oh)
        self.auto = old.auto[:a_head]
        count = self.auto_count
        for i in self.auto:
            k = self.objects[i].kind
            count[k] = count.get(k, 0) + 1
        for i in others[:k_head]:
            self.replay(src, i)
        # the new units; no cache entry whose objects stay in this version may be taken for them
        rec = _Marks(old.objs[:h], old.diags[:h], old.anchors[:h], others[:k_head], d0)
        self._live_from = (old.anchors[:h], old.anchors[n_old - t :])
        self.lower_units(src, h, n_new - t, rec)
        ot = old.objs[n_old - t]
        a_tail = bisect_left(old.auto, ot)
        # auto-named objects of a kind that came or went renumber the tail's of that kind
        renumber = _count_kinds(self.objects, self.auto[a_head:])
        for i in old.auto[a_head:a_tail]:
            k = old.objects[i].kind
            renumber[k] = renumber.get(k, 0) - 1
        renumber = {k: d for k, d in renumber.items() if d}
        if renumber and _named_in_diags(old, n_old - t, renumber):
            # a renumbered object's statement has a diagnostic, which may name it: lower again
            self._live_from, self._live = (old.anchors[:h],), None
            self.lower_units(src, n_new - t, n_new, rec)
            self._done_splice(rec.trace(units, self))
            self.kept = h
            return True
        # the tail, as it was, moved down by `delta` lines (and renumbered)
        base_obj = len(self.objects) - ot
        base_diag = len(self.diags) - d0 - old.diags[n_old - t]
        tail_objects = old.objects[ot:]
        tail_anchors = old.anchors[n_old - t :]
        moved = self.moved
        if delta:
            for a in tail_anchors:
                if a is not None:
                    a.line += delta
        if renumber:
            _renumber(tail_objects, [i - ot for i in old.auto[a_tail:]], renumber, delta, moved)
        if delta:
            for o in tail_objects:
                if id(o) not in moved:
                    moved[id(o)] = (o, delta, False)
        self.objects.extend(tail_objects)
        self.diags.extend(old.unit_diags[old.diags[n_old - t] :])
        self.auto.extend([i + base_obj for i in old.auto[a_tail:]])  # (auto_count is read by no one now)
        shift = n_new - n_old
        for i in others[k_tail:]:
            self.replay(src, i + shift)
        rec.objs.extend([x + base_obj for x in old.objs[n_old - t :]])
        rec.diags.extend([x + base_diag for x in old.diags[n_old - t :]])
        rec.anchors.extend(tail_anchors)
        rec.others.extend([i + shift for i in others[k_tail:]])
        self._done_splice(Trace(units, rec.objs, rec.diags, rec.anchors, rec.others, self.objects,
                                self.diags[d0:], self.auto))
        self.kept = h + t
        return True

    def _done_splice(self, trace: Trace | None) -> None:
        self.trace = trace
        self._live_from, self._live = None, None
        # the units taken over kept their entries in the old cache: the next version needs them all
        self.old_cache.update(self.new_cache)
        self.new_cache = self.old_cache

    def live(self) -> set[int]:
        """ids of the anchors a splice keeps in use (built on the first cache hit that needs it)."""
        if self._live is None:
            self._live = {id(a) for part in self._live_from or () for a in part if a is not None}
        return self._live

    def replay(self, src: SourceFile, i: int) -> None:
        """Lower an unchanged statement that is not an object's again, for the state it leaves;
        its diagnostics are the last version's, taken over already."""
        unit = src.units[i]
        assert unit.node is not None
        self.file = src.file
        self.base_dir = src.base_dir
        self.base = unit.line
        self.anchor = Anchor(unit.line)
        self.damage = unit.damage
        n = len(self.diags)
        self.guarded(unit.node)
        del self.diags[n:]

    def guarded(self, node: S.Statement) -> None:
        """Lower one statement; whatever goes wrong stays a diagnostic on that statement."""
        try:
            self.statement(node)
        except _Skip:
            pass
        except RecursionError:
            if type(node) is S.Let:
                self.constants[node.name] = None  # uses of it are not errors of their own
            self.err("E205", "expression nested too deeply", node.span)
        except Exception as exc:  # noqa: BLE001 - the front end never raises to its callers
            if os.environ.get("FDD_DEBUG"):
                raise
            self.err(
                "E101",
                f"internal error while compiling this statement ({type(exc).__name__}: {exc}); "
                "please report it",
                node.span,
            )

    def cached_object(self, node: S.Statement, unit: Unit) -> Anchor:
        """Lower an object statement, or reuse its objects and diagnostics from the last update.

        The key holds no line: a statement that only moved is reused as it is, its anchor set to
        its new line (its spans count from it: span.AnchoredSpan). Nor does it hold a classic
        statement's auto-name index: a classic object whose number changed (a classic line was
        inserted above it) is reused renamed, when its statement had no diagnostic (a message may
        name the object). `moved` records each moved or renamed object's original, for the checks'
        cache. The same statement text twice in one version is lowered again the second time (one
        anchor is one place).
        """
        n: int | None = None
        if type(node) is S.ClassicNew:
            gen = kinds.by_generator(node.generator)  # type: ignore[union-attr]
            kind = gen.name if gen is not None else ""
            n = self.auto_count.get(kind, 0) + 1
            key = (self.file, unit.key, None, kind)
        else:
            key = (self.file, unit.key, self.env)
        hit = None if key in self.new_cache else self.old_cache.get(key)
        if hit is not None and (hit[3] != n and hit[1]
                                or self._live_from is not None and id(hit[4]) in self.live()):
            hit = None
        if hit is None:
            n_obj, n_diag = len(self.objects), len(self.diags)
            self.guarded(node)
            self.lowered += 1
            hit = (tuple(self.objects[n_obj:]), tuple(self.diags[n_diag:]), unit.line, n, self.anchor)
        else:
            lines = unit.line - hit[4].line  # where its anchor is now (a splice may have moved it)
            renamed = hit[3] != n
            objs = hit[0]
            if lines or renamed:
                hit[4].line = unit.line
                copies = []
                taken: dict[str, int] = {}  # auto names this statement gave so far, by kind
                for o in objs:
                    c = o
                    if renamed and o.auto_named:
                        i = taken[o.kind] = taken.get(o.kind, 0) + 1
                        prefix = kinds.by_name(o.kind).prefix
                        c = cparse.replaced([c], [f"{prefix}_{self.auto_count.get(o.kind, 0) + i}"], _NAME)[0]
                    self.moved[id(c)] = (o, lines, renamed)
                    copies.append(c)
                objs = tuple(copies)
                hit = (objs, tuple(shifted(d, lines) for d in hit[1]), unit.line, n, hit[4])
            for o in objs:
                if o.auto_named:
                    self.auto_count[o.kind] = self.auto_count.get(o.kind, 0) + 1
                    self.auto.append(len(self.objects))
                self.objects.append(o)
            self.diags.extend(hit[1])
        self.new_cache[key] = hit
        return hit[4]

    def scene(self, source: str = "") -> ir.Scene:
        objects = self.objects
        if self.auto:
            objects = self._rename_auto(objects)
        s = self.settings
        kw: dict[str, Any] = {k: v for k, (v, _) in s.items() if k != "title"}
        if "size" in kw:
            kw["width"], kw["height"] = kw.pop("size")
        settings = ir.Settings(**kw, span=self.settings_span) if self.settings_span else ir.Settings(**kw)
        title = self.scene_title if self.scene_title is not None else self.header_title
        return ir.Scene(
            objects=tuple(objects), cuts=tuple(self.cuts), settings=settings, title=title, source=source
        )

    def _rename_auto(self, objects: list[ir.Object]) -> list[ir.Object]:
        """Auto names skip names the user gave explicitly, so `sphere_1` is never taken twice."""
        explicit = {o.name for o in objects if not o.auto_named}
        auto_re = _auto_re()
        if not any(auto_re.match(n) for n in explicit):
            return objects
        out = list(objects)
        counts: dict[str, int] = {}
        for i in self.auto:
            o = out[i]
            n = counts.get(o.kind, 0)
            while True:
                n += 1
                name = f"{kinds.by_name(o.kind).prefix}_{n}"
                if name not in explicit:
                    break
            counts[o.kind] = n
            if name != o.name:
                out[i] = replace(o, name=name)
        return out

    # ----------------------------------------------------------------- statements

    def statement(self, node: S.Statement) -> None:
        handler = _HANDLERS.get(type(node))
        if handler is not None:
            getattr(self, handler)(node)
        elif type(node) is S.Header and self.header_title is None:
            self.header_title = node.title  # type: ignore[union-attr]

    def let(self, node: S.Let) -> None:
        try:
            self.constants[node.name] = self.ev.value(node.value)
        except EvalError as x:
            self.constants[node.name] = None
            self.err(x.code, x.message, x.span)
        except Poisoned:
            self.constants[node.name] = None
        self.env = hash((self.env, "let", node.name, repr(self.constants[node.name])))

    def include(self, node: S.Include) -> None:
        path = os.path.normpath(os.path.join(self.base_dir, node.path))
        here = (self.file, self.base, self.base_dir, self.damage, self.anchor)
        if path in self.active:
            self.err("E402", f"include cycle: '{node.path}' is already being included", node.path_span)
            return
        if path in self.done:
            return  # included once already (a diamond, not a cycle): nothing to add
        if len(self.active) > MAX_INCLUDE_DEPTH:  # bounded, before the parser's recursion is
            self.err("E406", f"include refused: '{node.path}' would be nested more than "
                     f"{MAX_INCLUDE_DEPTH} includes deep", node.path_span)
            return
        if self.loader is None:
            self.err("E401", f"include file not found: '{node.path}'", node.path_span)
            return
        try:
            src = self.loader(path)
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            if isinstance(exc, SourceError) and exc.refused:
                self.err("E406", f"include refused: '{node.path}' {exc.reason}", node.path_span)
                return
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else "cannot be read"
            self.err("E401", f"include file not found: '{node.path}' ({reason})", node.path_span)
            return
        self.lower_file(src, path)
        self.file, self.base, self.base_dir, self.damage, self.anchor = here

    def cut(self, node: S.CutDecl) -> None:
        t = self.number(node.time)
        self.cuts.append(ir.Cut(t, ir.Ref(node.camera, self.span(node.camera_span)), self.span(node.span)))

    def dis_decl(self, node: S.DisDecl) -> None:
        out: list[ir.Displacement] = []
        try:
            for term in node.terms:
                out.extend(self.displacement(term, self.span(term.span)))
        except _Skip:
            self.displacements[node.name] = None
            self.env = hash((self.env, "dis", node.name, None))
            return
        self.displacements[node.name] = tuple(out)
        self.env = hash((self.env, "dis", node.name, repr(self.displacements[node.name])))

    # ----------------------------------------------------------------- scene settings

    def scene_block(self, node: S.SceneBlock) -> None:
        if self.settings_span is None:
            self.settings_span = self.span(node.span)
        for s in node.settings:
            try:
                if type(s) is S.Block:
                    self.scene_track(s)
                else:
                    self.setting(s)
            except _Skip:
                pass

    def scene_track(self, b: S.Block) -> None:
        """`ambient { at 0: (0.1, 0.1, 0.1) ... }`: a scene setting's parameter track."""
        old, span = self.settings.get("param_tracks", ((), self.span(b.span)))
        if any(t.param == b.param for t in old):
            raise self.fail("E204", f"a second '{b.param}' track (put all its states in one block)",
                            b.param_span)
        self.settings["param_tracks"] = ((*old, self.param_track(b)), span)

    def setting(self, s: S.Setting) -> None:
        key = s.key
        if key in self.settings:
            raise self.fail("E306", f"scene setting '{key}' given twice", s.key_span)
        v0 = s.values[0]
        value: Any
        if key in ("duration", "fps"):
            value = self.number(v0)
            if not value > 0:
                raise self.fail("E306", f"{key} must be positive, got {value:g}", v0.span)
        elif key in ("frames", "spp"):
            value = self.integer(v0, key, code="E306")
        elif key == "ambient":
            value = self.vector(v0)
        elif key == "cyclic":
            if v0.name not in ("true", "false"):
                raise self.fail("E306", f"cyclic takes true or false, got '{v0.name}'", v0.span)
            value = v0.name == "true"
        elif key == "shading":
            if v0.name not in ("phong", "wireframe"):
                raise self.fail("E306", f"shading is phong or wireframe, got '{v0.name}'", v0.span)
            value = v0.name
        elif key == "size":
            value = (self.integer(v0, "width", code="E306"), self.integer(s.values[1], "height", code="E306"))
        else:  # title
            self.scene_title = v0.name
            value = v0.name
        self.settings[key] = (value, self.span(s.span))

    # ----------------------------------------------------------------- classic objects

    def classic(self, node: S.ClassicNew) -> None:
        kind = kinds.by_generator(node.generator)
        if kind is None:
            known = kinds.generators()
            raise self.fail(
                "E201",
                f"unknown generator '{node.generator}'{hint(node.generator, known)} "
                f"(known: {', '.join(sorted(known))})",
                node.gen_span,
            )
        geometry = kind.build(self.classic_values(node, kind))
        track = self.states(node.states, at=True)
        n = self.auto_count.get(kind.name, 0) + 1
        self.auto_count[kind.name] = n
        self.auto.append(len(self.objects))
        self.objects.append(
            ir.Object(
                f"{kind.prefix}_{n}",
                geometry,
                None,
                track,
                (),
                node.generator,
                True,
                self.span(node.span),
                self.span(node.gen_span),
            )
        )

    def classic_values(self, node: S.ClassicNew, kind: kinds.Kind) -> dict[str, Any]:
        """The parameter values a classic generator's numbers give, by the kind's classic form."""
        form = kind.classic
        if isinstance(form, kinds.CountedPoints):
            return {form.param: self.counted_points(node, form)}
        assert isinstance(form, kinds.Positional)
        params = node.params
        for p in params:
            if p.group:
                raise self.fail(
                    "E205", f"{node.generator} takes plain numbers, not a '( ... )' group", p.span
                )
        names = form.names
        want = len(names)
        if len(params) != want:
            where = params[want].span if len(params) > want else node.gen_span
            if len(params) > want:
                where = S.join(params[want].span, params[-1].span)
            raise self.fail(
                "E204",
                f"{node.generator} takes {want} parameter{'s' if want != 1 else ''} "
                f"({' '.join(names) or 'none'}), got {len(params)}",
                where,
            )
        return {name: p.values[0].value for name, p in zip(names, params, strict=True)}

    def counted_points(self, node: S.ClassicNew, form: kinds.CountedPoints) -> tuple[ir.Vec3, ...]:
        """`N ( x y z ) ... ( x y z )`: a count, then that many points."""
        params = node.params
        g = node.generator
        if not params:
            raise self.fail(
                "E204", f"{g} takes the number of tips, then that many '( x y z )' points", node.gen_span
            )
        first = params[0]
        if first.group:
            raise self.fail("E205", f"{g}: the first parameter is the number of tips", first.span)
        tips = first.values[0].value
        if tips != int(tips) or tips < form.minimum:
            raise self.fail(
                "E205",
                f"{g}: the number of tips must be a whole number >= {form.minimum}, got {tips:g}",
                first.span,
            )
        points = params[1:]
        if len(points) != int(tips):
            where = S.join(first.span, points[-1].span) if points else first.span
            raise self.fail("E204", f"{g}: {int(tips)} tips announced, {len(points)} points given", where)
        pts: list[ir.Vec3] = []
        for p in points:
            if not p.group:
                raise self.fail("E205", f"{g}: a point is written '( x y z )'", p.span)
            if len(p.values) != 3:
                raise self.fail("E204", f"{g}: a point has 3 coordinates, got {len(p.values)}", p.span)
            pts.append((p.values[0].value, p.values[1].value, p.values[2].value))
        return tuple(pts)

    # ----------------------------------------------------------------- extended objects

    def object_decl(self, node: S.ObjectDecl) -> None:
        (kind,) = kinds.by_keyword(node.kind)  # the grammar admits only object keywords here
        words = kind.words()
        values: dict[str, Any] = {}
        given: set[str] = set()
        shorthand: list[S.Param] = []
        for p in node.params:
            try:
                if p.key in ("at", "rotate"):
                    if any(q.key == p.key for q in shorthand):
                        raise self.fail("E204", f"'{p.key}' given twice", p.key_span)
                    shorthand.append(p)
                    continue
                targets = words.get(p.key)
                if targets is None:
                    takes = ", ".join((*words, "at", "rotate"))
                    raise self.fail(
                        "E205", f"a {node.kind} has no parameter '{p.key}' (it takes {takes})", p.key_span
                    )
                if p.key in given:
                    raise self.fail("E204", f"'{p.key}' given twice", p.key_span)
                given.add(p.key)
                # the grammar gives each word as many values as it has parameters
                for param, e in zip(targets, p.values, strict=True):
                    values[param.name] = self.typed(param, e)
            except _Skip:
                pass
        geometry = kind.build(values)
        track, surface, params = self.blocks(node.blocks)
        if shorthand:
            st = self.shorthand_state(shorthand)
            if st is not None:
                track = _merge_shorthand(st, track)
        self.add_named(node.name, node.name_span, geometry, node.parent, track, surface, node.span, params)

    def typed(self, param: kinds.Param, e: S.Expr) -> Any:
        """An expression's value as the parameter's type takes it."""
        t = param.type
        if t == "number":
            return self.number(e)
        if t == "vector" or t == "color":
            return self.vector(e)
        if t == "integer":
            return self.integer(e, param.name)
        raise AssertionError(f"a {t} parameter has no expression form")  # pragma: no cover - kinds._validate

    def add_named(
        self,
        name: str,
        name_span: RSpan,
        geometry: ir.Geometry,
        parent: tuple[str, RSpan] | None,
        track: tuple,
        surface: tuple,
        span: RSpan,
        params: tuple[ir.ParamTrack, ...] = (),
    ) -> None:
        pref = ir.Ref(parent[0], self.span(parent[1])) if parent else None
        self.objects.append(
            ir.Object(
                name, geometry, pref, track, surface, None, False, self.span(span), self.span(name_span),
                params,
            )
        )

    def shorthand_state(self, params: list[S.Param]) -> ir.ATState | None:
        point: ir.Vec3 = (0.0, 0.0, 0.0)
        dis: tuple[ir.Displacement, ...] = ()
        first, last = params[0].span, params[-1].span
        pspan = None
        try:
            for p in params:
                if p.key == "at":
                    point = self.vector(p.values[0])
                    pspan = self.span(p.span)
                else:
                    axis = self.vector(p.values[0])
                    deg = self.number(p.values[1])
                    dis = (ir.Displacement("rotate", axis + (deg,), "", self.span(p.span)),)
        except _Skip:
            return None
        whole = self.span(S.join(first, last))
        return ir.ATState(0.0, 0.0, "C1", ir.PointPosition(point, pspan or whole), None, dis, 1.0, 1.0, whole)

    def curve_decl(self, node: S.CurveDecl) -> None:
        kind = kinds.by_shape(node.keyword, node.shape)
        if kind is None:
            shapes = kinds.curve_keywords()[node.keyword]
            raise self.fail(
                "E201",
                f"unknown {node.keyword} kind '{node.shape}'{hint(node.shape, shapes)} "
                f"(known: {', '.join(shapes)})",
                node.shape_span,
            )
        shape = node.shape
        names = {p.name for p in kind.params}
        with_tangents = "tangents" in names
        points: list[ir.Vec3] = []
        tangents: list[ir.Vec3] = []
        for cp in node.points:
            points.append(self.vector(cp.point))
            if with_tangents:
                if cp.tangent is None:
                    raise self.fail(
                        "E204", f"a {shape} point needs a tangent: '(x, y, z) tangent (dx, dy, dz)'", cp.span
                    )
                tangents.append(self.vector(cp.tangent))
            elif cp.tangent is not None:
                raise self.fail("E205", f"a {shape} point takes no tangent", cp.span)
        values: dict[str, Any] = {"points": tuple(points)}
        if with_tangents:
            values["tangents"] = tuple(tangents)
        need = 2
        if "degree" in names:
            degree = kind.param("degree").default
            if node.degree is not None:
                degree = self.integer(node.degree, "degree")
            values["degree"] = degree
            need = degree + 1
        elif node.degree is not None:
            raise self.fail("E205", f"a {shape} has no degree", node.degree.span)
        if len(points) < need:
            raise self.fail(
                "E204", f"a {shape} needs at least {need} points, got {len(points)}", node.name_span
            )
        if node.times is not None:  # the grammar gives `times` to chains only
            if len(node.times) != len(points) - 1:
                raise self.fail(
                    "E204",
                    f"a chain of {len(points)} points has {len(points) - 1} arcs, "
                    f"got {len(node.times)} times",
                    node.times_span or node.name_span,
                )
            values["times"] = tuple(self.number(t) for t in node.times)
        geometry = kind.build(values)
        track, surface, params = self.blocks(node.blocks)
        self.add_named(node.name, node.name_span, geometry, node.parent, track, surface, node.span, params)

    def blocks(self, blocks: tuple[S.Block, ...]) -> tuple[tuple, tuple, tuple[ir.ParamTrack, ...]]:
        """The AT states, surface states and parameter tracks of an object's blocks."""
        track: list[ir.ATState] = []
        surface: list[ir.SurfaceState] = []
        params: list[ir.ParamTrack] = []
        for b in blocks:
            if b.kind == "track":
                track.extend(self.states(b.states, at=True))
            elif b.kind == "surface":
                surface.extend(self.states(b.states, at=False))
            elif any(p.param == b.param for p in params):
                self.err("E204", f"a second '{b.param}' track (put all its states in one block)",
                         b.param_span)
            else:  # which parameters exist and may vary is checked on the IR (fdd_lang.param_checks)
                params.append(self.param_track(b))
        return tuple(track), tuple(surface), tuple(params)

    def param_track(self, b: S.Block) -> ir.ParamTrack:
        states = []
        for st in b.states:
            try:
                states.append(self.param_state(st))
            except _Skip:
                pass
        return ir.ParamTrack(b.param, tuple(states), self.span(b.span), self.span(b.param_span))

    def param_state(self, st: S.State) -> ir.ParamState:
        """`at TA [.. TB]: VALUE [C0|C1] [va X] [vb Y]`; the value's type is checked against the
        parameter's on the IR, so lowering takes a number or a vector as written."""
        ta = self.number(st.ta)
        tb = self.number(st.tb) if st.tb is not None else ta
        value: Any = None
        interp = "C1"
        va = vb = 1.0
        seen: set[str] = set()
        for item in st.items:
            t = type(item)
            try:
                if t is S.ValueItem:
                    value = self.value(item.value)
                elif t is S.InterpItem:
                    if item.text:  # "" was inserted by error recovery
                        interp = self.interpolation(item, seen)
                elif t is S.VelocityItem:
                    va, vb = self.velocity(item, seen, va, vb)
            except _Skip:
                pass
        if value is None:
            raise _Skip()  # the value failed to lower (its diagnostic is out) or recovery dropped it
        return ir.ParamState(ta, tb, value, interp, va, vb, self.span(st.span))  # type: ignore[arg-type]

    def velocity(self, item: S.VelocityItem, seen: set[str], va: float, vb: float) -> tuple[float, float]:
        """(va, vb) after a `va X` / `vb X` item of an AT or parameter state (E204 for a second one)."""
        self._once(item.which, seen, item.span)
        x = self.number(item.value)
        return (x, vb) if item.which == "va" else (va, x)

    def interpolation(self, item: S.InterpItem, seen: set[str]) -> str:
        """`C0`/`C1` of an AT or parameter state (E304 for any other, E204 for a second one)."""
        if item.text not in ("C0", "C1"):
            raise self.fail("E304", f"unknown interpolation '{item.text}' (only C0 and C1)", item.span)
        if "interpolation" in seen:
            self._once("interpolation", seen, item.span)
        seen.add("interpolation")
        return item.text

    # ----------------------------------------------------------------- states

    def states(self, states: tuple[S.State, ...], at: bool) -> tuple:
        out = []
        for st in states:
            try:
                out.append(self.at_state(st) if at else self.surface_state(st))
            except _Skip:
                pass
        return tuple(out)

    def at_state(self, st: S.State) -> ir.ATState:
        # the hot path of an extended scene: numbers and spans made inline (`number`, `span`)
        ta = st.ta
        ta = ta.value if type(ta) is _Num else self.number(ta)
        tb = st.tb
        tb = ta if tb is None else tb.value if type(tb) is _Num else self.number(tb)
        file, anchor = self.file, self.anchor
        interp = "C1"
        position = look = None
        dis: list[ir.Displacement] = []
        va = vb = 1.0
        seen: set[str] = set()
        for item in st.items:
            t = type(item)
            try:
                if t is S.DisItem:
                    dis.extend(self.displacement(item, anchored(file, anchor, item.span)))
                elif t is S.PosItem:
                    if "position" in seen:
                        self._once("position", seen, item.span)
                    seen.add("position")
                    value = item.value
                    if type(value) is S.Var and value.name not in self.constants:
                        position = ir.RefPosition(
                            ir.Ref(value.name, anchored(file, anchor, value.span)),
                            anchored(file, anchor, item.span),
                        )
                    else:
                        position = _POINT(self.vector(value), anchored(file, anchor, item.span))
                elif t is S.InterpItem:
                    if not item.text:
                        continue  # inserted by error recovery
                    interp = self.interpolation(item, seen)
                elif t is S.RefPosItem:
                    self._once("position", seen, item.span)
                    position = ir.RefPosition(
                        ir.Ref(item.name, self.span(item.name_span)), self.span(item.span)
                    )
                elif t is S.LookItem:
                    self._once("look-at", seen, item.span)
                    look = ir.LookAt(
                        ir.Ref(item.name, self.span(item.name_span)), item.manner, self.span(item.span)
                    )
                elif t is S.VelocityItem:
                    va, vb = self.velocity(item, seen, va, vb)
            except _Skip:
                pass
        return _ATSTATE(ta, tb, interp, position, look, tuple(dis), va, vb, anchored(file, anchor, st.span))

    def _once(self, what: str, seen: set[str], r: RSpan) -> None:
        if what in seen:
            raise self.fail("E204", f"a state takes one {what}, this is a second one", r)
        seen.add(what)

    def displacement(self, item: S.DisItem, where: Span) -> tuple[ir.Displacement, ...]:
        if item.args is None:
            if item.generator not in self.displacements:
                raise self.fail(
                    "E202",
                    f"unknown displacement '{item.generator}'"
                    f"{hint(item.generator, [*self.displacements, *kinds.DISPLACEMENTS])} (not a displacement"
                    " "
                    "defined above, nor wheel, salto, translation or rotate with arguments)",
                    item.gen_span,
                )
            defined = self.displacements[item.generator]
            if defined is None:
                raise _Skip()
            return tuple(replace(d, span=where) for d in defined)
        table = kinds.displacement_generators() if item.classic else kinds.DISPLACEMENTS
        gen = table.get(item.generator)
        if gen is None:
            known = ", ".join(sorted(table))
            raise self.fail(
                "E202",
                f"unknown displacement generator '{item.generator}'{hint(item.generator, table)} "
                f"(known: {known})",
                item.gen_span,
            )
        params = self.dis_params(item, gen)
        return (_DISPLACEMENT(gen.name, params, item.generator if item.classic else "", where),)

    def dis_params(self, item: S.DisItem, gen: kinds.DisplacementKind) -> tuple[float, ...]:
        args = item.args or ()
        flat = gen.flat_count
        if item.classic:
            if len(args) != flat:
                raise self.fail(
                    "E204", f"{item.generator} takes {flat} numbers ({_sig(gen)}), got {len(args)}", item.span
                )
            return tuple([a.value for a in args])  # type: ignore[union-attr]
        if len(args) == flat and flat != len(gen.signature):
            return tuple(self.number(a) for a in args)  # the flat classic form: wheel(0, 0, 1, 2)
        if len(args) != len(gen.signature):
            raise self.fail(
                "E204",
                f"{item.generator} takes {len(gen.signature)} arguments ({_sig(gen)}), got {len(args)}",
                item.span,
            )
        out: list[float] = []
        for s, a in zip(gen.signature, args, strict=True):
            t = type(a)
            if s == "v":
                if t is _Vector:  # `vector` inline for a literal (x, y, z)
                    x, y, z = a.items  # type: ignore[union-attr]
                    if type(x) is _Num and type(y) is _Num and type(z) is _Num:
                        out += (x.value, y.value, z.value)
                        continue
                out.extend(self.vector(a))
            else:
                out.append(a.value if t is _Num else self.number(a))  # type: ignore[union-attr]
        return tuple(out)

    def surface_state(self, st: S.State) -> ir.SurfaceState:
        ta = self.number(st.ta)
        tb = self.number(st.tb) if st.tb is not None else ta
        f: dict[str, Any] = {}
        kind = "color"
        kind_item: S.SurfItem | None = None
        interp = "C0"
        seen: set[str] = set()
        for item in st.items:
            try:
                key = item.key
                if key == "C0" or key == "C1" or _INTERP_RE.match(key) or key == "":
                    if key in ("C0", "C1"):
                        interp = key
                    elif key:
                        raise self.fail("E304", f"unknown interpolation '{key}' (only C0 and C1)", item.span)
                    continue
                if key in seen:
                    raise self.fail("E204", f"'{key}' given twice in one surface state", item.key_span)
                seen.add(key)
                if key in ("color", "texture", "picture"):
                    if kind_item is not None and kind_item.key != key:
                        raise self.fail(
                            "E205",
                            f"a surface state is a color, a texture or a picture, not both "
                            f"'{kind_item.key}' and '{key}'",
                            item.key_span,
                        )
                    kind_item = item
                    kind = key
                    if key == "texture":
                        if item.value not in kinds.TEXTURES:
                            raise self.fail(
                                "E203",
                                f"unknown texture '{item.value}'{hint(str(item.value), kinds.TEXTURES)} "
                                f"(known: {', '.join(kinds.TEXTURES)})",
                                item.value_span,
                            )
                        f["texture"] = item.value
                    elif key == "picture":
                        f["picture"] = os.path.abspath(os.path.join(self.base_dir, str(item.value)))
                        if self.picture_check is not None:
                            try:
                                self.picture_check(f["picture"])
                            except SourceError as exc:
                                raise self.fail("E406", f"picture refused: '{item.value}' {exc.reason}",
                                                item.value_span) from None
                    continue
                if key in ("diffuse", "specular", "emission"):
                    f[key] = self.vector(item.value)
                else:  # exponent, scale
                    f[key] = self.number(item.value)
            except _Skip:
                pass
        return ir.SurfaceState(ta, tb, interp, kind, span=self.span(st.span), **f)  # type: ignore[arg-type]


def _sig(gen: kinds.DisplacementKind) -> str:
    return ", ".join(f"{p.name}{' (x, y, z)' if p.type == 'vector' else ''}" for p in gen.params)


def _merge_shorthand(st: ir.ATState, track: tuple[ir.ATState, ...]) -> tuple[ir.ATState, ...]:
    """`at`/`rotate` in an object's header: the state at time 0, merged into a first track state at 0
    that has no position of its own (so `camera c at P { track { at 0: l x target } }` is one state)."""
    if track and track[0].ta == 0.0 and track[0].position is None:
        first = track[0]
        merged = replace(first, position=st.position, displacements=st.displacements + first.displacements)
        return (merged,) + track[1:]
    return (st,) + track


_INTERP_RE = re.compile(r"C[0-9]+\Z")
_Num = S.Num
_Vector = S.Vector
_AUTO: list = [-1, None]  # (kind table generation, pattern)


def _auto_re() -> re.Pattern:
    """Names of the form PREFIX_N for the prefixes of the kinds with a classic generator."""
    if _AUTO[0] != kinds.generation:
        prefixes = sorted({k.prefix for k in kinds.KINDS.values() if k.generator is not None})
        _AUTO[:] = [kinds.generation, re.compile("(" + "|".join(map(re.escape, prefixes)) + r")_[0-9]+\Z")]
    return _AUTO[1]


class _Marks:
    """A Trace being recorded, unit by unit."""

    __slots__ = ("anchors", "d0", "diags", "include", "objs", "others")

    def __init__(self, objs: list[int], diags: list[int], anchors: list[Anchor | None], others: list[int],
                 d0: int) -> None:
        self.objs, self.diags, self.anchors, self.others = objs, diags, anchors, others
        self.d0 = d0  # where the units' diagnostics begin in Lowering.diags
        self.include = False

    def mark(self, i: int, low: Lowering) -> None:
        self.objs.append(len(low.objects))
        self.diags.append(len(low.diags) - self.d0)

    def trace(self, units: list[Unit], low: Lowering) -> Trace | None:
        """The finished trace; None for a file with an include (its objects are not its units')."""
        if self.include:
            return None
        self.objs.append(len(low.objects))
        self.diags.append(len(low.diags) - self.d0)
        return Trace(units, self.objs, self.diags, self.anchors, self.others, low.objects,
                     low.diags[self.d0 :], low.auto)


def _renumber(objects: list[ir.Object], auto: list[int], renumber: dict[str, int], delta: int,
              moved: dict[int, tuple[ir.Object, int, bool]]) -> None:
    """Rename in place the auto-named `objects[j]` (j in `auto`) of each kind in `renumber`, their
    numbers moved by its count, and record each copy in `moved`. Before `Lowering.scene` makes
    them unique, the n-th auto-named object of a kind is named PREFIX_n (lowering counts them in
    order, and every splice keeps that), so a kind's objects below an edit have consecutive
    numbers: their new names are made in one go, not parsed one by one."""
    by_kind: dict[str, list[int]] = {}
    for j in auto:
        k = objects[j].geometry.kind
        if k in renumber:
            by_kind.setdefault(k, []).append(j)
    for k, js in by_kind.items():
        olds = [objects[j] for j in js]
        stem, _, number = olds[0].name.rpartition("_")
        start = int(number) + renumber[k]
        if olds[-1].name != f"{stem}_{int(number) + len(js) - 1}":
            raise AssertionError(f"auto names of kind {k} are not consecutive")  # lowering's invariant
        copies = cparse.replaced(olds, [f"{stem}_{n}" for n in range(start, start + len(js))], _NAME)
        for j, c in zip(js, copies, strict=True):
            objects[j] = c
        moved.update(zip(map(id, copies), zip(olds, repeat(delta), repeat(True)), strict=True))


def _count_kinds(objects: list[ir.Object], auto: list[int]) -> dict[str, int]:
    out: dict[str, int] = {}
    for i in auto:
        k = objects[i].kind
        out[k] = out.get(k, 0) + 1
    return out


def _named_in_diags(old: Trace, u0: int, renumber: dict[str, int]) -> bool:
    """Whether a unit from `u0` on that has lowering diagnostics made an auto-named object of a
    kind in `renumber`."""
    marks, objs, objects = old.diags, old.objs, old.objects
    if marks[u0] == marks[-1]:
        return False
    for j in range(u0, len(old.units)):
        if marks[j + 1] != marks[j]:
            for o in objects[objs[j] : objs[j + 1]]:
                if o.auto_named and o.kind in renumber:
                    return True
    return False


#: Statement type -> the lowering method for it (a header only sets the title).
_HANDLERS: dict[type, str] = {
    S.ClassicNew: "classic", S.ObjectDecl: "object_decl", S.CurveDecl: "curve_decl", S.Let: "let",
    S.DisDecl: "dis_decl", S.CutDecl: "cut", S.SceneBlock: "scene_block", S.Include: "include",
}
