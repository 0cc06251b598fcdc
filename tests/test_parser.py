"""Parsing and lowering real text: the thesis demo, the extended language, every code the front end owns."""

from __future__ import annotations

import pytest

from fdd_lang import compile_text, ir
from fdd_lang.span import Pos

DEMO = """FDDScript.Demo
NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 1 ) ( 5 7 C1 d "FDDDis.NewSalto" 1 0 0 1 ) ( 10 10 C1 p 1 5 1 )
NEW "FDDObj.ReadLight" t( 0 0 C1 p -4 2 2 )
NEW "FDDObj.ReadParabolaChain" 2 ( 0 0 0 ) ( -1 1 1 ) t( 0 0 C1 p 4 4 0 )
NEW "FDDObj.ReadPlane" t( 0 0 C1 p 1.5 5.5 0 )
NEW "FDDObj.ReadCylinder" 1 0.5 t( 0 0 C1 p 2 2 0 )
~
"""


def errors(text: str) -> list[tuple[str, tuple[int, int], tuple[int, int]]]:
    """(code, start, end) of every error, 0-based (line, character)."""
    r = compile_text(text)
    return [
        (d.code, (d.span.start.line, d.span.start.character), (d.span.end.line, d.span.end.character))
        for d in r.diagnostics
        if d.is_error
    ]


def codes(text: str) -> list[str]:
    return [c for c, _, _ in errors(text)]


# --------------------------------------------------------------------------- the thesis demo


def test_demo_compiles_without_diagnostics():
    r = compile_text(DEMO, "demo.fdd")
    assert r.ok and r.diagnostics == ()
    assert r.scene is not None and r.scene.title == "Demo"


def test_demo_lowers_to_the_right_objects():
    scene = compile_text(DEMO).scene
    assert [o.name for o in scene.objects] == ["sphere_1", "light_1", "parabola_1", "plane_1", "cylinder_1"]
    assert all(o.auto_named for o in scene.objects)
    sphere = scene.object("sphere_1")
    assert sphere.generator == "FDDObj.ReadSphere"
    assert sphere.geometry == ir.Sphere(1.0)
    s0, s1, s2 = sphere.track
    assert (s0.ta, s0.tb, s0.interpolation) == (0.0, 0.0, "C1")
    assert s0.position == ir.PointPosition((3.0, 0.0, 1.0))
    assert (s1.ta, s1.tb, s1.position) == (5.0, 7.0, None)
    assert s1.displacements == (ir.Displacement("salto", (1.0, 0.0, 0.0, 1.0), "FDDDis.NewSalto"),)
    assert s2.position == ir.PointPosition((1.0, 5.0, 1.0))
    assert scene.object("light_1").track[0].position.point == (-4.0, 2.0, 2.0)
    chain = scene.object("parabola_1").geometry
    assert chain == ir.ParabolaChain(((0.0, 0.0, 0.0), (-1.0, 1.0, 1.0)), (1.0,))
    assert scene.object("plane_1").track[0].position.point == (1.5, 5.5, 0.0)
    assert scene.object("cylinder_1").geometry == ir.Cylinder(1.0, 0.5)


def test_demo_spans_point_at_the_text():
    scene = compile_text(DEMO, "demo.fdd").scene
    sphere = scene.object("sphere_1")
    line = DEMO.split("\n")[1]
    assert sphere.name_span.file == "demo.fdd"
    assert sphere.name_span.start == Pos(1, line.index('"FDDObj.ReadSphere"'))
    s1 = sphere.track[1]
    assert s1.span.start == Pos(1, line.index("( 5 7"))
    assert s1.span.end == Pos(1, line.index(") ( 10") + 1)
    d = s1.displacements[0]
    assert line[d.span.start.character : d.span.end.character] == 'd "FDDDis.NewSalto" 1 0 0 1'
    p = sphere.track[0].position
    assert line[p.span.start.character : p.span.end.character] == "p 3 0 1"


