"""The IR's contract: immutable, spans outside equality, JSON round trip with a version."""

import dataclasses

import pytest

from fdd_lang import ir
from fdd_lang.span import Span


def _scene(span: Span) -> ir.Scene:
    k = ir.Object("k0", ir.Key(), track=(ir.ATState(0, 0, position=ir.PointPosition((1.0, 2.0, 3.0))),))
    ball = ir.Object(
        "ball", ir.Sphere(1.0), span=span,
        track=(ir.ATState(0, 0, position=ir.RefPosition(ir.Ref("k0", span))),
               ir.ATState(5, 7, displacements=(ir.Displacement("wheel", (0, 0, 1, 2), span=span),)),
               ir.ATState(10, 10, look_at=ir.LookAt(ir.Ref("k0"), "target"))),
        surface=(ir.SurfaceState(0, 0, kind="texture", texture="chessboard"),))
    cam = ir.Object("cam", ir.Camera(2.0, 1.5))
    return ir.Scene(objects=(k, ball, cam), cuts=(ir.Cut(0.0, ir.Ref("cam")),),
                    settings=ir.Settings(duration=10.0, frames=25))


def test_json_round_trip_is_equal_and_keeps_spans():
    span = Span.of("a.fdd", 1, 2, 1, 9)
    scene = _scene(span)
    back = ir.Scene.loads(scene.dumps())
    assert back == scene
    assert back.object("ball").span == span
    assert back.to_json()["version"] == ir.IR_VERSION


def test_spans_do_not_take_part_in_equality():
    assert _scene(Span.of("a.fdd", 0, 0, 0, 1)) == _scene(Span.of("b.fdd", 5, 5, 6, 6))


def test_ir_is_frozen():
    scene = _scene(Span.of("a.fdd", 0, 0, 0, 1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.objects[0].name = "x"  # type: ignore[misc]


def test_unknown_version_is_refused():
    d = _scene(Span.of("a.fdd", 0, 0, 0, 1)).to_json()
    d["version"] = 99
    with pytest.raises(ValueError, match="version"):
        ir.Scene.from_json(d)


def test_fast_new_makes_what_init_makes_and_refuses_what_it_cannot():
    from fdd_lang.span import Anchor, AnchoredSpan, anchored, fast_new

    where = anchored("f.fdd", Anchor(3), (0, 1, 2, 4))
    assert where == AnchoredSpan("f.fdd", Anchor(3), 0, 1, 2, 4) and where.end.line == 5
    make = fast_new(ir.ATState)
    args = (0.5, 2.0, "C0", ir.PointPosition((1.0, 2.0, 3.0), where), None, (), 1.0, 2.0, where)
    assert make(*args) == ir.ATState(*args)
    with pytest.raises(TypeError, match="takes 9 positional values"):
        make(0.5, 2.0)
    with pytest.raises(TypeError, match="keywords"):
        make(*args[:8], span=where)

    @dataclasses.dataclass(frozen=True, slots=True)
    class Plain:
        x: int

    with pytest.raises(TypeError, match="fast_new is for fast_init classes"):
        fast_new(Plain)
