"""Property: generated scenes -> text -> IR is the same IR, and so is the formatted text's IR."""

from __future__ import annotations

import os
import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_lang import compile_text, ir
from fdd_lang.fmt import format_text
from fdd_lang.keywords import EXTENDED_KEYWORDS
from fdd_lang.kinds import TEXTURES
from fdd_lang.unparse import scene_to_text

_f = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
_pos = st.floats(min_value=0.01, max_value=1e4, allow_nan=False, allow_infinity=False)
_v = st.tuples(_f, _f, _f)
_t = st.floats(min_value=0, max_value=100, allow_nan=False)
_names = (
    st.text(string.ascii_lowercase, min_size=1, max_size=6)
    .filter(lambda n: n not in EXTENDED_KEYWORDS and n not in ("pi", "e", "deg"))
    .map(lambda n: "o_" + n)
)


@st.composite
def _displacement(draw) -> ir.Displacement:
    kind = draw(st.sampled_from(["wheel", "salto", "translation", "rotate"]))
    n = 3 if kind == "translation" else 4
    return ir.Displacement(kind, tuple(draw(st.lists(_f, min_size=n, max_size=n))))


@st.composite
def _at_state(draw, names: list[str]) -> ir.ATState:
    ta = draw(_t)
    tb = ta + draw(st.sampled_from([0.0, 0.5, 2.0]))
    pos = draw(
        st.one_of(
            st.none(),
            _v.map(ir.PointPosition),
            st.sampled_from(names).map(lambda n: ir.RefPosition(ir.Ref(n))),
        )
    )
    look = draw(
        st.one_of(
            st.none(),
            st.builds(
                lambda n, m: ir.LookAt(ir.Ref(n), m),
                st.sampled_from(names),
                st.sampled_from(["target", "derivative"]),
            ),
        )
    )
    return ir.ATState(
        ta,
        tb,
        draw(st.sampled_from(["C0", "C1"])),
        pos,
        look,
        tuple(draw(st.lists(_displacement(), max_size=2))),
        draw(_pos),
        draw(_pos),
    )


@st.composite
def _surface_state(draw) -> ir.SurfaceState:
    ta = draw(_t)
    kind = draw(st.sampled_from(["color", "texture", "picture"]))
    return ir.SurfaceState(
        ta,
        ta + draw(st.sampled_from([0.0, 1.0])),
        draw(st.sampled_from(["C0", "C1"])),
        kind,
        draw(_v),
        draw(_v),
        draw(_v),
        draw(_pos),
        draw(st.sampled_from(sorted(TEXTURES))) if kind == "texture" else None,
        "/pictures/" + draw(st.text(string.ascii_letters, min_size=1, max_size=5)) + ".png"
        if kind == "picture"
        else None,
        draw(_pos),
    )


@st.composite
def _geometry(draw) -> ir.Geometry:
    pts = st.lists(_v, min_size=4, max_size=5).map(tuple)
    return draw(
        st.one_of(
            st.builds(ir.Sphere, _pos),
            st.builds(ir.Cylinder, _pos, _pos),
            st.builds(ir.Plane, _pos, _pos),
            st.builds(ir.Light, _v, _pos),
            st.builds(ir.Camera, _pos, _pos),
            st.just(ir.Key()),
            pts.map(lambda p: ir.HermiteCurve(p, p)),
            pts.map(lambda p: ir.BSplineCurve(p, 3)),
            pts.map(lambda p: ir.ParabolaChain(p, (1.5,) * (len(p) - 1))),
        )
    )


@st.composite
def _scene(draw) -> ir.Scene:
    names = draw(st.lists(_names, min_size=1, max_size=5, unique=True))
    objects = []
    for i, n in enumerate(names):
        parent = draw(st.one_of(st.none(), st.sampled_from(names[:i] or names).map(ir.Ref)))
        objects.append(
            ir.Object(
                n,
                draw(_geometry()),
                parent,
                tuple(draw(st.lists(_at_state(names), max_size=3))),
                tuple(draw(st.lists(_surface_state(), max_size=2))),
            )
        )
    if draw(st.booleans()):  # a classic, auto-named object too
        objects.append(
            ir.Object(
                "sphere_1",
                ir.Sphere(draw(_pos)),
                None,
                (
                    ir.ATState(
                        0,
                        0,
                        "C1",
                        ir.PointPosition(draw(_v)),
                        None,
                        (ir.Displacement("salto", (1.0, 0.0, 0.0, 2.0), "FDDDis.NewSalto"),),
                    ),
                ),
                generator="FDDObj.ReadSphere",
                auto_named=True,
            )
        )
    stt = ir.Settings(
        draw(st.one_of(st.none(), _pos)),
        draw(st.one_of(st.none(), _pos)),
        draw(st.one_of(st.none(), st.integers(1, 500))),
        draw(st.booleans()),
        draw(st.integers(1, 2000)),
        draw(st.integers(1, 2000)),
        draw(st.sampled_from(["phong", "wireframe"])),
        draw(st.integers(1, 64)),
        draw(st.one_of(st.none(), _v)),
    )
    cuts = tuple(
        ir.Cut(draw(_t), ir.Ref(draw(st.sampled_from(names)))) for _ in range(draw(st.integers(0, 2)))
    )
    title = draw(st.one_of(st.none(), st.text(string.ascii_letters + " ", max_size=8)))
    return ir.Scene(tuple(objects), cuts, stt, title)


@settings(
    max_examples=int(os.environ.get("FDD_HYPOTHESIS_EXAMPLES", "80")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(_scene())
@pytest.mark.slow
def test_scene_text_scene_and_formatted_text_scene_are_equal(scene):
    text = scene_to_text(scene)
    r = compile_text(text, "gen.fdd", base_dir="/")
    assert not [
        d
        for d in r.diagnostics
        if d.code in ("E101", "E102", "E103", "E104") or d.code.startswith("E2") and d.code < "E210"
    ], (text, r.diagnostics)
    assert r.scene == scene, text
    out, diags = format_text(text)
    assert diags == [] and out == text  # the written text is already in canonical layout
    assert compile_text(out, "gen.fdd", base_dir="/").scene == scene