def test_text_after_tilde_is_ignored():
    assert compile_text(DEMO + "this is prose, not FDD ( { \n").diagnostics == ()


def test_classic_variants_unquoted_generators_refs_and_velocities():
    text = (
        "NEW FDDObj.ReadSphere 2 t( 0 0 C0 p k l cam derivative va 0.5 vb 2 d FDDDis.NewWheel 0 0 1 2 )\n"
        'NEW "FDDObj.ReadCamera" 2 1.5 t( 0 0 C1 )\n'
        'NEW "FDDObj.ReadKey" t( 0 0 C1 p 1 2 3 )\n'
    )
    scene = compile_text(text).scene
    s = scene.object("sphere_1").track[0]
    assert s.interpolation == "C0"
    assert s.position == ir.RefPosition(ir.Ref("k"))
    assert s.look_at == ir.LookAt(ir.Ref("cam"), "derivative")
    assert (s.va, s.vb) == (0.5, 2.0)
    assert s.displacements[0] == ir.Displacement("wheel", (0.0, 0.0, 1.0, 2.0), "FDDDis.NewWheel")
    assert scene.object("camera_1").geometry == ir.Camera(2.0, 1.5)
    assert scene.object("key_1").geometry == ir.Key()


def test_auto_names_skip_names_taken_explicitly():
    text = 'sphere sphere_1 radius 3\nNEW "FDDObj.ReadSphere" 1 t( 0 0 C1 )\nNEW "FDDObj.ReadSphere" 2 t\n'
    names = [o.name for o in compile_text(text).scene.objects]
    assert names == ["sphere_1", "sphere_2", "sphere_3"]


def test_crlf_and_cr_line_ends_give_the_same_positions():
    lf = compile_text("sphere a radius 1\nsphere b radius x\n")
    crlf = compile_text("sphere a radius 1\r\nsphere b radius x\r\n")
    cr = compile_text("sphere a radius 1\rsphere b radius x\r")
    spans = {tuple(d.span.start for d in r.diagnostics if d.is_error) for r in (lf, crlf, cr)}
    assert spans == {(Pos(1, 16),)}


# --------------------------------------------------------------------------- the extended language

EXTENDED = """# a table with a ball on it
let r = 2 * pi
let up = (0, 0, 1)
scene { duration 10  fps 25  cyclic true  size 320 240  shading wireframe  spp 4
        ambient (0.1, 0.1, 0.1) title "t" }
key table at (1, 2, 0)
key k0 at (0, 0, 1) rotate up 90 in table
displacement dance = wheel(up, 0.5) translation((0, 0, 1))
sphere ball radius r / 4 in table {
  track {
    at 0: p k0
    at 5 .. 7: d salto((1, 0, 0), 1) d wheel(0, 0, 1, 2) C0 va 0 vb 0.5
    at 8: d dance
    at 10: p path l ball2 target
    at 11: p up * 2
  }
  surface {
    at 0: color diffuse (1, 0, 0) specular (1, 1, 1) emission (0, 0, 0.5) exponent 20
    at 5 .. 6: texture chessboard scale 2 C1
    at 8: picture "wood.png"
  }
}
sphere ball2
light lamp color (1, 1, 0.9) intensity 2 at (-4, 2, 5)
camera cam1 distance 2 magnification 1.5 at (10, 0, 2) { track { at 0: l ball target } }
plane floor size 4 3
cylinder post radius 0.2 height 3
curve path hermite { (0,0,0) tangent (1,0,0)  (4,0,2) tangent (0,1,0) }
curve s2 bspline degree 2 in table { (0,0,0) (1,2,0) (3,3,1) }
chain hop parabola { (0,0,0) (2,0,0) (4,0,0) } times (1, 0.8)
cut 0 cam1
cut 2.5 cam1
"""


