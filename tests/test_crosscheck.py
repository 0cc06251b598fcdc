"""Cross-check (docs/crosscheck.md): matched mode really matches Mitsuba, radiometrically and
geometrically, and the check fails when the exporter is wrong."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fdd_engine.cli import main
from fdd_engine.export import crosscheck as cc
from fdd_engine.export import mitsuba_sensor
from fdd_engine.export.mitsuba import MitsubaExport, build_scene
from fdd_engine.export.mitsuba_nodes import matrix
from fdd_engine.frame import FrameState, SurfaceBlend
from fdd_engine.render import handmade
from fdd_engine.space import at
from fdd_lang import ir

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SIZE = (48, 36)
SPP = 64
VARIANT = "scalar_rgb"  # tiny images: the ahead-of-time variant has no kernel compile to pay


def surf(kd: tuple[float, float, float], ks: float = 0.0, ke: tuple[float, float, float] = (0, 0, 0)
         ) -> ir.SurfaceState:
    return ir.SurfaceState(0, 0, diffuse=kd, specular=(ks, ks, ks), emission=ke, exponent=20)


def asymmetric_frame(ambient: float = 0.1) -> FrameState:
    """A floor, a red ball left of centre, a blue drum right and behind, one light: no mirror symmetry."""
    objs = [
        handmade.state("floor", ir.Plane(6, 6), at.translation((0, 0, 0)), surf((0.7, 0.7, 0.7))),
        handmade.state("ball", ir.Sphere(0.6), at.translation((-0.8, -0.5, 0.6)), surf((0.9, 0.2, 0.1), 0.5)),
        handmade.state("drum", ir.Cylinder(0.4, 1.4), at.translation((1.0, 0.8, 0)), surf((0.1, 0.3, 0.9))),
        handmade.state("lamp", ir.Light((1, 1, 1), 12.0), at.translation((-2, -3, 4))),
    ]
    cam = handmade.camera_state((1.5, -6, 3), (0, 0, 0.5), distance=2.0, magnification=0.8)
    return handmade.frame([*objs, cam], cam, ambient=(ambient,) * 3)


def run_check(frame: FrameState, exporter: cc.Exporter | None = None) -> cc.CrosscheckResult:
    opts = cc.CrosscheckOptions(size=SIZE, spp=SPP, variant=VARIANT)
    return cc.crosscheck(frame, opts, exporter=exporter)


# --------------------------------------------------------------------------- matched mode


def test_matched_frames_zero_ambient_and_specular_and_scale_lights_by_pi() -> None:
    frame = asymmetric_frame()
    m = cc.matched_frames(frame)
    assert m.engine.ambient == (0.0, 0.0, 0.0) and m.mitsuba.ambient == (0.0, 0.0, 0.0)
    for f in (m.engine, m.mitsuba):
        for s in f.objects:
            if s.obj.kind in ("sphere", "cylinder", "plane"):
                assert s.surface.a.specular == (0.0, 0.0, 0.0)
                assert s.surface.a.diffuse == next(o for o in frame.objects if o.obj.name == s.obj.name
                                                   ).surface.a.diffuse
    lamp_e = next(s for s in m.engine.objects if s.obj.kind == "light").obj.geometry
    lamp_m = next(s for s in m.mitsuba.objects if s.obj.kind == "light").obj.geometry
    assert lamp_e.intensity == pytest.approx(12.0 / math.pi) and lamp_m.intensity == 12.0
    # The exporter skips the camera by identity: it must still be one of the objects.
    assert any(s is m.mitsuba.camera for s in m.mitsuba.objects)
    assert any("specular" in n for n in m.notes) and any("ambient" in n for n in m.notes)


def test_pi_factor_on_a_single_lit_plane() -> None:
    """Mitsuba's point light I on diffuse kd gives kd·I·cosθ/(π d²); the matched engine the same,
    and the unmatched engine (no 1/π) is π times too bright."""
    kd, intensity, h = 0.5, 3.0, 2.0
    plane = handmade.state("p", ir.Plane(8, 8), at.translation((0, 0, 0)), surf((kd, kd, kd)))
    lamp = handmade.state("l", ir.Light((1, 1, 1), intensity), at.translation((0, 0, h)))
    cam = handmade.camera_state((0, 0, 6), (0, 0, 0), distance=1.0, magnification=4.0, up=(0, 1, 0))
    frame = handmade.frame([plane, lamp, cam], cam, ambient=(0, 0, 0))
    m = cc.matched_frames(frame)
    size = (16, 12)
    ours = cc.render_matched_engine(m.engine, size, 64).astype(np.float64)
    theirs, _ = cc.mitsuba_image(m.mitsuba, size, 64, VARIANT)
    centre = (slice(5, 7), slice(7, 9))
    # Those 2x2 pixels see the plane's square |x|, |y| <= 0.25 (6 m away, half-height 6/m = 1.5 over
    # 6 pixels): the mean of kd·I·cosθ/(π d²) = kd·I·h/(π d³) over it.
    g = (np.arange(200) + 0.5) / 200 * 0.5 - 0.25
    d2 = h * h + g[:, None] ** 2 + g[None, :] ** 2
    analytic = float(np.mean(kd * intensity * h / (math.pi * d2 ** 1.5)))
    assert float(theirs[centre].mean()) == pytest.approx(analytic, rel=0.01)
    assert float(ours[centre].mean()) == pytest.approx(analytic, rel=0.01)
    assert float(ours.sum() / theirs.sum()) == pytest.approx(1.0, abs=2e-3)
    np.testing.assert_allclose(ours, theirs, rtol=0.01)  # pixel by pixel: only the jitter differs
    unmatched = cc.render_matched_engine(m.mitsuba, size, 64)
    assert float(np.median(unmatched / np.maximum(theirs, 1e-12))) == pytest.approx(math.pi, rel=1e-3)


# --------------------------------------------------------------------------- metrics


def test_psnr_of_a_known_error_and_of_identical_images() -> None:
    a = np.full((8, 8, 3), 0.5, dtype=np.float32)
    assert cc.psnr(a, a + 0.01) == pytest.approx(40.0, abs=1e-3)  # MSE 1e-4
    assert cc.psnr(a, a) == cc.PSNR_CAP_DB


@pytest.mark.slow
def test_one_exposure_for_both_images_keeps_a_brightness_error_visible() -> None:
    rng = np.random.default_rng(1)
    img = rng.uniform(0.0, 0.01, (24, 32, 3)).astype(np.float32)
    same = cc.compare(img, img)
    assert same.psnr == cc.PSNR_CAP_DB and same.mean_abs_error == 0.0 and same.flip == 0.0
    brighter = cc.compare(img, 1.5 * img)
    assert brighter.psnr < 25.0 and brighter.flip > 0.01
    assert brighter.exposure == pytest.approx(cc.exposure_for(img, 1.5 * img))


# --------------------------------------------------------------------------- the whole check


@pytest.fixture(scope="module")
def good() -> cc.CrosscheckResult:
    return run_check(asymmetric_frame())


@pytest.mark.slow
def test_matched_scene_passes(good: cc.CrosscheckResult) -> None:
    assert good.passed, good
    assert good.psnr >= cc.DEFAULT_THRESHOLD_DB and good.mean_abs_error < 0.01 and good.flip < 0.05
    assert good.variant == VARIANT and good.spp == SPP and good.size == SIZE
    assert good.engine_linear is not None and float(good.engine_linear.max()) > 0.0


SensorEdit = Callable[[dict[str, Any]], None]


def _wrong_camera(transform: SensorEdit) -> cc.Exporter:
    def exporter(frame: FrameState, **kw: Any) -> MitsubaExport:
        export = build_scene(frame, **kw)
        sensor = dict(export.scene["sensor"])
        transform(sensor)
        export.scene["sensor"] = sensor
        return export

    return exporter


def _flip_y(sensor: dict[str, Any]) -> None:
    m = np.array(sensor["to_world"].value)
    m[:3, 0] *= -1.0  # the camera's y axis (the image's left) reversed: a mirrored image
    sensor["to_world"] = matrix(m)


def _wider_fov(sensor: dict[str, Any]) -> None:
    sensor["fov"] = sensor["fov"] * 1.1


@pytest.mark.parametrize("transform", [_flip_y, _wider_fov], ids=["flipped-y", "fov+10%"])
@pytest.mark.slow
def test_a_wrong_exporter_fails_the_check(transform: SensorEdit, good: cc.CrosscheckResult) -> None:
    bad = run_check(asymmetric_frame(), exporter=_wrong_camera(transform))
    assert not bad.passed
    assert bad.psnr < cc.DEFAULT_THRESHOLD_DB - 10.0 < good.psnr
    assert bad.flip > 3 * good.flip


@pytest.mark.slow
def test_emission_is_compared_as_seen_directly() -> None:
    """An emitting ball beside a floor: Mitsuba's area light would light the floor, the engine's
    emission does not; the two-pass Mitsuba render compares what both mean by emission."""
    glow = handmade.state("glow", ir.Sphere(0.5), at.translation((0, 0, 0.7)),
                          surf((0.2, 0.2, 0.2), ke=(2, 1.5, 1)))
    floor = handmade.state("floor", ir.Plane(6, 6), at.translation((0, 0, 0)), surf((0.8, 0.8, 0.8)))
    lamp = handmade.state("lamp", ir.Light((1, 1, 1), 10.0), at.translation((2, -2, 4)))
    cam = handmade.camera_state((0, -5, 2.5), (0, 0, 0.5), distance=2.0, magnification=0.8)
    frame = handmade.frame([glow, floor, lamp, cam], cam, ambient=(0, 0, 0))
    result = run_check(frame)
    assert result.passed, result
    assert any("emission" in n for n in result.notes)
    # One pass (the area emitter lighting the floor too) is measurably different from the engine.
    m = cc.matched_frames(frame)
    tree = build_scene(m.mitsuba, size=SIZE, spp=SPP).scene
    assert len(cc._emission_passes(tree)) == 2
    from fdd_engine.export.mitsuba_nodes import to_load_dict
    from fdd_engine.export.mitsuba_runtime import render_dict

    one_pass = render_dict(to_load_dict(cc._stratified(tree, SPP)), VARIANT)
    assert result.engine_linear is not None
    assert cc.compare(result.engine_linear, one_pass, result.exposure).psnr < result.psnr - 5.0


@pytest.mark.slow
def test_blended_surface_states_match() -> None:
    a, b = surf((0.9, 0.1, 0.1), 0.4), surf((0.1, 0.1, 0.9))
    frame = asymmetric_frame()
    objs = tuple(dataclasses.replace(s, surface=SurfaceBlend(a, b, 0.3)) if s.obj.name == "ball" else s
                 for s in frame.objects)
    result = run_check(dataclasses.replace(frame, objects=objs))
    assert result.passed, result


@pytest.mark.slow
def test_black_frames_do_not_pass() -> None:
    frame = asymmetric_frame()
    dark = dataclasses.replace(frame, objects=tuple(s for s in frame.objects if s.obj.kind != "light"))
    result = run_check(dark)
    assert result.black and not result.passed
    assert any("black" in n for n in result.notes)


def test_write_outputs(good: cc.CrosscheckResult, tmp_path: Path) -> None:
    from fdd_engine.render.image import read_image

    paths = cc.write_outputs(good, tmp_path, "asym")
    assert set(paths) == {"engine", "mitsuba", "engine_exr", "mitsuba_exr", "diff", "flip"}
    for p in paths.values():
        assert read_image(p).shape[:2] == (SIZE[1], SIZE[0])
    assert good.comparison is not None
    # The PNGs hold the compared display values (to 8 bits).
    shown = read_image(paths["mitsuba"], linear=False)
    assert np.abs(shown - good.comparison.reference).max() <= 0.5 / 255 + 1e-6
    np.testing.assert_allclose(read_image(paths["engine_exr"]), good.engine_linear, rtol=1e-6)


# --------------------------------------------------------------------------- examples and the CLI


@pytest.mark.parametrize("time", ["2", "7"], ids=["moving-camera", "after-the-cut"])
@pytest.mark.slow
def test_example_scene_passes(time: str, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["crosscheck", str(EXAMPLES / "flight_camera.fdd"), "--time", time, "--size", "48x36",
               "--spp", str(SPP), "--variant", VARIANT, "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["passed"] is True and out["time"] == float(time)
    assert out["psnr"] >= 40.0 and out["variant"] == VARIANT and out["threshold_db"] == 40.0
    assert {"psnr", "mean_abs_error", "flip", "paths"} <= set(out)


@pytest.mark.slow
def test_cli_fails_with_a_wrong_field_of_view(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    real = mitsuba_sensor.vertical_fov_degrees
    monkeypatch.setattr(mitsuba_sensor, "vertical_fov_degrees", lambda d, m: 1.1 * real(d, m))
    rc = main(["crosscheck", str(EXAMPLES / "ballet.fdd"), "--time", "2.5", "--size", "48x36",
               "--spp", str(SPP), "--variant", VARIANT, "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 1
    assert "FAIL" in out and "PSNR" in out
    assert (tmp_path / "ballet_diff.png").is_file() and (tmp_path / "ballet_flip.png").is_file()


@pytest.mark.slow
def test_cli_default_variant_is_reported(capsys: pytest.CaptureFixture[str]) -> None:
    from fdd_engine.export.mitsuba_runtime import choose_variant

    rc = main(["crosscheck", str(EXAMPLES / "thesis_demo.fdd"), "--time", "6", "--size", "24x18",
               "--spp", "16", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["variant"] == choose_variant() and out["variant"] in ("llvm_ad_rgb", "scalar_rgb")
    assert rc == (0 if out["passed"] else 1)


@pytest.mark.parametrize("argv, message", [
    (["--size", "48"], "--size"),
    (["--spp", "0"], "--spp"),
    (["--variant", "no_such_variant"], "--variant"),
    (["--exposure", "-1"], "--exposure"),
])
@pytest.mark.slow
def test_cli_usage_errors_exit_2(argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["crosscheck", str(EXAMPLES / "ballet.fdd"), *argv]) == 2
    assert message in capsys.readouterr().err


def test_cli_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["crosscheck", str(tmp_path / "nope.fdd")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_cli_compile_errors_exit_1_with_positions(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.fdd"
    bad.write_text("sphere s radius {\n", encoding="utf-8")
    assert main(["crosscheck", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:1:" in err and "error" in err
