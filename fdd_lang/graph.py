"""The influence graph: which objects an object needs before it can be placed (thesis §2.2.3, B.2.3.6).

An object depends on another when it is its child (`parent`), is positioned by it (`p NAME`) or
aims at it (`l NAME`). Positions are resolved in world coordinates, so a parent must be placed
before its children and a positioning or target object before the objects that use it; a cycle in
this graph means some object would need its own position first (a causality error, E213/E214).

The graph is time-independent, like the thesis's `InfluencedBy`: an edge exists when any state of
the track makes it, because interpolation evaluates neighbouring states at other times and so
couples a track's states with one another.

Names resolve to their first declaration; later declarations of the same name are the mistakes
E211 reports, and take no part here. References to undefined names are left out (E210).
Every function is linear (or n log n for the sorts) in the number of objects and references.
"""

from __future__ import annotations

import heapq
from collections import deque
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from fdd_lang import ir

Relation = Literal["child of", "positioned by", "aims at"]

__all__ = [
    "CycleError",
    "Edge",
    "Relation",
    "declared",
    "dependents",
    "edges",
    "evaluation_order",
    "find_cycles",
    "influences",
    "transitive_dependents",
]


@dataclass(frozen=True, slots=True)
class Edge:
    """One reference that makes `source` depend on `target`, with the Ref that says so."""

    source: str
    target: str
    relation: Relation
    ref: ir.Ref


class CycleError(ValueError):
    """The scene has a dependency cycle, so no evaluation order exists."""

    def __init__(self, cycle: list[str]) -> None:
        self.cycle = cycle
        super().__init__("dependency cycle: " + " -> ".join([*cycle, cycle[0]]))


def declared(scene: ir.Scene) -> dict[str, ir.Object]:
    """Each name's first declaration, in declaration order."""
    first: dict[str, ir.Object] = {}
    for o in scene.objects:
        first.setdefault(o.name, o)
    return first


def object_edges(obj: ir.Object) -> Iterator[Edge]:
    """The references an object makes, in source order (parent, then per state: p before l)."""
    if obj.parent is not None:
        yield Edge(obj.name, obj.parent.name, "child of", obj.parent)
    for st in obj.track:
        if isinstance(st.position, ir.RefPosition):
            yield Edge(obj.name, st.position.target.name, "positioned by", st.position.target)
        if st.look_at is not None:
            yield Edge(obj.name, st.look_at.target.name, "aims at", st.look_at.target)


def edges(scene: ir.Scene) -> list[Edge]:
    """Every dependency edge between declared objects (first declarations only), in source order."""
    first = declared(scene)
    return [e for o in first.values() for e in object_edges(o) if e.target in first]


def _targets(obj: ir.Object) -> Iterator[str]:
    """The names `obj` refers to (the fast path of `object_edges`: no Edge objects)."""
    if obj.parent is not None:
        yield obj.parent.name
    for st in obj.track:
        pos = st.position
        if pos is not None and pos.__class__ is ir.RefPosition:
            yield pos.target.name  # type: ignore[union-attr]
        if st.look_at is not None:
            yield st.look_at.target.name


def influences(scene: ir.Scene) -> dict[str, set[str]]:
    """name -> the names it depends on (its parent, its `p NAME` and `l NAME` targets)."""
    first = declared(scene)
    return {name: {t for t in _targets(o) if t in first} for name, o in first.items()}