def test_extended_scene_lowers_every_construct(tmp_path):
    r = compile_text(EXTENDED, "x.fdd", base_dir=str(tmp_path))
    assert [d.code for d in r.diagnostics if d.is_error] == ["E403"]  # wood.png does not exist
    scene = r.scene
    st = scene.settings
    assert (st.duration, st.fps, st.cyclic, st.width, st.height, st.shading, st.spp) == (
        10.0,
        25.0,
        True,
        320,
        240,
        "wireframe",
        4,
    )
    assert st.ambient == (0.1, 0.1, 0.1) and scene.title == "t"
    k0 = scene.object("k0")
    assert k0.parent == ir.Ref("table") and k0.geometry == ir.Key()
    assert k0.track == (
        ir.ATState(
            0,
            0,
            "C1",
            ir.PointPosition((0.0, 0.0, 1.0)),
            displacements=(ir.Displacement("rotate", (0.0, 0.0, 1.0, 90.0)),),
        ),
    )
    ball = scene.object("ball")
    assert ball.geometry.radius == pytest.approx(3.14159265 / 2)
    t = ball.track
    assert t[0].position == ir.RefPosition(ir.Ref("k0"))
    assert t[1] == ir.ATState(
        5,
        7,
        "C0",
        None,
        None,
        (ir.Displacement("salto", (1.0, 0.0, 0.0, 1.0)), ir.Displacement("wheel", (0.0, 0.0, 1.0, 2.0))),
        0.0,
        0.5,
    )
    assert t[2].displacements == (
        ir.Displacement("wheel", (0.0, 0.0, 1.0, 0.5)),
        ir.Displacement("translation", (0.0, 0.0, 1.0)),
    )
    assert t[3].position == ir.RefPosition(ir.Ref("path")) and t[3].look_at == ir.LookAt(ir.Ref("ball2"))
    assert t[4].position == ir.PointPosition((0.0, 0.0, 2.0))
    s = ball.surface
    assert s[0] == ir.SurfaceState(
        0, 0, "C0", "color", (1.0, 0.0, 0.0), (1.0, 1.0, 1.0), (0.0, 0.0, 0.5), 20.0
    )
    assert (s[1].kind, s[1].texture, s[1].scale, s[1].interpolation, s[1].tb) == (
        "texture",
        "chessboard",
        2.0,
        "C1",
        6.0,
    )
    assert s[2].kind == "picture" and s[2].picture == str(tmp_path / "wood.png")
    assert scene.object("ball2").geometry == ir.Sphere(1.0)
    assert scene.object("lamp").geometry == ir.Light((1.0, 1.0, 0.9), 2.0)
    cam = scene.object("cam1")
    assert cam.geometry == ir.Camera(2.0, 1.5)
    assert cam.track == (
        ir.ATState(0, 0, position=ir.PointPosition((10.0, 0.0, 2.0)), look_at=ir.LookAt(ir.Ref("ball"))),
    )  # the `at` shorthand merged
    assert scene.object("floor").geometry == ir.Plane(4.0, 3.0)
    assert scene.object("post").geometry == ir.Cylinder(0.2, 3.0)
    assert scene.object("path").geometry == ir.HermiteCurve(((0, 0, 0), (4, 0, 2)), ((1, 0, 0), (0, 1, 0)))
    s2 = scene.object("s2")
    assert s2.geometry == ir.BSplineCurve(((0, 0, 0), (1, 2, 0), (3, 3, 1)), 2) and s2.parent == ir.Ref(
        "table"
    )
    assert scene.object("hop").geometry == ir.ParabolaChain(((0, 0, 0), (2, 0, 0), (4, 0, 0)), (1.0, 0.8))
    assert scene.cuts == (ir.Cut(0.0, ir.Ref("cam1")), ir.Cut(2.5, ir.Ref("cam1")))


