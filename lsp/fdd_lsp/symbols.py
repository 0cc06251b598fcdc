"""Every name of a document and its includes: where each is defined and where it is used.

Objects come from the IR (declarations, and every `Ref`: parents, `p NAME`, `l NAME`, cuts), so
classic auto-named objects (`sphere_1`) take part like any other. Constants and named
displacements are folded away by lowering, so they come from the syntax trees, walked in the
order lowering reads them (includes inlined where they stand): a use binds to the latest `let`
(or `displacement`) of its name before it, as the language defines. The same walk collects the
document links (`include "…"`, `picture "…"`).
"""

from __future__ import annotations

import bisect
import os
from dataclasses import dataclass, field

from fdd_lang import ir
from fdd_lang import syntax as S
from fdd_lang.span import Pos, Span

SymKey = tuple[str, str, int]  # (category, name, serial): serial tells two `let x` apart


@dataclass(frozen=True)
class Symbol:
    key: SymKey
    category: str  # "object" | "constant" | "displacement"
    name: str
    definition: Span  # the name at its (first) definition; for classic objects, the generator
    span: Span  # the whole defining statement
    detail: str
    auto_named: bool = False


@dataclass(frozen=True)
class Occurrence:
    key: SymKey
    span: Span
    definition: bool


@dataclass(frozen=True)
class Link:
    span: Span  # the string, quotes included
    target: str  # absolute path
    what: str  # "include" | "picture"


@dataclass
class Index:
    symbols: dict[SymKey, Symbol] = field(default_factory=dict)
    occurrences: dict[SymKey, list[Occurrence]] = field(default_factory=dict)
    links: list[Link] = field(default_factory=list)
    _by_file: dict[str, list[tuple[Pos, Pos, Occurrence]]] = field(default_factory=dict)

    def add(self, occ: Occurrence) -> None:
        self.occurrences.setdefault(occ.key, []).append(occ)
        self._by_file.setdefault(occ.span.file, []).append((occ.span.start, occ.span.end, occ))

    def finish(self) -> None:
        for v in self._by_file.values():
            v.sort(key=lambda t: (t[0], t[1]))

    def at(self, file: str, pos: Pos) -> Occurrence | None:
        """The occurrence under the cursor (its end counts: the cursor right after a name is on it)."""
        occs = self._by_file.get(file)
        if not occs:
            return None
        i = bisect.bisect_right(occs, pos, key=lambda t: t[0])
        for j in range(i - 1, max(i - 4, -1), -1):
            s, e, occ = occs[j]
            if s <= pos <= e:
                return occ
        return None

    def of(self, key: SymKey) -> list[Occurrence]:
        return self.occurrences.get(key, [])

    def names(self, category: str | None = None) -> set[str]:
        return {s.name for s in self.symbols.values() if category is None or s.category == category}


def _abs(file: str, base: int, r: S.RSpan) -> Span:
    return Span(file, Pos(r[0] + base, r[1]), Pos(r[2] + base, r[3]))


def _detail(o: ir.Object) -> str:
    parts = [o.generator if o.auto_named and o.generator else o.kind]
    if o.parent is not None:
        parts.append(f"in {o.parent.name}")
    by = sorted({st.position.target.name for st in o.track if isinstance(st.position, ir.RefPosition)})
    if by:
        parts.append("positioned by " + ", ".join(by))
    return " · ".join(parts)


def build_index(analysis) -> Index:
    """The index of one analysis (fdd_lsp.analysis.Analysis)."""
    idx = Index()
    scene = analysis.scene
    if scene is not None:
        _objects(idx, scene)
    if analysis.source is not None:
        _Walker(idx, analysis.included).walk(analysis.source)
    idx.finish()
    return idx


def _objects(idx: Index, scene: ir.Scene) -> None:
    for o in scene.objects:
        key: SymKey = ("object", o.name, 0)
        if key not in idx.symbols:
            idx.symbols[key] = Symbol(key, "object", o.name, o.name_span, o.span, _detail(o), o.auto_named)
        if o.name_span.file:
            idx.add(Occurrence(key, o.name_span, True))

    def ref(r: ir.Ref | None) -> None:
        if r is not None and r.span.file:
            idx.add(Occurrence(("object", r.name, 0), r.span, False))

    for o in scene.objects:
        ref(o.parent)
        for st in o.track:
            if isinstance(st.position, ir.RefPosition):
                ref(st.position.target)
            if st.look_at is not None:
                ref(st.look_at.target)
    for c in scene.cuts:
        ref(c.camera)


