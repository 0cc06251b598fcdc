"""A closed document's state is freed a step at a time (fdd_lsp.release): all of it in the end,
nothing that something else still holds, and never one large piece at once; that and the
collector's rare full collection wait for the analyses to be quiet (Scheduler._housekeep)."""

from __future__ import annotations

import asyncio
import gc
import sys
import weakref
from types import SimpleNamespace

from fdd_lsp.analysis import DocumentStore
from fdd_lsp.release import Releaser
from fdd_lsp.scheduler import Scheduler


class _Leaf:
    """A weak-referenceable object (plain tuples and lists are not)."""

    __slots__ = ("__weakref__", "payload")

    def __init__(self, payload: object = None) -> None:
        self.payload = payload


def _tree(leaves: list[weakref.ref], shared: object) -> dict:
    """A few wide containers several levels deep, like a parser's caches and a scene."""
    def leaf(i: int) -> _Leaf:
        x = _Leaf((i, [i] * 3, shared))
        leaves.append(weakref.ref(x))
        return x

    return {
        "cache": {f"k{i}": (leaf(i), [leaf(i + 1)]) for i in range(0, 4000, 2)},
        "objects": tuple(leaf(i) for i in range(3000)),
        "deep": [[[[leaf(i) for i in range(500)]]]],
    }


def test_everything_held_alone_is_freed_over_many_steps() -> None:
    leaves: list[weakref.ref] = []
    shared = _Leaf("kept")
    box = [_tree(leaves, shared)]
    r = Releaser(budget=0.0)  # one clock check's worth of work per step
    r.add(box)
    assert box == [] and r.pending
    steps = 0
    while r.step():
        steps += 1
        assert steps < 100_000
    alive = sum(w() is not None for w in leaves)
    assert alive == 0 and not r.pending
    assert shared.payload == "kept"  # held outside: let go, not taken apart
    assert steps > 20  # taken apart, not dropped whole
    # no step freed a large piece: each looked at no more than one round of 256 objects
    assert r.steps <= 256 * (steps + 1)


def test_an_object_held_elsewhere_is_not_opened() -> None:
    inner = [_Leaf() for _ in range(100)]
    refs = [weakref.ref(x) for x in inner]
    r = Releaser(budget=0.0)
    r.add([{"a": inner}])
    while r.step():
        pass
    assert all(w() is not None for w in refs) and len(inner) == 100
    assert r.steps < 10  # the dict and its key and value; not the list's items (nor their class)


def _closed_state() -> tuple[list, weakref.ref]:
    """A closed document's state in a box (nothing else holds it), and a watch on its parser."""
    store = DocumentStore()
    text = "\n".join(f"sphere s{i} radius 1 {{ track {{ at 0 .. 1: p ({i}, 0, 0) }} }}" for i in range(400))
    store.update("file:///x.fdd", text, 1)
    state = store.close("file:///x.fdd")
    assert state is not None and store.analysis("file:///x.fdd") is None
    return [state], weakref.ref(state.parser)  # type: ignore[attr-defined]


def _scheduler(patience: float) -> Scheduler:
    sched = Scheduler(SimpleNamespace(documents=DocumentStore()))  # type: ignore[arg-type]  # no server needed
    sched.releaser = Releaser(budget=0.0005)
    sched.release_quiet, sched.release_patience = 0.01, patience
    return sched


def test_a_closed_document_is_freed_while_no_analysis_runs() -> None:
    async def go() -> None:
        box, watch = _closed_state()
        sched = _scheduler(patience=60.0)
        busy = asyncio.get_running_loop().create_future()  # an analysis in flight
        sched.tasks["file:///other.fdd"] = busy  # type: ignore[assignment]
        sched.release(box)
        assert box == []
        await asyncio.sleep(0.2)
        assert sched.releaser.steps == 0 and watch() is not None  # it waits for the analysis
        busy.set_result(None)
        assert sched._tidying is not None
        await asyncio.wait_for(sched._tidying, 60)
        gc.collect()
        assert watch() is None and not sched.releaser.pending
        assert sched.releaser.steps > 1000  # taken apart, not dropped whole

    asyncio.run(go())


def test_a_server_that_is_never_quiet_frees_it_too() -> None:
    async def go() -> None:
        box, watch = _closed_state()
        sched = _scheduler(patience=0.05)
        sched.tasks["file:///other.fdd"] = asyncio.get_running_loop().create_future()  # type: ignore[assignment]
        sched.release(box)
        assert sched._tidying is not None
        await asyncio.wait_for(sched._tidying, 120)
        gc.collect()
        assert watch() is None

    asyncio.run(go())


def test_the_collector_marks_a_full_collection_due_and_leaves_it_to_the_scheduler() -> None:
    store = DocumentStore()
    col = store.collector
    col.slack = 1000
    col.after_analysis()
    grown = [[i] for i in range(2 * sys.getallocatedblocks())]  # the heap more than doubled
    col.after_analysis()
    assert col.due and col.full_collections == 0  # not in the analysis: a keystroke would wait
    col.collect()
    assert not col.due and col.full_collections == 1 and col.base is not None and col.base > len(grown)


def _due_scheduler(quiet: float, patience: float) -> Scheduler:
    sched = _scheduler(patience=60.0)
    col = sched.server.documents.collector
    col.base, col.slack = 1, 0
    col.after_analysis()
    assert col.due
    sched.collect_quiet, sched.collect_patience = quiet, patience
    return sched


def test_a_due_collection_runs_once_the_analyses_are_quiet() -> None:
    async def go() -> None:
        sched = _due_scheduler(quiet=0.05, patience=60.0)
        busy = asyncio.get_running_loop().create_future()
        sched.tasks["file:///other.fdd"] = busy  # type: ignore[assignment]
        sched._tidy()
        await asyncio.sleep(0.3)
        col = sched.server.documents.collector
        assert col.due and col.full_collections == 0
        busy.set_result(None)
        sched._last_analysis = asyncio.get_running_loop().time()
        assert sched._tidying is not None
        await asyncio.wait_for(sched._tidying, 30)
        assert not col.due and col.full_collections == 1

    asyncio.run(go())


def test_a_due_collection_runs_after_its_patience_whatever_the_editor_does() -> None:
    async def go() -> None:
        sched = _due_scheduler(quiet=60.0, patience=0.1)
        sched.tasks["file:///other.fdd"] = asyncio.get_running_loop().create_future()  # type: ignore[assignment]
        sched._tidy()
        assert sched._tidying is not None
        await asyncio.wait_for(sched._tidying, 30)
        assert sched.server.documents.collector.full_collections == 1

    asyncio.run(go())
