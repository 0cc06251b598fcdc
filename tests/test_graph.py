"""The influence graph: dependencies, cycles (one per tangle), evaluation order."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_lang import graph, ir


def _obj(name: str, parent: str | None = None, p: str | None = None, look: str | None = None,
         kind: ir.Geometry | None = None) -> ir.Object:
    state = ir.ATState(0, 0, position=ir.RefPosition(ir.Ref(p)) if p else None,
                       look_at=ir.LookAt(ir.Ref(look)) if look else None)
    return ir.Object(name, kind or ir.Sphere(1.0), parent=ir.Ref(parent) if parent else None,
                     track=(state,))


def _scene(*objs: ir.Object) -> ir.Scene:
    return ir.Scene(objects=objs)


def test_influences_collect_parent_position_and_target():
    s = _scene(_obj("k", kind=ir.Key()), _obj("arm"), _obj("ball", parent="arm", p="k", look="cam"),
               _obj("cam", p="k"))
    assert graph.influences(s) == {"k": set(), "arm": set(), "ball": {"arm", "k", "cam"}, "cam": {"k"}}
    assert graph.dependents(s) == {"k": {"ball", "cam"}, "arm": {"ball"}, "ball": set(), "cam": {"ball"}}


def test_undefined_targets_are_left_out_and_first_declaration_wins():
    s = _scene(_obj("a", p="ghost"), _obj("b"), _obj("a", p="b"))
    assert graph.influences(s) == {"a": set(), "b": set()}
    assert [e.target for e in graph.edges(s)] == []


def test_edges_keep_relation_and_ref_in_source_order():
    ref_parent, ref_p, ref_l = ir.Ref("a"), ir.Ref("b"), ir.Ref("b")
    c = ir.Object("c", ir.Sphere(1), parent=ref_parent,
                  track=(ir.ATState(0, 0, position=ir.RefPosition(ref_p), look_at=ir.LookAt(ref_l)),))
    es = graph.edges(_scene(_obj("a"), _obj("b"), c))
    assert [(e.source, e.target, e.relation) for e in es] == [
        ("c", "a", "child of"), ("c", "b", "positioned by"), ("c", "b", "aims at")]
    assert es[0].ref is ref_parent and es[2].ref is ref_l


def test_transitive_dependents():
    s = _scene(_obj("k"), _obj("a", p="k"), _obj("b", parent="a"), _obj("c", look="b"), _obj("d"))
    assert graph.transitive_dependents(s, ["k"]) == {"k", "a", "b", "c"}
    assert graph.transitive_dependents(s, ["d", "nope"]) == {"d"}


def test_find_cycles_self_loop_and_two_cycle():
    assert graph.find_cycles({"a": ["a"], "b": []}) == [["a"]]
    assert graph.find_cycles({"a": ["b"], "b": ["a"]}) == [["b", "a"]]
    assert graph.find_cycles({"a": ["b"], "b": ["c"], "c": []}) == []


def test_find_cycles_one_per_component_starting_at_the_last_declared_member():
    # a -> b -> c -> a and b -> a: one component, reported once, from c, by the shortest way back.
    g = {"a": ["b"], "b": ["c", "a"], "c": ["a"]}
    assert graph.find_cycles(g, ["a", "b", "c"]) == [["c", "a", "b"]]
    assert graph.find_cycles(g, ["c", "b", "a"]) == [["a", "b"]]


def test_find_cycles_reports_disjoint_cycles_in_order():
    g = {"x": ["y"], "y": ["x"], "p": ["q"], "q": ["p"], "free": ["x"]}
    assert graph.find_cycles(g, ["p", "q", "free", "x", "y"]) == [["q", "p"], ["y", "x"]]


def test_find_cycles_handles_targets_that_are_not_keys():
    assert graph.find_cycles({"a": ["zzz"]}) == []


def test_evaluation_order_puts_dependencies_first_in_declaration_order():
    s = _scene(_obj("ball", parent="arm", look="cam"), _obj("cam", p="k"), _obj("arm"), _obj("k"))
    assert graph.evaluation_order(s) == ["arm", "k", "cam", "ball"]


def test_evaluation_order_on_a_deep_chain_does_not_recurse():
    n = 5000
    objs = [_obj("o0")] + [_obj(f"o{i}", parent=f"o{i - 1}") for i in range(1, n)]
    order = graph.evaluation_order(_scene(*reversed(objs)))
    assert order == [f"o{i}" for i in range(n)]


def test_evaluation_order_refuses_a_cycle():
    s = _scene(_obj("a", p="b"), _obj("b", look="a"), _obj("c"))
    with pytest.raises(graph.CycleError) as e:
        graph.evaluation_order(s)
    assert e.value.cycle == ["b", "a"]
    assert "b -> a -> b" in str(e.value)


def _acyclic(g: dict[str, list[str]]) -> bool:
    """Reference: Kahn's algorithm removes every node iff there is no cycle."""
    indeg = {n: 0 for n in g}
    for ts in g.values():
        for t in set(ts):
            indeg[t] += 1
    todo = [n for n, d in indeg.items() if d == 0]
    seen = 0
    while todo:
        n = todo.pop()
        seen += 1
        for t in set(g[n]):
            indeg[t] -= 1
            if indeg[t] == 0:
                todo.append(t)
    return seen == len(g)


_graphs = st.integers(1, 12).flatmap(lambda n: st.lists(
    st.lists(st.integers(0, n - 1), max_size=3), min_size=n, max_size=n))


@settings(max_examples=200, deadline=None)
@given(_graphs)
@pytest.mark.slow
def test_find_cycles_agrees_with_a_reference_and_returns_real_cycles(adj: list[list[int]]):
    g = {f"n{i}": [f"n{j}" for j in ts] for i, ts in enumerate(adj)}
    cycles = graph.find_cycles(g)
    assert (cycles == []) == _acyclic(g)
    members: set[str] = set()
    for c in cycles:
        assert len(set(c)) == len(c)
        for i, n in enumerate(c):
            assert c[(i + 1) % len(c)] in g[n]
        assert not members & set(c)  # each tangle once
        members |= set(c)


@settings(max_examples=100, deadline=None)
@given(_graphs)
@pytest.mark.slow
def test_evaluation_order_respects_every_edge_of_a_dag(adj: list[list[int]]):
    # Keep only edges to lower indices: a DAG by construction.
    objs = []
    for i, ts in enumerate(adj):
        deps = sorted({j for j in ts if j < i})
        track = tuple(ir.ATState(k, k, position=ir.RefPosition(ir.Ref(f"n{j}"))) for k, j in enumerate(deps))
        objs.append(ir.Object(f"n{i}", ir.Key(), track=track))
    s = _scene(*reversed(objs))
    order = graph.evaluation_order(s)
    assert sorted(order) == sorted(o.name for o in objs)
    pos = {n: i for i, n in enumerate(order)}
    for name, deps in graph.influences(s).items():
        assert all(pos[d] < pos[name] for d in deps)