class _Walker:
    """Constants, named displacements and links, in lowering's order."""

    def __init__(self, idx: Index, included: dict) -> None:
        self.idx = idx
        self.included = included
        self.bound: dict[tuple[str, str], SymKey] = {}
        self.serial = 0
        self.done: set[str] = set()
        self.file = ""
        self.base = 0

    def span(self, r: S.RSpan) -> Span:
        return _abs(self.file, self.base, r)

    def define(self, category: str, name: str, r: S.RSpan, whole: S.RSpan, detail: str) -> None:
        self.serial += 1
        key: SymKey = (category, name, self.serial)
        self.bound[category, name] = key
        sp = self.span(r)
        self.idx.symbols[key] = Symbol(key, category, name, sp, self.span(whole), detail)
        self.idx.add(Occurrence(key, sp, True))

    def use(self, category: str, name: str, r: S.RSpan) -> None:
        key = self.bound.get((category, name))
        if key is not None:
            self.idx.add(Occurrence(key, self.span(r), False))

    def walk(self, src) -> None:
        for unit in src.units:
            node = unit.node
            if node is None or type(node) is tuple:
                continue
            self.file, self.base = src.file, unit.line
            t = type(node)
            if t is S.Include:
                path = os.path.normpath(os.path.join(src.base_dir, node.path))
                self.idx.links.append(Link(self.span(node.path_span), path, "include"))
                inc = self.included.get(path)
                if inc is not None and path not in self.done:
                    self.done.add(path)
                    self.walk(inc)
            else:
                self.statement(node, src.base_dir)

    def statement(self, node, base_dir: str) -> None:
        t = type(node)
        if t is S.Let:
            self.expr(node.value)
            self.define("constant", node.name, node.name_span, node.span, "let")
        elif t is S.DisDecl:
            for term in node.terms:
                self.dis(term)
            self.define("displacement", node.name, node.name_span, node.span, "displacement")
        elif t is S.ObjectDecl:
            for p in node.params:
                for v in p.values:
                    self.expr(v)
            self.blocks(node.blocks, base_dir)
        elif t is S.CurveDecl:
            if node.degree is not None:
                self.expr(node.degree)
            for cp in node.points:
                self.expr(cp.point)
                if cp.tangent is not None:
                    self.expr(cp.tangent)
            self.blocks(node.blocks, base_dir)
            for x in node.times or ():
                self.expr(x)
        elif t is S.SceneBlock:
            for s in node.settings:
                if type(s) is S.Block:  # a parameter track (`ambient { at 0: ... }`)
                    self.blocks((s,), base_dir)
                    continue
                for v in s.values:
                    if not isinstance(v, str):
                        self.expr(v)
        elif t is S.CutDecl:
            self.expr(node.time)
        elif t is S.ClassicNew:
            for st in node.states:
                self.state(st, base_dir)

    def blocks(self, blocks, base_dir: str) -> None:
        for b in blocks:
            for st in b.states:
                self.state(st, base_dir)

    def state(self, st: S.State, base_dir: str) -> None:
        self.expr(st.ta)
        if st.tb is not None:
            self.expr(st.tb)
        for item in st.items:
            t = type(item)
            if t is S.PosItem or t is S.VelocityItem or t is S.ValueItem:
                self.expr(item.value)
            elif t is S.DisItem:
                self.dis(item)
            elif t is S.SurfItem:
                if item.key == "picture" and isinstance(item.value, str):
                    path = os.path.abspath(os.path.join(base_dir, item.value))
                    self.idx.links.append(Link(self.span(item.value_span), path, "picture"))
                elif item.value is not None and not isinstance(item.value, str):
                    self.expr(item.value)

    def dis(self, item: S.DisItem) -> None:
        if item.args is None:
            self.use("displacement", item.generator, item.gen_span)
        elif not item.classic:
            for a in item.args:
                self.expr(a)

    def expr(self, e) -> None:
        """Every constant used in `e` (iterative: a parser may hand over very deep trees)."""
        todo = [e]
        while todo:
            e = todo.pop()
            t = type(e)
            if t is S.Var:
                self.use("constant", e.name, e.span)
            elif t is S.Call:
                todo.extend(e.args)
            elif t is S.Vector:
                todo.extend(e.items)
            elif t is S.BinOp:
                todo.append(e.left)
                todo.append(e.right)
            elif t is S.UnOp:
                todo.append(e.operand)
