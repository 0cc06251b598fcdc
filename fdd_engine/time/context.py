"""The evaluation context: per-call memo of world transforms, keyed by (object, time).

The thesis keeps a "current time" in every object and saves/restores it around each nested
evaluation (B.2.3.3, the lines marked (*)); evaluated naively, a chain of objects positioned by one
another costs exponential time in its depth. Here an `EvalContext` is created per call and the IR
is never touched: first every requested object and everything it depends on collects the set of
times it is needed at (consumers before dependencies), then each object is evaluated exactly once,
vectorised over that set (dependencies before consumers). Evaluating one object never evaluates
more than its own dependencies, so selective evaluation (§2.2.6) gives the same numbers as a
whole-scene evaluation.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Hashable, Iterable

import numpy as np
from numpy.typing import NDArray

from fdd_engine.space.curves import Path, path_for
from fdd_engine.time import positioning
from fdd_engine.time.track import EvalError, TrackPlan
from fdd_lang import graph, ir

Array = NDArray[np.float64]

__all__ = ["EvalContext", "EvalError", "Result"]


class Result:
    """One object's world transforms at a sorted set of times."""

    __slots__ = ("times", "world", "exists")

    def __init__(self, times: Array, world: Array, exists: NDArray[np.bool_]) -> None:
        self.times, self.world, self.exists = times, world, exists


class EvalContext:
    """Everything derived from one scene for one evaluation; discard it afterwards."""

    def __init__(self, scene: ir.Scene) -> None:
        self.scene = scene
        self.objects = graph.declared(scene)
        try:
            self.order = graph.evaluation_order(scene)
        except graph.CycleError as exc:
            raise EvalError(f"cannot evaluate: {exc}") from exc
        self.influences = graph.influences(scene)
        self._plans: dict[str, TrackPlan] = {}
        self._paths: dict[str, Path | None] = {}
        self.results: dict[str, Result] = {}
        self._check_references()

    def _check_references(self) -> None:
        for o in self.objects.values():
            refs = [o.parent] if o.parent is not None else []
            for st in o.track:
                if isinstance(st.position, ir.RefPosition):
                    refs.append(st.position.target)
                if st.look_at is not None:
                    refs.append(st.look_at.target)
            for r in refs:
                if r.name not in self.objects:
                    raise EvalError(f"object {o.name!r} refers to {r.name!r}, which is not defined")

    # ----------------------------------------------------------------- cached derived data

    def obj(self, name: str) -> ir.Object:
        try:
            return self.objects[name]
        except KeyError:
            raise EvalError(f"no object named {name!r} in the scene") from None

    def plan(self, name: str) -> TrackPlan:
        p = self._plans.get(name)
        if p is None:
            p = self._plans[name] = TrackPlan.of(self.obj(name).track, name)
        return p

    def path(self, name: str) -> Path | None:
        if name not in self._paths:
            try:
                self._paths[name] = path_for(self.obj(name).geometry)
            except ValueError as exc:
                raise EvalError(f"the curve {name!r} cannot be followed: {exc}") from exc
        return self._paths[name]

    # ----------------------------------------------------------------- evaluation

    def evaluate(self, names: Iterable[str], times: Array) -> dict[str, Result]:
        """World transforms of `names` (and, internally, of what they depend on) at `times`."""
        times = np.asarray(times, dtype=np.float64).reshape(-1)
        if not np.all(np.isfinite(times)):
            raise EvalError("evaluation times must be finite numbers")
        wanted = [self.obj(n).name for n in names]
        closure: set[str] = set()
        todo = list(wanted)
        while todo:
            n = todo.pop()
            if n not in closure:
                closure.add(n)
                todo.extend(self.influences[n])
        groups = self._groups([n for n in self.order if n in closure])
        need: dict[str, list[Array]] = defaultdict(list)
        for n in wanted:
            need[n].append(times)
        reqs: list[positioning.Requests] = []
        for members in reversed(groups):  # consumers first: every need of a member is known by then
            parts = [a for n in members for a in need.pop(n, ())]
            u = positioning.unique_times(np.concatenate(parts)) if parts else np.zeros(0)
            req = positioning.requests(self.plan(members[0]), u)
            reqs.append(req)
            for n in members:
                for dep, arrs in positioning.member_deps(self, n, req).items():
                    need[dep].extend(arrs)
        reqs.reverse()
        for members, req in zip(groups, reqs, strict=True):  # dependencies first
            gw, ge = positioning.evaluate(self, members, req)
            for j, n in enumerate(members):
                self.results[n] = Result(req.u, gw[j], ge[j])
        return {n: self.results[n] for n in wanted}

    def _groups(self, order: list[str]) -> list[list[str]]:
        """`order` (dependencies first) cut into evaluation groups: the objects of one dependency
        depth and one track signature (`positioning.signature`), in the order of their first member."""
        depth: dict[str, int] = {}
        for n in order:
            depth[n] = 1 + max((depth[d] for d in self.influences[n]), default=-1)
        keyed: dict[tuple[int, Hashable], list[str]] = {}
        for n in order:
            keyed.setdefault((depth[n], positioning.signature(self, n)), []).append(n)
        return sorted(keyed.values(), key=lambda g: depth[g[0]])

    def lookup(self, name: str, t: Array) -> tuple[Array, NDArray[np.bool_]]:
        """World (N, 4, 4) and existence (N,) of an already evaluated object at times it was asked for."""
        res = self.results[name]
        if res.times.shape == t.shape and np.array_equal(res.times, t):  # read at all its times
            return res.world, res.exists
        j = np.searchsorted(res.times, t)
        j = np.minimum(j, len(res.times) - 1)
        if t.size and not np.array_equal(res.times[j], t):  # pragma: no cover - an internal invariant
            raise RuntimeError(f"internal: {name!r} was not evaluated at every time it is read at")
        return res.world[j], res.exists[j]
