"""The hover's plain parts: PNG encoding read back by OpenImageIO, the timeline strip's and the path
view's pixels, the vocabulary's completeness, classic positional roles, and the image cache's
version rules."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest
from fdd_lsp import canvas, pathview, png, snapshot, timeline, vocabulary
from fdd_lsp.hovercache import ImageCache, Prewarmer, Stale
from fdd_lsp.hovertext import Picture, hover_content, texture_swatch
from fdd_lsp.locate import NumberHit, ObjectHit, classic_roles, locate, tokens

from fdd_engine.render.camera import View
from fdd_engine.time import evaluate_objects
from fdd_lang import registry
from fdd_lang.compiler import compile_file, compile_text
from fdd_lang.span import Pos

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _rgb8(c) -> np.ndarray:
    return np.round(np.asarray(c) * 255).astype(np.uint8)


def test_png_round_trip_through_openimageio(tmp_path):
    rng = np.random.default_rng(7)
    img = rng.integers(0, 256, size=(37, 53, 3), dtype=np.uint8)
    f = tmp_path / "x.png"
    f.write_bytes(png.encode_png(img))
    inp = oiio.ImageInput.open(str(f))
    assert inp is not None and (inp.spec().width, inp.spec().height, inp.spec().nchannels) == (53, 37, 3)
    assert np.array_equal(inp.read_image("uint8"), img)
    inp.close()
    assert png.data_uri(b"\x89PNG").startswith("data:image/png;base64,iVBORw")
    with pytest.raises(ValueError, match="H, W, 3"):
        png.encode_png(np.zeros((4, 4), dtype=np.uint8))


def test_timeline_bars_cuts_and_highlight_where_the_layout_says():
    scene = compile_text("""\