def test_block_comments_and_line_comments_are_ignored():
    text = "(* a block\n comment *) sphere a (* inline *) radius 2 # trailing\n"
    r = compile_text(text)
    assert [d.code for d in r.diagnostics if d.is_error] == []
    assert r.scene.object("a").geometry == ir.Sphere(2.0)


def test_expressions_fold_with_precedence_and_functions():
    text = (
        "let a = -2 ^ 2 + 10 / 4 * 2\nlet v = (1, 2, 3) * 2 - (0, 0, 6)\nlet c = cos(60 * deg) + sqrt(16)\n"
        "let n = norm(cross((1, 0, 0), (0, 1, 0)))\n"
        "sphere s radius a at v { track { at c: p (n, 0, min(3, 4)) } }\n"
    )
    scene = compile_text(text).scene
    s = scene.object("s")
    assert s.geometry.radius == pytest.approx(-4 + 5)
    assert s.track[0].position.point == (2.0, 4.0, 0.0)
    assert s.track[1].ta == pytest.approx(4.5)
    assert s.track[1].position.point == (1.0, 0.0, 3.0)


def test_a_constant_shadows_an_object_name_in_p():
    text = "let here = (1, 2, 3)\nkey here2\nsphere a { track { at 0: p here at 1: p here2 } }\n"
    t = compile_text(text).scene.object("a").track
    assert t[0].position == ir.PointPosition((1.0, 2.0, 3.0))
    assert t[1].position == ir.RefPosition(ir.Ref("here2"))


# --------------------------------------------------------------------------- each code, with its range


@pytest.mark.parametrize(
    ("text", "code", "start", "end"),
    [
        ("sphere a radius 1 radius", "E103", (0, 24), (0, 24)),
        ("sphere a radius 1 {\n  track { at 0: p (1, 2, 3) }\n", "E103", (2, 0), (2, 0)),
        ("sphere a radius 1 in }\n", "E101", (0, 21), (0, 22)),
        ("sphere a { track { at 0 p (1, 2, 3) } }", "E101", (0, 24), (0, 25)),
        ("hello\nsphere a", "E101", (0, 0), (0, 5)),
        ("sphere a radius 1 $", "E102", (0, 18), (0, 19)),
        ('include "parts', "E104", (0, 8), (0, 14)),
        ("sphere a radius 1\n(* never closed\nsphere b", "E104", (1, 0), (1, 2)),
        ('NEW "FDDObj.ReadTeapot" 1 t( 0 0 C1 )', "E201", (0, 4), (0, 23)),
        ("curve c spiral { (0,0,0) (1,1,1) }", "E201", (0, 8), (0, 14)),
        ('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 d "FDDDis.NewTwist" 1 )', "E202", (0, 38), (0, 55)),
        ("sphere a { track { at 0: d twirl((0,0,1), 1) } }", "E202", (0, 27), (0, 32)),
        ("sphere a { track { at 0: d dance } }", "E202", (0, 27), (0, 32)),
        ("sphere a { surface { at 0: texture marble } }", "E203", (0, 35), (0, 41)),
        ('NEW "FDDObj.ReadCylinder" 1 t( 0 0 C1 )', "E204", (0, 4), (0, 25)),
        ('NEW "FDDObj.ReadSphere" 1 2 3 t( 0 0 C1 )', "E204", (0, 26), (0, 29)),
        ('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 d "FDDDis.NewWheel" 0 0 1 )', "E204", (0, 36), (0, 61)),
        ('NEW "FDDObj.ReadParabolaChain" 3 ( 0 0 0 ) ( 1 1 1 ) t( 0 0 C1 )', "E204", (0, 31), (0, 52)),
        ("sphere a { track { at 0: d salto((1,0,0)) } }", "E204", (0, 25), (0, 41)),
        ("sphere a radius (1, 2, 3)", "E205", (0, 16), (0, 25)),
        ("sphere a height 2", "E205", (0, 9), (0, 15)),
        ('NEW "FDDObj.ReadSphere" ( 1 ) t( 0 0 C1 )', "E205", (0, 24), (0, 29)),
        ("sphere a radius r", "E206", (0, 16), (0, 17)),
        ("let x = foo(1)", "E206", (0, 8), (0, 11)),
        ('NEW "FDDObj.ReadSphere" 1 t( 0 0 C2 )', "E304", (0, 33), (0, 35)),
        ("sphere a { track { at 0: C3 } }", "E304", (0, 25), (0, 27)),
        ("scene { shading toon }", "E306", (0, 16), (0, 20)),
        ("scene { frames 2.5 }", "E306", (0, 15), (0, 18)),
        ("scene { fps 25 }\nscene { fps 30 }", "E306", (1, 8), (1, 11)),
        ('include "missing.fdd"', "E401", (0, 8), (0, 21)),
    ],
)
def test_each_code_has_its_exact_range(text, code, start, end, tmp_path):
    found = [e for e in errors(text) if e[0] == code]
    assert found == [(code, start, end)], errors(text)


