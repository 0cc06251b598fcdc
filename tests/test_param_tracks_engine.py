"""Parameter tracks in the engine: values at t, frames, renders, Mitsuba, `fddc eval --json`, up-vector."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from cli_run import assert_clean_failure, fddc

from fdd_engine.cli import main
from fdd_engine.export import mitsuba as mx
from fdd_engine.render.image import read_image
from fdd_engine.time import evaluate_frame, evaluate_frame_states, scene_duration
from fdd_engine.time.context import EvalContext
from fdd_engine.time.interpolate import time_warp
from fdd_engine.time.params import param_values
from fdd_engine.time.positioning import signature, target_basis
from fdd_lang import compile_text, ir
from fdd_lang.tracks import hermite


def _scene(text: str) -> ir.Scene:
    r = compile_text(text)
    errors = [d for d in r.diagnostics if d.is_error]
    assert errors == [], errors
    return r.scene


def _track(*states: ir.ParamState) -> ir.ParamTrack:
    return ir.ParamTrack("radius", states)


# --------------------------------------------------------------------------- values at t


def test_state_semantics_hold_interpolate_and_clamp():
    tr = _track(ir.ParamState(0, 0, 1.0), ir.ParamState(2, 3, 2.0, "C0"), ir.ParamState(5, 5, 0.5, va=2.0))
    t = np.array([-1.0, 0.0, 2.0, 2.5, 3.0, 4.0, 5.0, 9.0])
    v = param_values(tr, t)
    assert v.shape == (8,)
    assert v[[0, 1]].tolist() == [1.0, 1.0]  # before the first state: the first value
    assert v[[2, 3, 4]].tolist() == [2.0, 2.0, 2.0]  # [ta, tb] holds
    s = time_warp(np.array([0.5]), 1.0, 2.0)[0]  # C0 with the arriving state's va = 2
    assert v[5] == pytest.approx(2.0 + s * (0.5 - 2.0))
    assert v[[6, 7]].tolist() == [0.5, 0.5]  # after the last state: the last value


def test_c1_uses_the_hermite_basis_and_the_2_14_slopes():
    tr = _track(ir.ParamState(0, 0, 1.0), ir.ParamState(2, 3, 2.0))
    (v,) = param_values(tr, np.array([1.0]))
    h00, h10, h01, h11 = hermite(0.5)
    # leaving a zero-length state: f (1/5) of the step (2.14); arriving at a long one: 0 (2.13)
    assert v == pytest.approx(h00 * 1.0 + h10 * 0.2 * (2.0 - 1.0) + h01 * 2.0)


def test_vector_tracks_have_three_columns():
    tr = ir.ParamTrack("color", (ir.ParamState(0, 0, (1.0, 0.0, 0.0), "C0"),
                                 ir.ParamState(2, 2, (0.0, 0.0, 1.0))))
    v = param_values(tr, np.array([0.0, 1.0, 2.0]))
    assert v.shape == (3, 3) and v[1].tolist() == [0.5, 0.0, 0.5]


SCENE = """scene { ambient { at 0: (0, 0, 0) at 4: (0.4, 0.4, 0.4) C0 } }
light lamp { track { at 0: p (-8, -2, 3) } intensity { at 0: 0.5 C0 at 4: 2 } }
sphere ball { radius { at 0: 0.5 C0 at 4: 1.5 } surface { at 0: color diffuse (0.8, 0.8, 0.8) } }
camera cam distance 1 magnification 1 { track { at 0: p (-6, 0, 0) } }
"""


def test_frames_carry_the_values_at_t_and_the_plain_value_elsewhere():
    scene = _scene(SCENE + "sphere other radius 3\n")
    f0, f2 = evaluate_frame_states(scene, np.array([0.0, 2.0]))
    by = {s.obj.name: s for s in f2.objects}
    assert by["ball"].obj.geometry == ir.Sphere(1.0)
    assert by["lamp"].obj.geometry.intensity == pytest.approx(1.25)
    assert by["other"].obj.geometry == ir.Sphere(3.0)  # no track: the plain parameter
    assert by["other"].obj is scene.object("other")  # the same object: caches keyed by it hold
    assert f0.ambient == (0.0, 0.0, 0.0) and f2.ambient == pytest.approx((0.2, 0.2, 0.2))
    assert scene_duration(scene) == 4.0  # parameter states count towards the duration


def test_mitsuba_dict_has_the_radius_at_t():
    scene = _scene(SCENE)
    for t, r in ((0.0, 0.5), (2.0, 1.0), (4.0, 1.5)):
        d = mx.frame_to_dict(evaluate_frame(scene, t))
        m = np.array(d["ball"]["to_world"].matrix, dtype=np.float64)
        assert m[0, 0] == pytest.approx(r) and m[2, 2] == pytest.approx(r)


@pytest.mark.slow
def test_render_coverage_grows_with_the_radius_and_brightness_with_the_intensity(tmp_path: Path):
    src = tmp_path / "grow.fdd"
    src.write_text(SCENE, encoding="utf-8")
    images = {}
    for t in ("0", "4"):
        for shading in ("phong", "wireframe"):
            out = tmp_path / f"{shading}{t}.png"
            assert main(["render", str(src), "-o", str(out), "--time", t, "--size", "64x48",
                         "--shading", shading]) == 0
            images[shading, t] = read_image(out)
    covered = {k: int((img.max(axis=2) > 0.02).sum()) for k, img in images.items()}
    # radius 0.5 -> 1.5: the disc's area grows ~9x in the Phong image, the outline spreads out
    assert covered["phong", "4"] > 5 * covered["phong", "0"] > 0
    span0 = np.nonzero(images["wireframe", "0"].max(axis=2).max(axis=0) > 0.02)[0]
    span4 = np.nonzero(images["wireframe", "4"].max(axis=2).max(axis=0) > 0.02)[0]
    assert span4.max() - span4.min() > 2 * (span0.max() - span0.min())
    # intensity 0.5 -> 2 (and ambient 0 -> 0.4): the sphere's brightest pixel is brighter
    assert images["phong", "4"].max() > 2 * images["phong", "0"].max()


def test_eval_json_reports_the_parameters_at_t(tmp_path: Path):
    src = tmp_path / "grow.fdd"
    src.write_text(SCENE, encoding="utf-8")
    r = fddc("eval", src, "--time", "2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    rows = {o["name"]: o for o in out["objects"]}
    assert rows["ball"]["params"] == {"radius": 1.0}
    assert rows["lamp"]["params"]["intensity"] == pytest.approx(1.25)
    assert rows["lamp"]["params"]["color"] == [1.0, 1.0, 1.0]
    assert rows["cam"]["params"] == {"distance": 1.0, "magnification": 1.0}
    assert out["ambient"] == pytest.approx([0.2, 0.2, 0.2])


# --------------------------------------------------------------------------- the up-vector (§2.2.5)

DOWN = """key g
camera c {{ track {{ at 0 .. 2: p (0, 0, 5) l g target }} up {{ {up} }} }}
"""


def _camera_basis(scene: ir.Scene, t: float) -> np.ndarray:
    f = evaluate_frame(scene, t)
    (cam,) = [s for s in f.objects if s.obj.name == "c"]
    return cam.world[:3, :3]


@pytest.mark.parametrize(("up", "b1", "b2"), [
    ((1, 0, 0), (0, 1, 0), (1, 0, 0)),
    ((0, 1, 0), (-1, 0, 0), (0, 1, 0)),
])
def test_looking_straight_down_the_up_vector_sets_the_roll(up, b1, b2):
    scene = _scene(DOWN.format(up=f"at 0: {up}"))
    m = _camera_basis(scene, 0.0)
    assert m[:, 0] == pytest.approx((0, 0, -1))  # looks down
    assert m[:, 1] == pytest.approx(b1) and m[:, 2] == pytest.approx(b2)  # B[2] toward the up-vector


def test_a_time_variate_up_vector_rotates_the_view():
    scene = _scene(DOWN.format(up="at 0: (1, 0, 0) C0 at 2: (0, 1, 0)"))
    angles = []
    for t in (0.0, 0.5, 1.0, 2.0):
        b2 = _camera_basis(scene, t)[:, 2]
        assert b2[2] == pytest.approx(0.0, abs=1e-12)
        angles.append(np.degrees(np.arctan2(b2[1], b2[0])))
    assert angles[0] == pytest.approx(0.0, abs=1e-9) and angles[-1] == pytest.approx(90.0)
    assert angles[0] < angles[1] < angles[2] < angles[3]
    assert angles[2] == pytest.approx(45.0)  # C0: the up-vector's direction is halfway


def test_without_an_up_vector_the_fallback_axis_is_unchanged():
    scene = _scene("key g\ncamera c { track { at 0: p (0, 0, 5) l g target } }\n")
    m = _camera_basis(scene, 0.0)
    assert m == pytest.approx(target_basis(np.array([[0.0, 0.0, -1.0]]))[0])
    assert m[:, 2] == pytest.approx((1, 0, 0))  # looking down: B[2] along the parent's +x


def test_the_up_vector_rolls_a_non_vertical_view_too():
    scene = _scene("key g\ncamera c { track { at 0: p (-5, 0, 0) l g target } up { at 0: (0, 1, 0) } }\n")
    m = _camera_basis(scene, 0.0)
    assert m[:, 0] == pytest.approx((1, 0, 0)) and m[:, 2] == pytest.approx((0, 1, 0))


def test_up_along_the_view_falls_back_to_the_z_rule():
    scene = _scene("key g\ncamera c { track { at 0: p (-5, 0, 0) l g target } up { at 0: (1, 0, 0) } }\n")
    assert _camera_basis(scene, 0.0)[:, 2] == pytest.approx((0, 0, 1))


def test_grouping_signature_tells_objects_with_an_up_vector_apart():
    scene = _scene("key g\n"
                   "camera a { track { at 0: p (0, 0, 5) l g target } }\n"
                   "camera b { track { at 0: p (1, 0, 5) l g target } up { at 0: (0, 1, 0) } }\n"
                   "camera c { track { at 0: p (0, 2, 5) l g target } up { at 0: (1, 0, 0) } }\n")
    ctx = EvalContext(scene)
    sa, sb, sc = (signature(ctx, n) for n in "abc")
    assert sa != sb and sb == sc  # the up-vector's values are read per member
    f = evaluate_frame(scene, 0.0)
    by = {s.obj.name: s.world[:3, 2] for s in f.objects}
    assert by["b"] == pytest.approx((0, 1, 0)) and by["c"] == pytest.approx((1, 0, 0))


@pytest.mark.slow
def test_a_film_shows_the_radius_of_each_frame(tmp_path: Path):
    src = tmp_path / "grow.fdd"
    src.write_text(SCENE, encoding="utf-8")
    assert main(["render", str(src), "-o", str(tmp_path / "%04d.png"), "--frames", "0:4:2", "--size", "64x48",
                 "--workers", "1", "--no-progress"]) == 0
    first, last = (int((read_image(tmp_path / f"{i:04d}.png").max(axis=2) > 0.02).sum()) for i in (0, 1))
    assert last > 5 * first > 0


def test_a_torus_whose_tube_track_outgrows_its_radius_is_refused_where_it_does(tmp_path: Path) -> None:
    """The checker validates each track's values alone; the kind's check across parameters (a ring
    torus: tube < radius) is applied to the object at every time the engine evaluates."""
    src = tmp_path / "ring.fdd"
    src.write_text("torus ring radius 1 tube 0.25 { tube { at 0: 0.25 at 2: 1.5 } }\n"
                   "light sun at (0, 0, 5)\n", encoding="utf-8")
    assert fddc("check", src).returncode == 0
    ok = fddc("eval", src, "--time", "0.5", "--json")
    assert ok.returncode == 0, ok.stderr
    ring = next(o for o in json.loads(ok.stdout)["objects"] if o["name"] == "ring")
    assert 0.25 < ring["params"]["tube"] < 1.0
    out = tmp_path / "ring.png"
    r = fddc("render", src, "--time", "2", "--size", "32x24", "--spp", "1", "-o", out)
    assert_clean_failure(r, 1)
    # the default camera frames the scene over its whole duration, so it meets the first bad time
    assert "line 1, column 33: E404 torus tube of 'ring' must be less than its radius 1, got " in r.stderr
    assert not out.exists()