sphere s {
  track {
    at 1 .. 3: p (0, 0, 0)
    at 6: p (1, 0, 0)
  }
  surface {
    at 2 .. 4: color diffuse (1, 0, 0)
  }
}
camera c at (0, -5, 1)
cut 5 c
""").scene
    s = scene.object("s")
    img = png.to_rgb8(timeline.strip(s, scene.cuts, 10.0, ("at", 1)))
    lay = timeline.Layout(480, 72, 10.0)
    at_y = sum(lay.row("at")) // 2 - 3
    sf_y = sum(lay.row("surface")) // 2 - 2
    cut_y = sum(lay.row("cut")) // 2
    assert (img[at_y, int(lay.x(2.0))] == _rgb8(canvas.AT_BAR)).all()
    assert (img[at_y, int(lay.x(6.0))] == _rgb8(canvas.HIGHLIGHT)).all()
    assert (img[at_y, int(lay.x(4.5))] == _rgb8(canvas.BACKGROUND)).all()
    assert (img[sf_y, int(lay.x(3.0))] == _rgb8(canvas.SURFACE_BAR)).all()
    assert (img[cut_y, int(lay.x(5.0))] == _rgb8(canvas.CUT)).all()
    assert (img[cut_y, int(lay.x(3.0))] == _rgb8(canvas.BACKGROUND)).all()


def test_path_view_marks_the_keys_where_the_fitted_view_projects_them():
    r = compile_file(EXAMPLES / "thesis_demo.fdd")
    pv = pathview.path_view(r.scene, "sphere_1", 10.0, highlight=2)
    assert pv.image.shape == (200, 320, 3)
    img = png.to_rgb8(pv.image)
    world = evaluate_objects(r.scene, ["sphere_1"], np.array([0.0, 5.0, 10.0])).world[:, 0, :3, 3]
    assert np.allclose(world[[0, 2]], [[3, 0, 1], [1, 5, 1]])
    for i, (x, y) in enumerate(pv.keys):
        assert 0 <= x < 320 and 0 <= y < 200
        colour = _rgb8(canvas.HIGHLIGHT if i == 2 else pathview.KEY)
        assert (img[int(y), int(x)] == colour).all(), i
    assert len(png.encode_png(img)) < 40_000


def test_fitted_view_sees_every_point():
    pts = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 5], [-3, -4, 2]], dtype=float)
    v: View = snapshot.fitted_view(pts, 320, 200)
    pix, front = snapshot.project_points(v, pts)
    assert front.all() and (pix >= 0).all() and (pix[:, 0] < 320).all() and (pix[:, 1] < 200).all()


def test_vocabulary_documents_every_registry_entry():
    for gen in registry.PRIMITIVES:
        e = vocabulary.generator(gen)
        assert e is not None and e.doc and e.names == registry.PRIMITIVES[gen].params
    for gen, d in registry.CLASSIC_DISPLACEMENTS.items():
        e = vocabulary.generator(f'"{gen}"')
        assert e.what == "classic displacement" and e.names == e.flat_names
        assert len(e.flat_names) == sum(3 if s == "v" else 1 for s in d.signature)
        ext = next(n for n, x in registry.DISPLACEMENTS.items() if x.kind == d.kind)
        assert vocabulary.displacement_params(ext) == e.flat_names  # one naming in both dialects
    for name in registry.DISPLACEMENTS:
        assert vocabulary.displacement(name).doc
    for name in registry.TEXTURES:
        e = vocabulary.texture(name)
        assert e is not None and len(e.doc) > 20
        sw = texture_swatch(name, 1.0)
        assert sw.shape == (96, 96, 3) and np.ptp(sw) > 0.1, name
    for kind in (*registry.OBJECT_PARAMS, "hermite", "bspline", "parabola"):
        assert vocabulary.kind(kind) is not None
    assert vocabulary.texture("plaid") is None and vocabulary.generator("FDDObj.ReadTorus") is None


def test_classic_roles_of_every_number():
    text = 'NEW "FDDObj.ReadParabolaChain" 2 ( 0 0 0 ) ( -1 1 1 ) t( 0 1 C0 p 4 4 0 va 2 ) ' \
           '( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 -0.5 )'
    toks = tokens([text], 0, 0)
    roles = classic_roles(toks)
    named = [(toks[i].tok.text, r[0]) for i, r in sorted(roles.items())]
    assert named == [
        ("2", "tips (number of points)"), ("0", "point 1.x"), ("0", "point 1.y"), ("0", "point 1.z"),
        ("-", "point 2.x"), ("1", "point 2.x"), ("1", "point 2.y"), ("1", "point 2.z"),
        ("0", "ta"), ("1", "tb"), ("4", "p.x (position in the parent's CS)"),
        ("4", "p.y (position in the parent's CS)"), ("0", "p.z (position in the parent's CS)"),
        ("2", "va (approach velocity)"), ("2", "ta"), ("3", "tb"),
        ("0", "ax of FDDDis.NewWheel"), ("0", "ay of FDDDis.NewWheel"), ("1", "az of FDDDis.NewWheel"),
        ("-", "frequency of FDDDis.NewWheel"), ("0.5", "frequency of FDDDis.NewWheel")]
    r = compile_text(text, "<t>")
    assert isinstance(locate(r.scene, "<t>", [text], Pos(0, 1)), ObjectHit)  # on NEW
    hit = locate(r.scene, "<t>", [text], Pos(0, text.index("-0.5") + 2))
    assert isinstance(hit, NumberHit) and hit.role == "frequency of FDDDis.NewWheel"
    assert hit.where == "state 2 of parabola_1"


def test_hover_text_of_a_parented_object():
    text = "key k at (0, 0, 1)\nsphere ball radius 0.5 in k {\n  track {\n    at 0: p (1, 0, 0)\n  }\n}\n"
    r = compile_text(text, "<t>")
    c = hover_content(r.scene, "<t>", text.split("\n"), Pos(1, 9), 10.0)
    assert "**`ball`** · sphere (radius 0.5)" in c.markdown
    assert "CS: `ball` → `k` → world" in c.markdown
    assert [p.size for p in c.pictures] == [(480, 72), (320, 200)]
    assert hover_content(r.scene, "<t>", text.split("\n"), Pos(1, 20), 10.0) is None  # on "radius"


def test_hover_on_a_displacement_declaration():
    text = "displacement dance = wheel((0, 0, 1), 0.5) salto((1, 0, 0), 1)\n"
    r = compile_text(text, "<t>")
    c = hover_content(r.scene, "<t>", text.split("\n"), Pos(0, text.index("salto") + 2), 10.0)
    assert c is not None and "**salto** · displacement" in c.markdown and "`turns`" in c.markdown
    assert hover_content(r.scene, "<t>", text.split("\n"), Pos(0, 15), 10.0) is None  # the name


def test_hover_on_a_named_displacement_in_a_state():
    text = ("displacement dance = wheel((0, 0, 1), 0.5) salto((1, 0, 0), 1)\n"
            "sphere s {\n  track {\n    at 0 .. 2: p (0, 0, 1) d dance\n  }\n}\n")
    r = compile_text(text, "<t>")
    c = hover_content(r.scene, "<t>", text.split("\n"), Pos(3, text.split("\n")[3].index("dance") + 1), 10.0)
    assert "**dance** · named displacement" in c.markdown
    assert "wheel(0, 0, 1, 0.5), salto(1, 0, 0, 1)" in c.markdown


def _picture(key: str, gate: threading.Event | None = None,
             started: threading.Event | None = None) -> Picture:
    def render():
        if started is not None:
            started.set()
        if gate is not None:
            gate.wait(5)
        return np.zeros((4, 4, 3))
    return Picture((key,), key, (4, 4), render)


def test_image_cache_shares_renders_and_drops_superseded_versions():
    cache = ImageCache(workers=1)
    gate, started = threading.Event(), threading.Event()
    a = cache.request("u", 1, _picture("a", gate, started))
    assert cache.request("u", 1, _picture("a")) is a  # the same render, while it runs
    stale = cache.request("u", 1, _picture("b"))  # queued behind "a"
    assert started.wait(5)
    cache.note_version("u", 2)  # the document moves on before "b" starts
    gate.set()
    assert a.result(5).startswith("data:image/png;base64,")
    with pytest.raises(Stale):
        stale.result(5)
    assert cache.get("u", 1, _picture("b")) is None
    done = cache.request("u", 2, _picture("b"))
    assert done.result(5) == cache.request("u", 2, _picture("b")).result(0)
    assert cache.rendered == 2
    cache.shutdown()


def test_prewarmer_renders_the_last_hovers_for_a_new_version_once_edits_pause():
    cache = ImageCache(workers=1)
    warm = Prewarmer(cache, delay=0.05)
    seen: list[object] = []

    def pictures_for(analysis):
        seen.append(analysis)
        return (_picture(f"p{analysis}"),)

    warm.changed("u", 1, "v1")  # nothing hovered yet: nothing to warm
    warm.remember_hover("u", pictures_for)
    for v in (2, 3, 4):  # a burst of edits renders once, for the last version
        warm.changed("u", v, f"v{v}")
    deadline = time.monotonic() + 5
    while cache.get("u", 4, _picture("pv4")) is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert cache.get("u", 4, _picture("pv4")) is not None
    assert seen == ["v4"]
    cache.shutdown()


def test_hover_markdown_notes_missing_and_failed_pictures():
    from fdd_lsp.features.hover import markdown
    from fdd_lsp.hovertext import HoverContent

    pics = (_picture("a"), _picture("b"), _picture("c"))
    c = HoverContent("text", pics, None, "caption")
    md = markdown(c, ["data:image/png;base64,AAAA", None, None], ("camera 'c': distance must be > 0",))
    assert md.startswith("text\n\n![a](data:image/png;base64,AAAA)")
    assert "_1 preview still rendering: hover again_" in md
    assert "_preview unavailable: camera 'c': distance must be > 0_" in md and md.endswith("_caption_")


def test_frames_match_the_engine_wireframe_segment_for_segment():
    """fdd/frames' batched projection (keys' verticals included) gives the segments the engine's
    own per-frame path gives: object_segments, then clip_segments and View.project."""
    from fdd_lsp import model

    from fdd_engine.frame import FrameState
    from fdd_engine.render import wireframe as wf
    from fdd_engine.render.clip import clip_segments
    from fdd_engine.time import evaluate_frame_states

    text = "key base at (0, 0, 2) rotate (1, 0, 0) 30\nkey k in base at (1, 1, 1)\n" \
           "sphere s radius 0.5 in k {\n  track {\n    at 0: p (0, 0, 0)\n    at 2: p (1, 0, 1)\n  }\n}\n" \
           "camera cam at (4, -8, 3) {\n  track {\n    at 0: l k target\n  }\n}\n"
    scene = compile_text(text, "<t>").scene
    got = model.frames(scene, 1, 0.0, 2.0, 3, 200, 150, {"kind": "active"}, {"grid": False})
    ids = {o["name"]: o["id"] for o in got["objects"]}
    for k, fs in enumerate(evaluate_frame_states(scene, np.array([0.0, 1.0, 2.0]))):
        view = View.from_state(fs.camera, 200, 150)
        s1, s2 = view.half_extent
        m = wf.CLIP_MARGIN_PX / view.scale
        for st in fs.objects:
            if st.obj.kind == "camera":
                continue
            a, b = wf.object_segments(st, FrameState(fs.time, fs.objects, fs.camera, fs.ambient, fs.settings),
                                      view.aspect)
            cl = clip_segments(view.to_camera(a), view.to_camera(b), view.distance, s1 + m, s2 + m)
            want = np.concatenate([view.project(cl.p0[cl.visible]), view.project(cl.p1[cl.visible])], axis=1)
            mine = [ln for ln in got["frames"][k]["lines"] if ln["object"] == ids[st.obj.name]]
            pts = np.array(mine[0]["points"]).reshape(-1, 4) if mine else np.zeros((0, 4))
            assert pts.shape == want.shape, (k, st.obj.name)
            assert np.allclose(pts, want, atol=0.051), (k, st.obj.name)