def test_include_cycle_and_include_of_objects(tmp_path):
    (tmp_path / "a.fdd").write_text('include "b.fdd"\nsphere from_a\n')
    (tmp_path / "b.fdd").write_text('include "a.fdd"\nlet r = 3\nsphere from_b radius r\n')
    main = tmp_path / "main.fdd"
    main.write_text('include "a.fdd"\nsphere here radius r\n')
    from fdd_lang import compile_file

    r = compile_file(str(main))
    cycle = [d for d in r.diagnostics if d.code == "E402"]
    assert len(cycle) == 1 and cycle[0].span.file == str(tmp_path / "b.fdd")
    assert (cycle[0].span.start, cycle[0].span.end) == (Pos(0, 8), Pos(0, 15))
    names = [o.name for o in r.scene.objects]
    assert names == ["from_b", "from_a", "here"]
    assert r.scene.object("here").geometry.radius == 3.0  # constants of included files are visible
    assert r.scene.object("from_b").span.file == str(tmp_path / "b.fdd")


def test_a_file_included_twice_is_inlined_once(tmp_path):
    (tmp_path / "part.fdd").write_text("key k\n")
    main = tmp_path / "m.fdd"
    main.write_text('include "part.fdd"\ninclude "part.fdd"\n')
    from fdd_lang import compile_file

    assert [o.name for o in compile_file(str(main)).scene.objects] == ["k"]


# --------------------------------------------------------------------------- recovery


def test_three_independent_mistakes_give_exactly_three_errors():
    text = (
        "FDDScript.Demo\n"
        'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 x 1 ) ( 5 7 C1 )\n'  # x is not a number
        'NEW "FDDObj.ReadSpere" t( 0 0 C1 p 1 1 1 )\n'  # unknown generator
        'NEW "FDDObj.ReadLight" t( 0 0 C1 p -4 2 2 ) ( 3 3 C7 )\n'  # bad interpolation
        "~\n"
    )
    c7 = text.split("\n")[3].index("C7")
    assert errors(text) == [
        ("E101", (1, 40), (1, 41)),
        ("E201", (2, 4), (2, 22)),
        ("E304", (3, c7), (3, c7 + 2)),
    ]
    scene = compile_text(text).scene  # best effort: the broken state is dropped, the rest kept
    assert [o.name for o in scene.objects] == ["sphere_1", "light_1"]
    assert [s.ta for s in scene.object("sphere_1").track] == [0.0, 5.0]


def test_three_mistakes_in_extended_statements():
    text = (
        "sphere a radius 1 heigth 2\n"
        "sphere b { track { at 0: p (1, 2) at 1: p (0, 0, 0) } }\n"
        "light l1 intensity (1, 1, 1)\n"
    )
    assert errors(text) == [
        ("E101", (0, 18), (0, 24)),
        ("E101", (1, 32), (1, 33)),
        ("E205", (2, 19), (2, 28)),
    ]
    b = compile_text(text).scene.object("b")
    assert [s.ta for s in b.track] == [0.0, 1.0]  # recovery kept the second state


