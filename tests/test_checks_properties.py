"""Properties of the checker over random (often broken) IR: it never raises, always points into the
input, is deterministic, and agrees with the graph about cycles."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_lang import checks, graph, ir
from fdd_lang.diagnostics import CODES, Severity
from fdd_lang.span import NO_SPAN, Span

_counter = itertools.count()


def _span() -> Span:
    n = next(_counter)
    return Span.of("p.fdd", n, 0, n, 3)


NAMES = ["a", "b", "c", "k", "cam", "A"]
nums = st.sampled_from([0.0, 1.0, 2.5, -1.0, 3.0, 4.0, 7.0, math.nan, math.inf, -math.inf, 1e308])
vec = st.tuples(nums, nums, nums)
small_vec = st.tuples(*[st.sampled_from([0.0, 1.0, -1.0, math.nan])] * 3)
names = st.sampled_from(NAMES)


@st.composite
def refs(draw) -> ir.Ref:
    return ir.Ref(draw(names), _span())


@st.composite
def at_states(draw) -> ir.ATState:
    pos = draw(st.one_of(st.none(), st.builds(lambda p: ir.PointPosition(p, _span()), small_vec),
                         st.builds(lambda r: ir.RefPosition(r, _span()), refs())))
    look = draw(st.one_of(st.none(), st.builds(lambda r, m: ir.LookAt(r, m, _span()), refs(),
                                               st.sampled_from(["target", "derivative"]))))
    dis = draw(st.lists(st.builds(lambda k, p: ir.Displacement(k, tuple(p), span=_span()),
                                  st.sampled_from(["wheel", "salto", "translation", "rotate"]),
                                  st.lists(nums, max_size=4)), max_size=2))
    return ir.ATState(draw(nums), draw(nums), position=pos, look_at=look, displacements=tuple(dis),
                      va=draw(nums), vb=draw(nums), span=_span())


@st.composite
def surface_states(draw) -> ir.SurfaceState:
    kind = draw(st.sampled_from(["color", "texture", "picture"]))
    return ir.SurfaceState(draw(nums), draw(nums), kind=kind, diffuse=draw(vec), exponent=draw(nums),
                           scale=draw(nums), picture=draw(st.sampled_from([None, "/no/such.png", "a\0b"])),
                           span=_span())


geometries = st.one_of(
    st.builds(ir.Sphere, nums), st.builds(ir.Cylinder, nums, nums), st.builds(ir.Plane, nums, nums),
    st.builds(ir.Light, vec, nums), st.builds(ir.Camera, nums, nums), st.just(ir.Key()),
    st.builds(lambda p, t: ir.HermiteCurve(tuple(p), tuple(t)), st.lists(small_vec, max_size=3),
              st.lists(small_vec, max_size=3)),
    st.builds(lambda p, d: ir.BSplineCurve(tuple(p), d), st.lists(small_vec, max_size=4), st.integers(-1, 4)),
    st.builds(lambda p, t: ir.ParabolaChain(tuple(p), tuple(t)), st.lists(small_vec, max_size=3),
              st.lists(nums, max_size=3)))


@st.composite
def objects(draw) -> ir.Object:
    return ir.Object(draw(names), draw(geometries), parent=draw(st.one_of(st.none(), refs())),
                     track=tuple(draw(st.lists(at_states(), max_size=4))),
                     surface=tuple(draw(st.lists(surface_states(), max_size=2))),
                     span=_span(), name_span=_span())


@st.composite
def scenes(draw) -> ir.Scene:
    objs = tuple(draw(st.lists(objects(), max_size=7)))
    cuts = tuple(draw(st.lists(st.builds(lambda t, r: ir.Cut(t, r, _span()), nums, refs()), max_size=2)))
    s = ir.Settings(duration=draw(st.one_of(st.none(), nums)), fps=draw(st.one_of(st.none(), nums)),
                    width=draw(st.sampled_from([0, 320])),
                    shading=draw(st.sampled_from(["phong", "wireframe"])), span=_span())
    return ir.Scene(objects=objs, cuts=cuts, settings=s)


def _spans(v: object, out: set[Span]) -> None:
    """Every span held anywhere in an IR value."""
    if isinstance(v, Span):
        out.add(v)
    elif isinstance(v, tuple):
        for x in v:
            _spans(x, out)
    elif hasattr(v, "__dataclass_fields__"):
        for f in v.__dataclass_fields__:
            _spans(getattr(v, f), out)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
@pytest.mark.slow
def test_checker_never_raises_and_points_into_the_input(scene: ir.Scene):
    out = checks.check_scene(scene)
    spans: set[Span] = set()
    _spans(scene, spans)
    for d in out:
        assert d.code in CODES
        assert d.severity is (Severity.WARNING if d.code.startswith("W") else Severity.ERROR)
        assert d.span != NO_SPAN and d.span in spans
        assert d.message
    assert out == sorted(out, key=lambda d: (d.span.file, d.span.start, d.span.end, d.code))
    assert checks.check_scene(scene) == out


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
@pytest.mark.slow
def test_checker_and_graph_agree_about_cycles(scene: ir.Scene):
    codes = {d.code for d in checks.check_scene(scene)}
    try:
        graph.evaluation_order(scene)
    except graph.CycleError:
        assert codes & {"E213", "E214"}
    else:
        assert not codes & {"E213", "E214"}
