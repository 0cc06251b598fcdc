"""Properties of the positioning algorithm on random (acyclic, checked-looking) scenes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_engine.space import at
from fdd_engine.time import evaluate_frame, evaluate_frames, evaluate_objects
from fdd_engine.time import rotations as so3
from fdd_lang import ir

coord = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord, coord)
axis = st.tuples(coord, coord, coord).filter(lambda a: np.linalg.norm(a) > 0.1)
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def displacement(draw: st.DrawFn, kinds: tuple[str, ...] = ("wheel", "salto", "translation", "rotate")):
    kind = draw(st.sampled_from(kinds))
    if kind == "translation":
        return ir.Displacement("translation", draw(point))
    ax = draw(axis)
    amount = draw(st.floats(-2.0, 2.0)) if kind != "rotate" else draw(st.floats(-180.0, 180.0))
    return ir.Displacement(kind, (*ax, amount))  # type: ignore[arg-type]


@st.composite
def intervals(draw: st.DrawFn, n: int) -> list[tuple[float, float]]:
    t = draw(st.floats(0.0, 2.0))
    out = []
    for _ in range(n):
        length = draw(st.one_of(st.just(0.0), st.floats(0.2, 3.0)))
        out.append((t, t + length))
        t = t + length + draw(st.floats(0.3, 3.0))
    return out


@st.composite
def scenes(draw: st.DrawFn, far_targets: bool = False) -> ir.Scene:
    """Objects refer only to objects declared before them, so the scene is acyclic. With
    far_targets, look-ats aim only at keys far above everything (never vertical or degenerate)."""
    objs: list[ir.Object] = []
    if far_targets:
        for i in range(2):
            objs.append(ir.Object(f"far{i}", ir.Key(), track=(
                ir.ATState(0, 0, position=ir.PointPosition((500.0 + 300 * i, -400.0, 100.0 + 50 * i))),)))
    n = draw(st.integers(1, 4))
    for k in range(n):
        earlier = [o.name for o in objs]
        movers = [o.name for o in objs if not o.name.startswith("far")]
        geometry = draw(st.sampled_from([ir.Sphere(1.0), ir.Key(),
                                         ir.BSplineCurve(((0, 0, 0), (2, 1, 0), (3, -1, 2)), 2)]))
        parent = draw(st.one_of(st.none(), st.sampled_from(movers))) if movers else None
        states = []
        for ta, tb in draw(intervals(draw(st.integers(1, 4)))):
            pos_kind = draw(st.sampled_from(["none", "point", "ref"] if movers else ["none", "point"]))
            position: ir.Position | None = None
            if pos_kind == "point":
                position = ir.PointPosition(draw(point))
            elif pos_kind == "ref":
                position = ir.RefPosition(ir.Ref(draw(st.sampled_from(movers))))
            look = None
            targets = [e for e in earlier if e.startswith("far")] if far_targets else earlier
            if targets and draw(st.booleans()):
                look = ir.LookAt(ir.Ref(draw(st.sampled_from(targets))), "target")
            states.append(ir.ATState(
                ta, tb, draw(st.sampled_from(["C0", "C1"])), position, look,
                tuple(draw(st.lists(displacement(), max_size=2))),
                draw(st.floats(0.25, 2.0)), draw(st.floats(0.25, 2.0))))
        ref = ir.Ref(parent) if parent else None
        objs.append(ir.Object(f"o{k}", geometry, parent=ref, track=tuple(states)))
    return ir.Scene(objects=tuple(objs))


times = st.lists(st.floats(-1.0, 20.0), min_size=1, max_size=6)


@FAST
@given(scenes(), times)
@pytest.mark.slow
def test_every_basis_is_orthonormal_with_determinant_one(scene: ir.Scene, ts: list[float]):
    arrays = evaluate_frames(scene, np.array(ts))
    assert np.all(at.is_rigid(arrays.world, tol=1e-8))


@FAST
@given(scenes(), times)
@pytest.mark.slow
def test_vectorised_evaluation_equals_frame_by_frame(scene: ir.Scene, ts: list[float]):
    arrays = evaluate_frames(scene, np.array(ts))
    for k, t in enumerate(ts):
        frame = evaluate_frame(scene, t)
        for j, o in enumerate(frame.objects):
            assert o.exists == arrays.exists[k, j]
            np.testing.assert_allclose(o.world, arrays.world[k, j], atol=1e-9)


@FAST
@given(scenes(), times, st.data())
@pytest.mark.slow
def test_selective_evaluation_equals_whole_scene(scene: ir.Scene, ts: list[float], data: st.DataObject):
    name = data.draw(st.sampled_from([o.name for o in scene.objects]))
    whole = evaluate_frames(scene, np.array(ts))
    alone = evaluate_objects(scene, [name], np.array(ts))
    j = whole.index(name)
    np.testing.assert_array_equal(alone.exists[:, 0], whole.exists[:, j])
    np.testing.assert_allclose(alone.world[:, 0], whole.world[:, j], atol=1e-12)


@FAST
@given(scenes(far_targets=True), st.floats(-0.5, 18.0))
@pytest.mark.slow
def test_trajectories_are_continuous(scene: ir.Scene, t: float):
    delta = 1e-8
    arrays = evaluate_frames(scene, np.array([t, t + delta]))
    both = arrays.exists[0] & arrays.exists[1]
    jump = np.abs(arrays.world[1] - arrays.world[0]).max(axis=(-1, -2))
    assert np.all(jump[both] < 1e-4)
    assert np.all(arrays.world[~arrays.exists] == np.eye(4))  # what a non-existing object reports


@st.composite
def c1_tracks(draw: st.DrawFn) -> ir.Scene:
    """C1 tracks of positioned states with at most one constant-rate displacement each, so the
    finite differences (2.12)-(2.13) are exact and C1 in time must hold to rounding."""
    states = []
    for ta, tb in draw(intervals(draw(st.integers(2, 4)))):
        ds = tuple(draw(st.lists(displacement(("wheel", "translation", "rotate")), max_size=1)))
        states.append(ir.ATState(ta, tb, "C1", ir.PointPosition(draw(point)), None, ds))
    return ir.Scene(objects=(ir.Object("a", ir.Sphere(1.0), track=tuple(states)),))


@FAST
@given(c1_tracks())
@pytest.mark.slow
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
@pytest.mark.slow
def test_binary_search_slices_classify_like_the_track_rule(spans: list[tuple[float, float]], ts: list[float]):
    """`positioning.slices` (three binary searches) and `track.locate` (per time) agree, overlaps included."""
    from fdd_engine.time.positioning import slices
    from fdd_engine.time.track import TrackPlan, locate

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