def test_a_missing_brace_costs_one_error_and_the_next_statement_survives():
    text = "sphere a radius 1 {\n  track { at 0: p (1, 2, 3) }\nlight l1 at (0, 0, 5)\n"
    assert errors(text) == [("E101", (2, 0), (2, 5))]
    scene = compile_text(text).scene
    assert [o.name for o in scene.objects] == ["a", "l1"]
    assert scene.object("a").track[0].position.point == (1.0, 2.0, 3.0)


def test_no_cascade_after_bad_character_or_open_string():
    assert codes("sphere b@ll radius 1\nlight l1\n") == ["E102"]
    assert codes('sphere c radius "x\nlight l1\n') == ["E104"]


def test_a_missing_colon_is_inserted():
    r = compile_text("sphere a { track { at 0 p (1, 2, 3) } }\nlight l1\n")
    assert [d.message for d in r.diagnostics if d.is_error] == ["expected ':' before 'p'"]
    assert r.scene.object("a").track[0].position.point == (1.0, 2.0, 3.0)


def test_reserved_words_are_explained():
    r = compile_text("sphere d radius 1\n")
    assert [d.message for d in r.diagnostics if d.is_error] == [
        "'d' is a reserved word and cannot be used as a name here"
    ]


def test_semantic_errors_after_a_syntax_error_in_the_same_statement_are_not_reported():
    # `radius q` (undefined) comes after the broken `at 0 0:` and is not reported: one mistake, one error
    assert codes("sphere a { track { at 0 0: p (1, 2, 3) } } \nsphere b radius q\n") == ["E101", "E206"]
    assert codes("sphere a { track { at 0 : p (1, 2 q) d nope } }\n") == ["E101"]


@pytest.mark.parametrize(
    "text",
    [
        "",
        "\n\n",
        "~",
        "# only a comment",
        "\x00\x01\x02",
        "((((((((",
        "}}}}",
        "NEW",
        "NEW NEW NEW",
        "let",
        "sphere",
        "at 0: p",
        '"""',
        "(*",
        "*)",
        "let a = " + "(" * 200 + "1" + ")" * 200,
        "\ufeff\u2028sphere a",
    ],
)
def test_the_parser_never_raises(text):
    r = compile_text(text)
    assert r.scene is not None
    for d in r.diagnostics:
        assert d.span.start <= d.span.end


def test_near_misses_get_a_suggestion():
    def messages(text: str) -> list[str]:
        return [d.message for d in compile_text(text).diagnostics if d.is_error]

    assert "(did you mean 'height'?)" in messages("cylinder c radius 1 heigth 2")[0]
    assert "(did you mean 'FDDObj.ReadSphere'?)" in messages('NEW "FDDObj.ReadSpher" 1 t')[0]
    assert "(did you mean 'chessboard'?)" in messages("sphere a { surface { at 0: texture chesboard } }")[0]
    assert "did you mean" not in messages('NEW "FDDObj.ReadTeapot" 1 t')[0]


def test_rotate_is_both_a_parameter_and_a_displacement():
    t = (
        compile_text("key k rotate (0, 0, 1) 45 { track { at 1: d rotate((1, 0, 0), 90) } }")
        .scene.object("k")
        .track
    )
    assert t[0].displacements == (ir.Displacement("rotate", (0.0, 0.0, 1.0, 45.0)),)
    assert t[1].displacements == (ir.Displacement("rotate", (1.0, 0.0, 0.0, 90.0)),)


def test_absurdly_deep_expressions_are_one_error():
    text = "let a = " + "-" * 5000 + "1\nsphere s radius a\nlight lamp\n"
    assert codes(text) == ["E205"]
