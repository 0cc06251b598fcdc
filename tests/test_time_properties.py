"""Properties of the time evaluator, each run over every scene generator below.

The evaluator has one implementation, but it is reached in several ways that must agree: objects
alone or as members of an evaluation group (`positioning.signature`), a whole frame range at once or
one frame at a time, the whole scene or only what one object needs (selective evaluation, §2.2.6).
Every property runs on every generator, so a generator added here is checked by all of them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_engine.space import at
from fdd_engine.time import EvalContext, evaluate_frame, evaluate_frames, evaluate_objects
from fdd_engine.time import rotations as so3
from fdd_engine.time.positioning import signature, slices
from fdd_engine.time.track import TrackPlan, locate
from fdd_lang import ir

pytestmark = pytest.mark.slow  # property runs over generated scenes: the full suite, not the inner loop

coord = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord, coord)
axis = st.tuples(coord, coord, coord).filter(lambda a: np.linalg.norm(a) > 0.1)
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
KINDS = ("wheel", "salto", "translation", "rotate")


@st.composite
def displacement(draw: st.DrawFn, kinds: tuple[str, ...] = KINDS, zero_axis: bool = False) -> ir.Displacement:
    kind = draw(st.sampled_from(kinds))
    return ir.Displacement(kind, _params(draw, kind, zero_axis))  # type: ignore[arg-type]


def _params(draw: st.DrawFn, kind: str, zero_axis: bool = False) -> tuple[float, ...]:
    if kind == "translation":
        return draw(point)
    ax = draw(st.sampled_from([(0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]) | point) if zero_axis else draw(axis)
    return (*ax, draw(st.floats(-180.0, 180.0) if kind == "rotate" else st.floats(-2.0, 2.0)))


@st.composite
def intervals(draw: st.DrawFn, n: int) -> list[tuple[float, float]]:
    t = draw(st.floats(0.0, 2.0))
    out = []
    for _ in range(n):
        length = draw(st.one_of(st.just(0.0), st.floats(0.2, 3.0)))
        out.append((t, t + length))
        t = t + length + draw(st.floats(0.3, 3.0))
    return out


_CURVE = ir.BSplineCurve(((0, 0, 0), (2, 1, 0), (3, -1, 2)), 2)


@st.composite
def mixed(draw: st.DrawFn, far_targets: bool = False) -> ir.Scene:
    """Spheres, keys and curves with parents, `p` points and references, look-ats (at targets and
    along derivatives) and displacements. Objects refer only to objects declared before them, so the
    scene is acyclic. With far_targets, look-ats aim only at keys far above everything (never
    vertical or degenerate), so every trajectory is continuous."""
    objs: list[ir.Object] = []
    if far_targets:
        for i in range(2):
            objs.append(ir.Object(f"far{i}", ir.Key(), track=(
                ir.ATState(0, 0, position=ir.PointPosition((500.0 + 300 * i, -400.0, 100.0 + 50 * i))),)))
    n = draw(st.integers(1, 4))
    for k in range(n):
        earlier = [o.name for o in objs]
        movers = [o.name for o in objs if not o.name.startswith("far")]
        geometry = draw(st.sampled_from([ir.Sphere(1.0), ir.Key(), _CURVE]))
        parent = draw(st.one_of(st.none(), st.sampled_from(movers))) if movers else None
        states = []
        for ta, tb in draw(intervals(draw(st.integers(0, 4)))):
            pos_kind = draw(st.sampled_from(["none", "point", "ref"] if movers else ["none", "point"]))
            position: ir.Position | None = None
            if pos_kind == "point":
                position = ir.PointPosition(draw(point))
            elif pos_kind == "ref":
                position = ir.RefPosition(ir.Ref(draw(st.sampled_from(movers))))
            look = None
            targets = [e for e in earlier if e.startswith("far")] if far_targets else earlier
            if targets and draw(st.booleans()):
                manner = "target" if far_targets else draw(st.sampled_from(["target", "derivative"]))
                look = ir.LookAt(ir.Ref(draw(st.sampled_from(targets))), manner)  # type: ignore[arg-type]
            states.append(ir.ATState(
                ta, tb, draw(st.sampled_from(["C0", "C1"])), position, look,
                tuple(draw(st.lists(displacement(), max_size=2))),
                draw(st.floats(0.25, 2.0)), draw(st.floats(0.25, 2.0))))
        ref = ir.Ref(parent) if parent else None
        objs.append(ir.Object(f"o{k}", geometry, parent=ref, track=tuple(states)))
    return ir.Scene(objects=tuple(objs))


@st.composite
def shared_structure(draw: st.DrawFn) -> ir.Scene:
    """Two moving keys, a plain sphere and a curve as targets, then 2-5 objects `m*` with one track
    structure (state times, position kinds, displacement kinds, manners, velocities, a parent or
    none) and their own numbers and targets: one evaluation group."""
    spin = (ir.Displacement("wheel", (1.0, 0.0, 1.0, 0.4)),)  # keys lend their turning frames
    objs = [ir.Object(f"k{i}", ir.Key(), track=(
        ir.ATState(0, 1, position=ir.PointPosition(draw(point)), displacements=spin),
        ir.ATState(4, 4, position=ir.PointPosition(draw(point)), displacements=spin)))
            for i in range(2)]
    objs.append(ir.Object("ball", ir.Sphere(1.0), track=(
        ir.ATState(0, 0, position=ir.PointPosition(draw(point)),
                   displacements=(ir.Displacement("wheel", (0.0, 1.0, 0.0, 0.3)),)),
        ir.ATState(5, 5, position=ir.PointPosition(draw(point))))))
    objs.append(ir.Object("curve", _CURVE, parent=ir.Ref("k0")))
    t = draw(st.floats(0.0, 2.0))
    template = []
    for _ in range(draw(st.integers(1, 4))):
        length = draw(st.one_of(st.just(0.0), st.floats(0.2, 3.0)))
        template.append((t, t + length, draw(st.sampled_from(["none", "point", "key", "ref", "curve"])),
                         draw(st.lists(st.sampled_from(KINDS), max_size=3)),
                         draw(st.sampled_from(["C0", "C1"])),
                         draw(st.floats(0.25, 2.0)), draw(st.floats(0.25, 2.0))))
        t += length + draw(st.floats(0.3, 3.0))
    parented = draw(st.booleans())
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
            elif kind == "curve":
                position = ir.RefPosition(ir.Ref("curve"))
            ds = tuple(ir.Displacement(d, _params(draw, d, zero_axis=True)) for d in disp)  # type: ignore[arg-type]
            states.append(ir.ATState(ta, tb, manner, position, None, ds, vb, va))
        parent = ir.Ref(draw(st.sampled_from(["k0", "k1", "ball"]))) if parented else None
        objs.append(ir.Object(f"m{g}", ir.Sphere(0.5), parent=parent, track=tuple(states)))
    return ir.Scene(objects=tuple(objs))


@st.composite
def c1_tracks(draw: st.DrawFn) -> ir.Scene:
    """C1 tracks of positioned states with at most one constant-rate displacement each, so the
    finite differences (2.12)-(2.13) are exact and C1 in time must hold to rounding."""
    states = []
    for ta, tb in draw(intervals(draw(st.integers(2, 4)))):
        ds = tuple(draw(st.lists(displacement(("wheel", "translation", "rotate")), max_size=1)))
        states.append(ir.ATState(ta, tb, "C1", ir.PointPosition(draw(point)), None, ds))
    return ir.Scene(objects=(ir.Object("a", ir.Sphere(1.0), track=tuple(states)),))


#: Every generator, and whether its trajectories are continuous (no vertical or degenerate look-at).
GENERATORS: dict[str, tuple[Callable[[], st.SearchStrategy[ir.Scene]], bool]] = {
    "mixed": (mixed, False),
    "far_targets": (lambda: mixed(far_targets=True), True),
    "shared_structure": (shared_structure, True),
    "c1_tracks": (c1_tracks, True),
}
every_generator = pytest.mark.parametrize("gen", list(GENERATORS))
times = st.lists(st.floats(-1.0, 20.0), min_size=1, max_size=6)


@every_generator
@FAST
@given(data=st.data(), ts=times)
def test_every_basis_is_orthonormal_with_determinant_one(gen: str, data: st.DataObject, ts: list[float]):
    scene = data.draw(GENERATORS[gen][0]())
    arrays = evaluate_frames(scene, np.array(ts))
    assert np.all(at.is_rigid(arrays.world, tol=1e-8))
    assert np.all(arrays.world[~arrays.exists] == np.eye(4))  # what a non-existing object reports


@every_generator
@FAST
@given(data=st.data(), ts=times)
def test_vectorised_evaluation_equals_frame_by_frame(gen: str, data: st.DataObject, ts: list[float]):
    scene = data.draw(GENERATORS[gen][0]())
    arrays = evaluate_frames(scene, np.array(ts))
    for k, t in enumerate(ts):
        frame = evaluate_frame(scene, t)
        for j, o in enumerate(frame.objects):
            assert o.exists == arrays.exists[k, j]
            np.testing.assert_allclose(o.world, arrays.world[k, j], atol=1e-9)


@every_generator
@FAST
@given(data=st.data(), ts=times)
def test_selective_evaluation_equals_whole_scene(gen: str, data: st.DataObject, ts: list[float]):
    """An object evaluated alone (a group of one, with only what it reads) gets the numbers it gets
    as a member of its group in a whole-scene evaluation."""
    scene = data.draw(GENERATORS[gen][0]())
    whole = evaluate_frames(scene, np.array(ts))
    for name in whole.names:
        alone = evaluate_objects(scene, [name], np.array(ts))
        j = whole.index(name)
        np.testing.assert_array_equal(alone.exists[:, 0], whole.exists[:, j])
        np.testing.assert_allclose(alone.world[:, 0], whole.world[:, j], atol=1e-9)


@pytest.mark.parametrize("gen", [g for g, (_, continuous) in GENERATORS.items() if continuous])
@FAST
@given(data=st.data(), t=st.floats(-0.5, 18.0))
def test_trajectories_are_continuous(gen: str, data: st.DataObject, t: float):
    scene = data.draw(GENERATORS[gen][0]())
    delta = 1e-8
    arrays = evaluate_frames(scene, np.array([t, t + delta]))
    both = arrays.exists[0] & arrays.exists[1]
    jump = np.abs(arrays.world[1] - arrays.world[0]).max(axis=(-1, -2))
    assert np.all(jump[both] < 1e-4)


@FAST
@given(shared_structure())
def test_a_shared_structure_is_one_evaluation_group(scene: ir.Scene):
    """The generator above really exercises the member axis: its objects share one signature."""
    ctx = EvalContext(scene)
    assert len({signature(ctx, o.name) for o in scene.objects if o.name.startswith("m")}) == 1


def test_structures_that_differ_are_not_grouped():
    key = ir.Object("k", ir.Key(), track=(ir.ATState(0, 0, position=ir.PointPosition((1.0, 0.0, 0.0))),))
    zero = ir.PointPosition((0.0, 0.0, 0.0))
    a = ir.Object("a", ir.Sphere(1.0), track=(ir.ATState(0, 1, position=zero),))
    b = ir.Object("b", ir.Sphere(1.0), track=(ir.ATState(0, 2, position=zero),))
    c = ir.Object("c", ir.Sphere(1.0), track=(ir.ATState(0, 1, position=ir.RefPosition(ir.Ref("k"))),))
    d = ir.Object("d", ir.Sphere(1.0), parent=ir.Ref("k"), track=(ir.ATState(0, 1, position=zero),))
    look = ir.LookAt(ir.Ref("k"))
    e = ir.Object("e", ir.Sphere(1.0), track=(ir.ATState(0, 1, position=zero, look_at=look),))
    f = ir.Object("f", ir.Sphere(1.0), track=(ir.ATState(0, 1, "C0", position=zero),))
    g = ir.Object("g", ir.Sphere(2.0), track=(ir.ATState(0, 1, position=ir.PointPosition((5.0, 1.0, 2.0))),))
    ctx = EvalContext(ir.Scene(objects=(key, a, b, c, d, e, f, g)))
    assert len({signature(ctx, n) for n in "abcdef"}) == 6
    assert signature(ctx, "g") == signature(ctx, "a")  # other numbers, other geometry: one group


@FAST
@given(c1_tracks())
def test_c1_interpolation_is_c1_in_time_at_every_border(scene: ir.Scene):
    h = 1e-6
    track = scene.objects[0].track
    n = len(track)
    # Every border between a state and an interpolation; not the start of the track (nothing
    # before it) and not the end of a zero-length last state (the hold after it stands still).
    borders = [track[i].tb for i in range(n - 1) if not (i == 0 and track[i].ta == track[i].tb)]
    borders += [track[j].ta for j in range(1, n) if not (j == n - 1 and track[j].ta == track[j].tb)]
    for b in borders:
        arrays = evaluate_frames(scene, np.array([b - h, b, b + h]))
        m = arrays.world[:, 0]
        v_left, v_right = (m[1, :3, 3] - m[0, :3, 3]) / h, (m[2, :3, 3] - m[1, :3, 3]) / h
        scale = 1.0 + np.abs(v_left).max()
        np.testing.assert_allclose(v_left, v_right, atol=1e-3 * scale)
        w_left = so3.log((m[0, :3, :3].T @ m[1, :3, :3])[None])[0] / h
        w_right = so3.log((m[1, :3, :3].T @ m[2, :3, :3])[None])[0] / h
        np.testing.assert_allclose(w_left, w_right, atol=1e-3 * (1.0 + np.abs(w_left).max()))


@FAST
@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 3)), min_size=0, max_size=5),
       st.lists(st.floats(-1, 15), min_size=0, max_size=12))
def test_binary_search_slices_classify_like_the_track_rule(spans: list[tuple[float, float]], ts: list[float]):
    """`positioning.slices` (three binary searches) and `track.locate` (per time) agree, overlaps included."""
    plan = TrackPlan.of(tuple(ir.ATState(a, a + d) for a, d in spans))
    u = np.unique(np.array(ts, dtype=np.float64))
    idx, inside = locate(plan, u)
    got_idx = np.full(u.shape, -1)
    got_inside = np.zeros(u.shape, dtype=bool)
    for i, (s, m, e) in enumerate(slices(plan, u)):
        got_idx[s:e] = i
        got_inside[s:m] = True
    np.testing.assert_array_equal(got_idx, idx)
    np.testing.assert_array_equal(got_inside, inside)
