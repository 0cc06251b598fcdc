"""Objects sharing one track structure are evaluated together (fdd_engine.time.batch); that must give
the numbers each of them gets when evaluated alone, through the per-object path."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_engine.time import EvalContext, evaluate_frame, evaluate_frames, evaluate_objects
from fdd_engine.time.batch import signature
from fdd_lang import ir

coord = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord, coord)
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
KINDS = ("wheel", "salto", "translation", "rotate")


def _params(draw: st.DrawFn, kind: str) -> tuple[float, ...]:
    if kind == "translation":
        return draw(point)
    ax = draw(st.sampled_from([(0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]) | point)  # a zero axis holds still
    return (*ax, draw(st.floats(-180.0, 180.0) if kind == "rotate" else st.floats(-2.0, 2.0)))


@st.composite
def shared_structure(draw: st.DrawFn) -> ir.Scene:
    """Two moving keys and a plain sphere as targets, then 2-5 objects with one track structure
    (state times, position kinds, displacement kinds, manners, velocities) and their own numbers."""
    spin = (ir.Displacement("wheel", (1.0, 0.0, 1.0, 0.4)),)  # keys lend their turning frames
    objs = [ir.Object(f"k{i}", ir.Key(), track=(
        ir.ATState(0, 1, position=ir.PointPosition(draw(point)), displacements=spin),
        ir.ATState(4, 4, position=ir.PointPosition(draw(point)), displacements=spin)))
            for i in range(2)]
    objs.append(ir.Object("ball", ir.Sphere(1.0), track=(
        ir.ATState(0, 0, position=ir.PointPosition(draw(point)),
                   displacements=(ir.Displacement("wheel", (0.0, 1.0, 0.0, 0.3)),)),
        ir.ATState(5, 5, position=ir.PointPosition(draw(point))))))
    t = draw(st.floats(0.0, 2.0))
    template = []
    for _ in range(draw(st.integers(1, 4))):
        length = draw(st.one_of(st.just(0.0), st.floats(0.2, 3.0)))
        template.append((t, t + length, draw(st.sampled_from(["none", "point", "key", "ref"])),
                         draw(st.lists(st.sampled_from(KINDS), max_size=3)),
                         draw(st.sampled_from(["C0", "C1"])),
                         draw(st.floats(0.25, 2.0)), draw(st.floats(0.25, 2.0))))
        t += length + draw(st.floats(0.3, 3.0))
    for g in range(draw(st.integers(2, 5))):
        states = []
        for ta, tb, kind, disp, manner, vb, va in template:
            position: ir.Position | None = None
            if kind == "point":
                position = ir.PointPosition(draw(point))
            elif kind == "key":
                position = ir.RefPosition(ir.Ref(draw(st.sampled_from(["k0", "k1"]))))
            elif kind == "ref":
                position = ir.RefPosition(ir.Ref("ball"))
            ds = tuple(ir.Displacement(d, _params(draw, d)) for d in disp)  # type: ignore[arg-type]
            states.append(ir.ATState(ta, tb, manner, position, None, ds, vb, va))
        objs.append(ir.Object(f"m{g}", ir.Sphere(0.5), track=tuple(states)))
    return ir.Scene(objects=tuple(objs))


times = st.lists(st.floats(-1.0, 15.0), min_size=1, max_size=6)


@FAST
@given(shared_structure(), times)
@pytest.mark.slow
def test_group_evaluation_equals_each_object_alone(scene: ir.Scene, ts: list[float]):
    ctx = EvalContext(scene)
    members = [o.name for o in scene.objects if o.name.startswith("m")]
    sigs = {signature(ctx, n) for n in members}
    assert len(sigs) == 1 and None not in sigs  # they really are evaluated as one group
    whole = evaluate_frames(scene, np.array(ts))
    for name in members:
        alone = evaluate_objects(scene, [name], np.array(ts))
        j = whole.index(name)
        np.testing.assert_array_equal(alone.exists[:, 0], whole.exists[:, j])
        np.testing.assert_allclose(alone.world[:, 0], whole.world[:, j], atol=1e-9)


@FAST
@given(shared_structure(), times)
@pytest.mark.slow
def test_group_evaluation_does_not_depend_on_the_other_times(scene: ir.Scene, ts: list[float]):
    arrays = evaluate_frames(scene, np.array(ts))
    for k, t in enumerate(ts):
        frame = evaluate_frame(scene, t)
        for j, o in enumerate(frame.objects):
            assert o.exists == arrays.exists[k, j]
            np.testing.assert_allclose(o.world, arrays.world[k, j], atol=1e-9)


def test_structures_that_differ_are_not_grouped():
    key = ir.Object("k", ir.Key(), track=(ir.ATState(0, 0, position=ir.PointPosition((1.0, 0.0, 0.0))),))
    a = ir.Object("a", ir.Sphere(1.0), track=(ir.ATState(0, 1, position=ir.PointPosition((0.0, 0.0, 0.0))),))
    b = ir.Object("b", ir.Sphere(1.0), track=(ir.ATState(0, 2, position=ir.PointPosition((0.0, 0.0, 0.0))),))
    c = ir.Object("c", ir.Sphere(1.0), track=(ir.ATState(0, 1, position=ir.RefPosition(ir.Ref("k"))),))
    d = ir.Object("d", ir.Sphere(1.0), parent=ir.Ref("k"),
                  track=(ir.ATState(0, 1, position=ir.PointPosition((0.0, 0.0, 0.0))),))
    ctx = EvalContext(ir.Scene(objects=(key, a, b, c, d)))
    assert len({signature(ctx, n) for n in "abc"}) == 3
    assert signature(ctx, "d") is None  # a parent keeps the per-object path
