"""Semantic checks over a lowered scene: names, kinds, causality, tracks, values, files, warnings.

The parser and lowering (E1xx, E201-E206, E304, E306, E401, E402) keep mistakes in the IR; this
module finds the rest. Each mistake gives one diagnostic at the narrowest span the IR holds
(docs/diagnostics.md lists every code, its rule and its range). Everything is one pass or a sort
over objects and states, so a 10,000-line scene is checked in a few tens of milliseconds
(benchmarks/bench_checks.py); nothing here is quadratic.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from fdd_lang import graph, ir, kinds, param_checks
from fdd_lang.diagnostics import Diagnostic, Related, error, warning
from fdd_lang.native import cparse
from fdd_lang.span import NO_SPAN, Span, shift_span

__all__ = ["VELOCITY_RANGE", "CheckCache", "check_scene"]

#: va/vb inside this range keep the time warp between two states monotonic whatever the
#: neighbour's velocity (Fritsch-Carlson); outside it the warp can run backwards.
VELOCITY_RANGE = (0.0, 3.0)

#: A direction whose sine with the parent's z axis is below this counts as vertical (W502): the
#: engine's threshold for replacing (2.17) (fdd_engine.time.positioning._VERTICAL).
_VERTICAL_SINE = 1e-6

_isfinite = math.isfinite


def check_scene(scene: ir.Scene, cache: CheckCache | None = None) -> list[Diagnostic]:
    """All semantic diagnostics of a lowered scene, sorted by file and position.

    With a `cache` (one per document, kept across its versions) the per-object checks of an object
    seen in the last call, or moved from one (`CheckCache.moved`), are reused instead of re-run;
    the result is the same as without it.
    """
    c = _Checker(scene, cache if cache is not None else CheckCache())
    c.run()
    return sorted(c.out, key=lambda d: (d.span.file, d.span.start, d.span.end, d.code, d.message))


def shift_diagnostic(d: Diagnostic, lines: int) -> Diagnostic:
    """`d` for text moved down by `lines` (its message must not name a position)."""
    if lines == 0:
        return d
    related = tuple((shift_span(s, lines), what) for s, what in d.related) if d.related else ()
    return Diagnostic(d.severity, d.code, d.message, shift_span(d.span, lines), related)


@dataclass(slots=True)
class _Local:
    """What the object checks found for one object: a pure function of the object and `duration`."""

    obj: ir.Object  # held so that its id, the cache key, is not reused while the entry lives
    duration: float | None
    diags: list[Diagnostic]
    positional: bool  # a message names a line (E302/E303): a moved copy is checked again
    names: tuple[str, ...]  # the names the object refers to (parent, then per state p, l)
    is_key: bool
    pictures: bool  # has picture surface states: their files are looked up on every check


_LOCAL_OBJ = _Local.__dict__["obj"]  # the slot an entry for a renamed copy differs in (cparse.replaced)


@dataclass(slots=True)
class _Refs:
    """What the reference checks found for one object, and the declarations its names resolved to."""

    obj: ir.Object
    targets: tuple[ir.Object | str | None, ...]  # per name: its first declaration, else the did-you-mean hint
    diags: list[Diagnostic]
    deps: list[str]  # resolved targets in order (the causality graph's edges)
    used: list[str]  # targets other than the object itself (for W504)
    positional: bool


class CheckCache:
    """Per-object check results of one document, kept from one version to the next.

    An object's *object checks* (`_Checker.object_checks`) read only the object and the scene's
    duration, so their results are reused while the same object (identity: lowering reuses the
    objects of unchanged statements) is in the scene. Its *reference checks* read the objects its
    names resolve to as well, so they are reused while those resolve to the same declarations.
    `moved` maps id(object) -> (the object of the last version it is a copy of, or itself, lines
    it moved down, renamed): lowering fills it for statements that only moved (their objects are
    reused as they are: their spans move with their statement's anchor, span.AnchoredSpan), and
    their results are reused, shifted where a span is plain; a result whose message names a line
    is computed again. A renamed copy (a classic auto name whose number changed) reuses only an
    empty result: an object check may name the object in its messages, and must not read the name
    otherwise.
    An acyclic causality graph (its objects with an edge) is not searched again while it is
    equal. Everything else (names, cuts, settings, unused keys, picture files) is re-checked on
    every call: one pass, cheap.
    """

    def __init__(self) -> None:
        self.local: dict[int, _Local] = {}
        self.refs: dict[int, _Refs] = {}
        self.moved: dict[int, tuple[ir.Object, int, bool]] = {}
        self.checked = 0  # objects whose object checks ran (not reused) in the last call
        #: the last causality graphs (only the objects with an edge) while they had no cycle
        self.parents: tuple[dict[str, list[str]], list[list[str]]] | None = None
        self.deps: tuple[dict[str, list[str]], list[list[str]]] | None = None


# --------------------------------------------------------------------------- helpers


def _site(*spans: Span) -> Span:
    """The first real span: hand-built or synthesized IR may lack the narrower ones."""
    for s in spans:
        if s.file or s != NO_SPAN:
            return s
    return NO_SPAN


def _where(span: Span, here: Span) -> str:
    """'line N' (1-based, for people), with the file when it is not the one being reported."""
    if span == NO_SPAN:
        return "elsewhere"
    if span.file and span.file != here.file:
        return f"{span.file}:{span.start.line + 1}"
    if span.start.line == here.start.line:
        return f"line {span.start.line + 1}, column {span.start.character + 1}"
    return f"line {span.start.line + 1}"


def _num(x: float) -> str:
    return f"{x:g}"


def _finite(values: Sequence[float]) -> bool:
    """All finite. A finite sum says so at once (inf - inf and NaN are NaN, which equals nothing); a
    sum that overflowed, or any other, is read value by value."""
    total = sum(values)
    return total - total == 0.0 or all(map(_isfinite, values))


def _finite_vecs(vecs: Iterable[Sequence[float]]) -> bool:
    return all(all(map(_isfinite, v)) for v in vecs)


@dataclass(slots=True)
class _StaticPoint:
    """A point known for all time in the CS of `frame` (an object name, or None for the world)."""

    frame: str | None
    point: tuple[float, float, float]


# --------------------------------------------------------------------------- the checker

Where = tuple[Span, ...]
"""Candidate spans, narrowest first; only resolved (by `_site`) when something is reported."""


class _Checker:
    def __init__(self, scene: ir.Scene, cache: CheckCache) -> None:
        self.scene = scene
        self.cache = cache
        self.out: list[Diagnostic] = []
        self.first = graph.declared(scene)
        self._lower: dict[str, str] | None = None
        self.positional = False  # set by `where`: the message being built names a position
        self.used: set[str] = set()
        self.pictures: dict[str, bool] = {}
        #: name -> names it depends on (first declarations, defined targets), filled by `run`; a
        #: name that depends on none has no entry
        self.deps: dict[str, list[str]] = {}
        self.static: dict[str, _StaticPoint | None] = {}
        self.translating: dict[str, bool] = {}
        self.duration = scene.settings.duration
        if self.duration is not None and not (_isfinite(self.duration) and self.duration > 0):
            self.duration = None  # reported as E404/E405; no W503 against a meaningless end

    def err(self, code: str, message: str, where: Where, related: Related = ()) -> None:
        self.out.append(error(code, message, _site(*where), related))

    def warn(self, code: str, message: str, where: Where) -> None:
        self.out.append(warning(code, message, _site(*where)))

    @property
    def lower(self) -> dict[str, str]:
        """Lower-cased name -> declared name, for did-you-mean hints (built when first needed)."""
        if self._lower is None:
            self._lower = {n.lower(): n for n in self.first}
        return self._lower

    def where(self, span: Span, here: Span) -> str:
        """`_where` for a message; marks the diagnostic being built as naming a position."""
        self.positional = True
        return _where(span, here)

    def run(self) -> None:
        cache = self.cache
        old_local, old_refs = cache.local, cache.refs
        new_local: dict[int, _Local] = {}
        new_refs: dict[int, _Refs] = {}
        keys: set[str] = set()
        out = self.out
        used = self.used
        seen: set[str] = set()
        moved = cache.moved
        duration = self.duration
        cache.checked = 0
        renamed_ids: list[int] = []
        renamed_objs: list[ir.Object] = []
        renamed_from: list[_Local] = []
        for obj in self.scene.objects:
            # the common case inline: an object of the last version, its results reused as they are
            i = id(obj)
            loc = old_local.get(i)
            if loc is not None and loc.obj is obj and loc.duration == duration and i not in new_local \
                    and not (loc.positional and i in moved and moved[i][1]):
                new_local[i] = loc
            elif loc is None and (m := moved.get(i)) is not None and m[2] and i not in new_local \
                    and (src := old_local.get(id(m[0]))) is not None and src.obj is m[0] \
                    and not src.diags and not src.positional and src.duration == duration:
                # a renamed copy (a classic auto name renumbered) of an object without findings:
                # its entry is the original's for `obj` (made below, all at once)
                loc = src
                renamed_ids.append(i)
                renamed_objs.append(obj)
                renamed_from.append(src)
            else:
                loc = self.local_results(obj, old_local, new_local)
            if loc.diags:
                out.extend(loc.diags)
            if loc.pictures:
                self.check_pictures(obj)
            # Only a name's first declaration takes part in the graph (later ones are E211).
            name = obj.name
            is_first = name not in seen  # not `first[name] is obj`: one object may be listed twice
            if is_first:
                seen.add(name)
            else:
                self.duplicate(obj)
            if is_first and loc.is_key:
                keys.add(name)
            if loc.names:
                refs = self.reference_results(obj, loc.names, old_refs, new_refs)
                out.extend(refs.diags)
                used.update(refs.used)
                if is_first and refs.deps:
                    self.deps[name] = refs.deps
        if renamed_ids:
            copies = cparse.replaced(renamed_from, renamed_objs, _LOCAL_OBJ)
            new_local.update(zip(renamed_ids, copies, strict=True))
        cache.local, cache.refs, cache.moved = new_local, new_refs, {}
        param_checks.check_scene_param_tracks(self, self.scene.settings, VELOCITY_RANGE)
        self.check_cuts()
        self.check_causality()
        self.check_settings()
        self.check_unused_keys(keys)

    # ----------------------------------------------------------------- per-object caching

    def local_results(self, obj: ir.Object, old: dict[int, _Local], new: dict[int, _Local]) -> _Local:
        """The object checks of `obj`: reused, shifted from the copy it moved from, or run."""
        i = id(obj)
        hit = new.get(i) or old.get(i)
        moved = self.cache.moved.get(i)
        if (hit is not None and hit.obj is obj and hit.duration == self.duration
                and not (hit.positional and moved is not None and moved[1])):
            new[i] = hit
            return hit
        if moved is not None:
            src, lines, renamed = moved
            j = id(src)
            hit = new.get(j) or old.get(j)
            if (hit is not None and hit.obj is src and not hit.positional and hit.duration == self.duration
                    and not (renamed and hit.diags)):
                loc = _Local(obj, hit.duration, [shift_diagnostic(d, lines) for d in hit.diags], False,
                             hit.names, hit.is_key, hit.pictures)
                new[i] = loc
                return loc
        n = len(self.out)
        self.positional = False
        self.cache.checked += 1
        self.object_checks(obj)
        diags = self.out[n:]
        del self.out[n:]
        loc = _Local(obj, self.duration, diags, self.positional, _names(obj),
                     kinds.by_name(obj.geometry.kind).key,
                     any(st.kind == "picture" and st.picture for st in obj.surface))
        new[i] = loc
        return loc

    def reference_results(self, obj: ir.Object, names: tuple[str, ...], old: dict[int, _Refs],
                          new: dict[int, _Refs]) -> _Refs:
        """The reference checks of `obj`: reused while its names resolve to the same declarations."""
        first = self.first
        targets = tuple(first.get(n) or self.lower.get(n.lower()) for n in names)
        i = id(obj)
        hit = new.get(i) or old.get(i)
        moved = self.cache.moved.get(i)
        if (hit is not None and hit.obj is obj and _same(hit.targets, targets)
                and not (hit.positional and moved is not None and moved[1])):
            new[i] = hit
            return hit
        if moved is not None and not moved[2]:  # renamed: `used` compares names with its own
            src, lines, _ = moved
            j = id(src)
            hit = new.get(j) or old.get(j)
            if hit is not None and hit.obj is src and not hit.positional and _same(hit.targets, targets):
                refs = _Refs(obj, targets, [shift_diagnostic(d, lines) for d in hit.diags], hit.deps,
                             hit.used, False)
                new[i] = refs
                return refs
        n = len(self.out)
        self.positional = False
        deps: list[str] = []
        used: set[str] = set()
        saved, self.used = self.used, used
        try:
            self.reference_checks(obj, deps)
        finally:
            self.used = saved
        diags = self.out[n:]
        del self.out[n:]
        refs = _Refs(obj, targets, diags, deps, sorted(used), self.positional)
        new[i] = refs
        return refs

    def object_checks(self, obj: ir.Object) -> None:
        """Every check that reads only `obj` (and the scene's duration): its results are cached per
        object (CheckCache). A new check of one object's own values is one more call here; it may
        put the object's name into messages but must not decide anything by it, and a message that
        names a line must be built with `self.where`."""
        self.check_geometry(obj)
        if obj.track:
            self.check_at_values(obj)
        if obj.surface:
            self.check_surface_track(obj)
        if obj.param_tracks:
            param_checks.check_object_param_tracks(self, obj, VELOCITY_RANGE)

    def reference_checks(self, obj: ir.Object, deps: list[str]) -> None:
        """Every check that reads the objects `obj` names (`_names`, resolved through `first`):
        cached per object and the declarations those names resolve to."""
        self.check_parent(obj, deps)
        if obj.track:
            self.check_at_references(obj, deps)

    # ----------------------------------------------------------------- names and kinds

    def duplicate(self, obj: ir.Object) -> None:
        """E211 for a later declaration of a name."""
        orig = self.first[obj.name]
        here = _site(obj.name_span, obj.span)
        there = _site(orig.name_span, orig.span)
        self.err("E211", f"duplicate name '{obj.name}': first declared at {self.where(there, here)}",
                 (here,), ((there, f"'{obj.name}' first declared here"),))

    def resolve(self, ref: ir.Ref, where: Where) -> ir.Object | None:
        """The first declaration `ref` names, or None after reporting E210."""
        obj = self.first.get(ref.name)
        if obj is None:
            hint = self.lower.get(ref.name.lower())
            extra = f" (did you mean '{hint}'?)" if hint is not None else ""
            self.err("E210", f"undefined object name '{ref.name}'{extra}", (ref.span, *where))
        return obj

    def check_parent(self, obj: ir.Object, deps: list[str]) -> None:
        if obj.parent is not None:
            target = self.resolve(obj.parent, (obj.span,))
            if target is not None:
                deps.append(target.name)
                if target.name != obj.name:
                    self.used.add(target.name)

    def check_key_derivative(self, obj: ir.Object, st: ir.ATState, la: ir.LookAt, target: ir.Object) -> None:
        self.err("E212", f"'l {target.name} derivative' needs something that moves along a path, but "
                 f"'{target.name}' is a key (a fixed position); use 'l {target.name} target' to aim at "
                 "it, or follow a curve", (la.target.span, la.span, st.span, obj.span))

    def check_cuts(self) -> None:
        for cut in self.scene.cuts:
            if not _isfinite(cut.time):
                self.err("E405", f"cut time is not finite ({cut.time})", (cut.span, cut.camera.span))
            target = self.resolve(cut.camera, (cut.span,))
            if target is None:
                continue
            self.used.add(target.name)
            if not kinds.by_name(target.kind).camera:
                self.err("E212", f"a cut needs a camera but '{target.name}' is a {target.kind}",
                         (cut.camera.span, cut.span))

    # ----------------------------------------------------------------- causality

    def check_causality(self) -> None:
        """E213 for parenting cycles, E214 for cycles through positioning or aiming."""
        first = self.first
        # only objects with an edge can be on a cycle; the declaration order only decides where a
        # cycle's report starts, so a result without cycles is reused whatever the order
        parents = {n: [o.parent.name] for n, o in first.items()
                   if o.parent is not None and o.parent.name in first}
        in_parent_cycle: set[str] = set()
        cache = self.cache
        hit = cache.parents
        if hit is not None and not hit[1] and hit[0] == parents:
            parent_cycles = hit[1]
        else:
            parent_cycles = graph.find_cycles(parents, list(first))
            cache.parents = (parents, parent_cycles)
        for cyc in parent_cycles:
            in_parent_cycle.update(cyc)
            closer = first[cyc[0]]
            assert closer.parent is not None
            chain = " -> ".join([*cyc, cyc[0]])
            msg = (f"'{cyc[0]}' is its own parent" if len(cyc) == 1
                   else f"cycle in parenting: {chain} (each is a child of the next)")
            rel = tuple((_site(first[n].parent.span, first[n].span), f"'{n}' is a child of "  # type: ignore[union-attr]
                         f"'{first[n].parent.name}'") for n in cyc[1:])  # type: ignore[union-attr]
            self.err("E213", msg, (closer.parent.span, closer.span), rel)

        deps = self.deps
        # Parent edges of a parenting cycle are reported already; the rest can still tangle.
        for n in in_parent_cycle:
            deps[n] = [e.target for e in graph.object_edges(first[n])
                       if e.relation != "child of" and e.target in first]
        got = cache.deps
        if got is not None and not got[1] and got[0] == deps:
            dep_cycles = got[1]
        else:
            dep_cycles = graph.find_cycles(deps, list(first))
            cache.deps = ({n: list(d) for n, d in deps.items()}, dep_cycles)
        for cyc in dep_cycles:
            steps = [self.edge(cyc[i], cyc[(i + 1) % len(cyc)], in_parent_cycle) for i in range(len(cyc))]
            closing = steps[0]
            if len(cyc) == 1:
                verb = "positions itself" if closing.relation == "positioned by" else "aims at itself"
                msg = f"'{cyc[0]}' {verb}: an object cannot depend on its own position"
            else:
                story = ", ".join(f"'{s.source}' {s.relation} '{s.target}'" for s in steps)
                msg = f"causality cycle: {story}; '{cyc[0]}' would need its own position first"
            rel = tuple((_site(s.ref.span, first[s.source].span), f"'{s.source}' {s.relation} '{s.target}'")
                        for s in steps[1:])
            self.err("E214", msg, (closing.ref.span, first[cyc[0]].span), rel)

    def edge(self, source: str, target: str, skip_parent: set[str]) -> graph.Edge:
        """The first reference that makes `source` depend on `target` (only looked up for cycles)."""
        for e in graph.object_edges(self.first[source]):
            if e.target == target and not (e.relation == "child of" and source in skip_parent):
                return e
        raise AssertionError(f"no edge {source} -> {target}")  # pragma: no cover

    # ----------------------------------------------------------------- geometry and values

    def check_geometry(self, obj: ir.Object) -> None:
        """Each parameter's validator from the kind table, then the kind's checks across parameters."""
        g = obj.geometry
        kind = kinds.by_name(g.kind)
        for name, validate, what in kind.validators:
            bad = validate(getattr(g, name))
            if bad is not None:
                self.err(bad[0], f"{what} of '{obj.name}' {bad[1]}", (obj.name_span, obj.span))
        if kind.check is not None:
            for code, message in kind.check(g, obj.name):
                self.err(code, message, (obj.name_span, obj.span))

    def check_colour(self, colour: Sequence[float], what: str, at: Where, owner: str = "") -> None:
        if len(colour) == 3 and colour[0] >= 0 and colour[1] >= 0 and colour[2] >= 0 and (
                colour[0] + colour[1] + colour[2] < math.inf):  # NaN fails every comparison
            return
        what = f"{what} of '{owner}'" if owner else what
        if not _finite(colour):
            self.err("E405", f"{what} is not finite {tuple(colour)}", at)
        elif any(c < 0 for c in colour):
            self.err("E404", f"{what} must not be negative, got ({', '.join(map(_num, colour))})", at)

    # ----------------------------------------------------------------- tracks

    def check_times(self, obj: ir.Object, states: Sequence[ir.ATState | ir.SurfaceState],
                    what: str) -> None:
        """E405, E301, E303, E302 and W503 for one track (AT or surface)."""
        valid: list[tuple[float, float, int, ir.ATState | ir.SurfaceState]] = []
        prev: ir.ATState | ir.SurfaceState | None = None
        duration = self.duration
        for i, st in enumerate(states):
            ta, tb = st.ta, st.tb
            if not (_isfinite(ta) and _isfinite(tb)):
                self.err("E405", f"{what} time is not finite ({ta}, {tb})", (st.span, obj.span))
                continue
            if ta > tb:
                self.err("E301", f"{what} starts at {_num(ta)} after it ends at {_num(tb)}",
                         (st.span, obj.span))
                continue
            if prev is not None and ta < prev.ta:
                here = _site(st.span, obj.span)
                there = _site(prev.span, obj.span)
                self.err("E303", f"{what}s of '{obj.name}' are not sorted by time: this one starts at "
                         f"{_num(ta)}, before the one at {self.where(there, here)} "
                         f"(starts at {_num(prev.ta)})", (here,), ((there, f"the {what} before it"),))
            if duration is not None and ta > duration:
                self.warn("W503", f"{what} starts at {_num(ta)}, after the scene's end "
                          f"(duration {_num(duration)}): it is never shown", (st.span, obj.span))
            prev = st
            valid.append((ta, tb, i, st))
        if len(valid) < 2:
            return
        # Overlaps in time order, against the state that reaches furthest so far.
        valid.sort(key=lambda v: v[:3])
        h_ta, h_tb, _, holder = valid[0]
        for ta, tb, _, st in valid[1:]:
            if ta < h_tb or (ta == h_tb and (ta == tb or h_ta == h_tb)):
                here = _site(st.span, obj.span)
                there = _site(holder.span, obj.span)
                self.err("E302", f"{what} [{_num(ta)}, {_num(tb)}] overlaps the {what} "
                         f"[{_num(h_ta)}, {_num(h_tb)}] at {self.where(there, here)}",
                         (here,), ((there, f"the earlier {what} [{_num(h_ta)}, {_num(h_tb)}]"),))
            if tb > h_tb:
                h_ta, h_tb, holder = ta, tb, st

    def check_at_values(self, obj: ir.Object) -> None:
        """Times (check_times), velocities (E305), values (E404, E405) of the AT track, one pass."""
        self.check_times(obj, obj.track, "state")
        lo, hi = VELOCITY_RANGE
        for st in obj.track:
            va, vb = st.va, st.vb
            if not (lo <= va <= hi and lo <= vb <= hi):  # NaN fails every comparison
                self.check_velocity(obj, st)
            pos = st.position
            if pos is not None and pos.__class__ is not ir.RefPosition:
                point = pos.point  # type: ignore[union-attr]
                total = sum(point)  # _finite's first test, inline: a finite sum needs no call
                if total - total != 0.0 and not _finite(point):
                    self.err("E405", f"position is not finite {point}", (pos.span, st.span, obj.span))
            for d in st.displacements:
                params = d.params
                total = sum(params)
                if (total - total != 0.0 and not _finite(params)) or (
                        len(params) >= 3 and d.kind != "translation"
                        and not (params[0] or params[1] or params[2])):
                    self.check_displacement(obj, st, d)

    def check_at_references(self, obj: ir.Object, deps: list[str]) -> None:
        """The AT track's references: E210, E212 and W502, and the causality graph's edges."""
        name = obj.name
        first = self.first
        used = self.used
        for st in obj.track:
            pos = st.position
            if pos is not None and pos.__class__ is ir.RefPosition:
                target = first.get(pos.target.name)  # type: ignore[union-attr]
                if target is None:
                    self.resolve(pos.target, (pos.span, st.span, obj.span))  # type: ignore[union-attr]
                else:
                    deps.append(target.name)
                    if target.name != name:
                        used.add(target.name)
            la = st.look_at
            if la is not None:
                target = first.get(la.target.name)
                if target is None:
                    self.resolve(la.target, (la.span, st.span, obj.span))
                    continue
                deps.append(target.name)
                if la.manner == "derivative" and kinds.by_name(target.geometry.kind).key:
                    self.check_key_derivative(obj, st, la, target)
                    if target.name != name:
                        used.add(target.name)
                elif target.name != name:
                    used.add(target.name)
                    self.check_vertical(obj, st, la, target)

    def check_velocity(self, obj: ir.Object, st: ir.ATState) -> None:
        lo, hi = VELOCITY_RANGE
        va, vb = st.va, st.vb
        if not (_isfinite(va) and _isfinite(vb)):
            self.err("E405", f"state velocity is not finite (va {va}, vb {vb})", (st.span, obj.span))
            return
        bad = [f"{n} {_num(v)}" for n, v in (("va", va), ("vb", vb)) if not lo <= v <= hi]
        self.err("E305", f"state velocity {' and '.join(bad)} is outside "
                 f"[{_num(lo)}, {_num(hi)}]: time could run backwards between states", (st.span, obj.span))

    def check_displacement(self, obj: ir.Object, st: ir.ATState, d: ir.Displacement) -> None:
        params = d.params
        if not _finite(params):
            self.err("E405", f"{d.kind} parameter is not finite {params}", (d.span, st.span, obj.span))
        elif d.kind != "translation" and len(params) >= 3 and not (params[0] or params[1] or params[2]):
            self.err("E404", f"{d.kind} axis must have a positive length, got (0, 0, 0)",
                     (d.span, st.span, obj.span))

    def check_surface_track(self, obj: ir.Object) -> None:
        self.check_times(obj, obj.surface, "surface state")
        for st in obj.surface:
            at = (st.span, obj.span)
            for colour, what in ((st.diffuse, "diffuse colour"), (st.specular, "specular colour"),
                                 (st.emission, "emission colour")):
                self.check_colour(colour, what, at)
            if not _isfinite(st.exponent):
                self.err("E405", f"specular exponent is not finite ({st.exponent})", at)
            elif st.exponent < 0:
                self.err("E404", f"specular exponent must not be negative, got {_num(st.exponent)}", at)
            if not _isfinite(st.scale):
                self.err("E405", f"texture scale is not finite ({st.scale})", at)
            elif st.scale <= 0:
                self.err("E404", f"texture scale must be positive, got {_num(st.scale)}", at)

    def check_pictures(self, obj: ir.Object) -> None:
        """E403 for picture files: the disk can change between two checks, so never cached."""
        for st in obj.surface:
            if st.kind == "picture" and st.picture:
                self.check_picture(st.picture, (st.span, obj.span))

    def check_picture(self, path: str, at: Where) -> None:
        full = path
        here = _site(*at)
        if not os.path.isabs(full) and here.file:
            full = os.path.join(os.path.dirname(os.path.abspath(here.file)), path)
        found = self.pictures.get(full)
        if found is None:
            try:
                found = os.path.isfile(full)
            except (OSError, ValueError):  # an embedded NUL, a name too long for the OS
                found = False
            self.pictures[full] = found
        if not found:
            self.err("E403", f"picture file not found: {path}", (here,))

    # ----------------------------------------------------------------- W502 vertical look-at

    def static_point(self, obj: ir.Object) -> _StaticPoint | None:
        """Where `obj`'s origin is for all time after its first state, when the track proves it.

        Only an empty track (the parent's origin) or tracks whose every state is the same `p x y z`
        with no displacement qualify; anything else (references, interpolation between different
        points, displacements) may move it.
        Memoised: many objects may aim at one key.
        """
        if obj.name in self.static:
            return self.static[obj.name]
        result: _StaticPoint | None = None
        frame = obj.parent.name if obj.parent is not None else None
        if not obj.track:
            result = _StaticPoint(frame, (0.0, 0.0, 0.0))  # no state: it sits at its parent's origin
        else:
            point: ir.Vec3 | None = None
            for st in obj.track:
                pos = st.position
                if not isinstance(pos, ir.PointPosition) or st.displacements or (
                        point is not None and pos.point != point):
                    break
                point = pos.point
            else:
                assert point is not None
                result = _StaticPoint(frame, point)
        self.static[obj.name] = result
        return result

    def point_in(self, name: str, frame: str | None, when: float) -> ir.Vec3 | None:
        """The origin of object `name` in the CS `frame`, if it is provably fixed from `when` on."""
        target = self.first.get(name)
        if target is None or target.is_path:  # a path gives its curve point, which moves
            return None
        if name == frame:
            return (0.0, 0.0, 0.0)
        sp = self.static_point(target)
        if sp is None or sp.frame != frame or (target.track and target.track[0].ta > when):
            return None
        return sp.point

    def translation_only(self, obj: ir.Object) -> bool:
        """The object's axes stay parallel to its parent's: its states only translate it."""
        found = self.translating.get(obj.name)
        if found is None:
            found = self.translating[obj.name] = all(
                isinstance(st.position, ir.PointPosition | None) and not st.displacements
                and st.look_at is None for st in obj.track)
        return found

    def check_vertical(self, obj: ir.Object, st: ir.ATState, la: ir.LookAt, target: ir.Object) -> None:
        if any(tr.param == "up" and tr.states for tr in obj.param_tracks):
            return  # an up-vector track settles the vertical case (param_checks checks the track)
        where = (la.span, la.target.span, st.span, obj.span)
        frame = obj.parent.name if obj.parent is not None else None
        if la.manner == "derivative":
            if not target.is_path:
                # The engine aims along the target's trajectory; a target fixed in the world has none.
                sp = self.static_point(target)
                if sp is not None and sp.frame is None and (not target.track or target.track[0].ta <= st.ta):
                    self.warn("W502", f"'{target.name}' does not move, so 'l {target.name} derivative' "
                              "has no direction: the look direction is undefined", where)
                return
            axes_parallel = target.name == frame or (
                (target.parent.name if target.parent is not None else None) == frame
                and self.translation_only(target))
            if axes_parallel and _vertical_path(target.geometry):
                self.warn("W502", f"the path '{target.name}' is vertical, so its derivative points along "
                          "the parent's z axis: the up-vector is undefined", where)
            return
        if st.displacements:
            return
        pos = st.position
        if isinstance(pos, ir.RefPosition) and pos.target.name == la.target.name:
            if pos.target.name in self.first:
                self.warn("W502", f"'{obj.name}' is positioned at '{la.target.name}' and aims at it: "
                          "the look direction is undefined", where)
            return
        if isinstance(pos, ir.PointPosition):
            here: ir.Vec3 | None = pos.point
        elif isinstance(pos, ir.RefPosition):
            here = self.point_in(pos.target.name, frame, st.ta)
        else:
            return
        there = self.point_in(la.target.name, frame, st.ta)
        if (here is None or there is None or len(here) != 3 or len(there) != 3
                or not (_finite(here) and _finite(there))):
            return
        dx, dy, dz = (there[0] - here[0], there[1] - here[1], there[2] - here[2])
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        if length == 0:
            self.warn("W502", f"'{la.target.name}' is at the same point as '{obj.name}': "
                      "the look direction is undefined", where)
        elif math.hypot(dx, dy) < _VERTICAL_SINE * length:
            way = "straight up" if dz > 0 else "straight down"
            self.warn("W502", f"'{obj.name}' looks {way} at '{la.target.name}' (along the parent's z "
                      "axis): the up-vector is undefined", where)

    # ----------------------------------------------------------------- settings and warnings

    def check_settings(self) -> None:
        s = self.scene.settings
        at = (s.span,)
        values: list[tuple[str, float | None]] = [
            ("duration", s.duration), ("fps", s.fps), ("frames", s.frames),
            ("width", s.width), ("height", s.height), ("spp", s.spp)]
        for what, value in values:
            if value is None:
                continue
            if not _isfinite(value):
                self.err("E405", f"scene {what} is not finite ({value})", at)
            elif value <= 0:
                self.err("E404", f"scene {what} must be positive, got {_num(value)}", at)
        if s.ambient is not None:
            self.check_colour(s.ambient, "ambient colour", at)
        if s.shading == "phong":
            objs = self.scene.objects
            roles = [kinds.by_name(k) for k in {o.geometry.kind for o in objs}]
            if not any(k.light for k in roles) and any(k.drawable for k in roles):
                self.warn("W501", "no light in the scene: a Phong render shows only ambient light and "
                          "emission (add a light, or use 'shading wireframe')",
                          (s.span, objs[0].span))

    def check_unused_keys(self, keys: set[str]) -> None:
        """W504 for each declared key (`keys`: the first declarations whose kind is a key) never used."""
        used = self.used
        first = self.first
        for name in keys - used:
            obj = first[name]
            own_parent = obj.parent is not None and obj.parent.name == name  # E213 already says it
            if not own_parent:
                self.warn("W504", f"key '{name}' is never used (no p, l, parent or cut refers to it)",
                          (obj.name_span, obj.span))


def _names(obj: ir.Object) -> tuple[str, ...]:
    """The names `obj` refers to, as `reference_checks` reads them: parent, then per state p, l."""
    out = [obj.parent.name] if obj.parent is not None else []
    for st in obj.track:
        pos = st.position
        if pos is not None and pos.__class__ is ir.RefPosition:
            out.append(pos.target.name)  # type: ignore[union-attr]
        if st.look_at is not None:
            out.append(st.look_at.target.name)
    return tuple(out)


def _same(a: tuple, b: tuple) -> bool:
    """The same declarations (identity) and the same hints, name by name."""
    return len(a) == len(b) and all(
        x is y or (x.__class__ is str and x == y) for x, y in zip(a, b, strict=True))


def _vertical_path(g: ir.Geometry) -> bool:
    """Every point of the path lies on one vertical line, so its derivative is vertical (or zero)."""
    match g:
        case ir.HermiteCurve():
            pts, tangents = g.points, g.tangents
            if any(t[0] != 0 or t[1] != 0 for t in tangents):
                return False
        case ir.BSplineCurve() | ir.ParabolaChain():
            pts = g.points
        case _:
            return False
    if len(pts) < 2 or not _finite_vecs(pts):
        return False
    x, y = pts[0][0], pts[0][1]
    return all(p[0] == x and p[1] == y for p in pts)