def _inverse(inf: Mapping[str, Collection[str]]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {name: set() for name in inf}
    for name, deps in inf.items():
        for d in deps:
            out[d].add(name)
    return out


def dependents(scene: ir.Scene) -> dict[str, set[str]]:
    """name -> the names that depend on it directly (the inverse of `influences`)."""
    return _inverse(influences(scene))


def transitive_dependents(scene: ir.Scene, names: Iterable[str]) -> set[str]:
    """Every object whose placement depends, directly or not, on one of `names` (names included).

    What must be re-evaluated (or re-checked) when those objects change.
    """
    dep = dependents(scene)
    seen = {n for n in names if n in dep}
    todo = deque(seen)
    while todo:
        for d in dep[todo.popleft()]:
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def find_cycles(graph: Mapping[str, Collection[str]], order: Sequence[str] | None = None) -> list[list[str]]:
    """One cycle per strongly connected component that has one (self-loops included).

    Listing every elementary cycle can take exponential time; one per component is enough to
    report each tangle once (fixing it shows the next, if any). Each cycle is a list of names in
    dependency order, `c[i]` depends on `c[i + 1]` and the last on `c[0]`; it starts at the member
    that comes last in `order` (default: the graph's own key order) and is a shortest way back to it.
    Cycles are sorted by the position of their first member in `order`. Names that are targets
    but not keys of `graph` have no outgoing edges.
    """
    cyclic = _not_sortable(graph)
    if not cyclic:
        return []
    nodes = list(order) if order is not None else list(graph)
    rank = {n: i for i, n in enumerate(nodes)}
    for n in cyclic:
        rank.setdefault(n, len(rank))
    adj = {n: list(dict.fromkeys(graph[n])) for n in cyclic}
    cycles: list[list[str]] = []
    sub = {n: [t for t in ts if t in cyclic] for n, ts in adj.items()}
    for comp in _components(sub, sorted(sub, key=rank.__getitem__)):
        if len(comp) == 1:
            (n,) = comp
            if n in sub[n]:
                cycles.append([n])
            continue
        start = max(comp, key=rank.__getitem__)
        cycles.append(_shortest_cycle(sub, start, set(comp)))
    cycles.sort(key=lambda c: rank[c[0]])
    return cycles


def _not_sortable(graph: Mapping[str, Collection[str]]) -> set[str]:
    """What Kahn's algorithm cannot remove: every cycle and what depends on one (usually nothing).

    A cheap first pass, so that Tarjan only runs on the part of the graph that needs it.
    Duplicate edges are counted as often as they occur on both sides, so they need no removal.
    """
    waiting: dict[str, int] = {}
    users: dict[str, list[str]] = {}
    for n, targets in graph.items():
        count = 0
        for t in targets:
            count += 1
            u = users.get(t)
            if u is None:
                users[t] = [n]
            else:
                u.append(n)
        waiting[n] = count
    ready = [n for n, k in waiting.items() if k == 0]
    ready.extend(t for t in users if t not in waiting)
    while ready:
        u = users.get(ready.pop())
        if u is None:
            continue
        for n in u:
            k = waiting[n] - 1
            waiting[n] = k
            if k == 0:
                ready.append(n)
    return {n for n, k in waiting.items() if k}


def _components(adj: Mapping[str, list[str]], roots: Sequence[str]) -> list[list[str]]:
    """Tarjan's strongly connected components, iterative (deep parent chains would overflow recursion)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    comps: list[list[str]] = []
    counter = 0
    for root in roots:
        if root in index:
            continue
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        work: list[tuple[str, Iterator[str]]] = [(root, iter(adj[root]))]
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(adj[w])))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    u = work[-1][0]
                    low[u] = min(low[u], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    comps.append(comp)
    return comps


def _shortest_cycle(adj: Mapping[str, list[str]], start: str, members: set[str]) -> list[str]:
    """Breadth-first from `start` inside its component back to `start`."""
    prev: dict[str, str] = {}
    todo = deque([start])
    while todo:
        v = todo.popleft()
        for w in adj[v]:
            if w not in members:
                continue
            if w == start:
                path = [v]
                while path[-1] != start:
                    path.append(prev[path[-1]])
                return path[::-1]
            if w not in prev:
                prev[w] = v
                todo.append(w)
    raise AssertionError("a strongly connected component always has a cycle")  # pragma: no cover


def evaluation_order(scene: ir.Scene) -> list[str]:
    """Declared names, each after every object it depends on; of the objects ready at any point,
    the one declared first comes first (so an acyclic scene's order is unique and stable).

    Raises CycleError (a ValueError) when the scene has a cycle; a checked scene never has one.
    """
    first = declared(scene)
    rank = {n: i for i, n in enumerate(first)}
    inf = influences(scene)
    dep = _inverse(inf)
    waiting = {n: len(d) for n, d in inf.items()}
    ready = [rank[n] for n, k in waiting.items() if k == 0]
    heapq.heapify(ready)
    names = list(first)
    out: list[str] = []
    while ready:
        n = names[heapq.heappop(ready)]
        out.append(n)
        for d in dep[n]:
            waiting[d] -= 1
            if waiting[d] == 0:
                heapq.heappush(ready, rank[d])
    if len(out) < len(names):
        raise CycleError(find_cycles(inf, names)[0])
    return out
