"""Variant choice (crash-isolated probing, caching) and `fddc mitsuba`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.cli import main
from fdd_engine.export import mitsuba_runtime as rt
from fdd_lang import ir


@pytest.fixture
def fresh(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Path:
    """No memo, an empty disk cache, no forced variant."""
    monkeypatch.setattr(rt, "_memo", {})
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.delenv(rt.ENV_VARIANT, raising=False)
    return tmp_path / "cache" / "fdd" / "mitsuba-variants.json"


# --------------------------------------------------------------------------- variants


def test_forced_variant(mi, fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(rt.ENV_VARIANT, "scalar_rgb")
    assert rt.choose_variant() == "scalar_rgb"
    rt._memo.clear()
    monkeypatch.setenv(rt.ENV_VARIANT, "no_such_variant")
    with pytest.raises(RuntimeError, match="not a Mitsuba variant"):
        rt.choose_variant()


def test_unknown_variants_fall_back_to_scalar(mi, fresh: Path) -> None:
    assert rt.choose_variant(("no_such_variant",)) == "scalar_rgb"


@pytest.mark.slow
def test_crashing_probe_does_not_crash_us(fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A variant whose first render aborts the process (as llvm does with LLVM 15/16) is just 'no'."""
    monkeypatch.setattr(rt, "_PROBE", "import os\nos.abort()\n")
    assert rt.probe_variant("llvm_ad_rgb") is False
    monkeypatch.setattr(rt, "_PROBE", "import sys\nprint('fdd-variant-ok True')\n")
    assert rt.probe_variant("llvm_ad_rgb") is True


def test_probe_result_is_cached_on_disk(mi, fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if "llvm_ad_rgb" not in mi.variants():
        pytest.skip("this Mitsuba has no llvm_ad_rgb")
    calls: list[str] = []

    def fake_probe(v: str, timeout_s: float = 0.0) -> bool:
        calls.append(v)
        return False

    monkeypatch.setattr(rt, "probe_variant", fake_probe)
    assert rt.choose_variant(("llvm_ad_rgb", "scalar_rgb")) == "scalar_rgb"
    assert calls == ["llvm_ad_rgb"]
    data = json.loads(fresh.read_text())
    assert list(data.values()) == [{"llvm_ad_rgb": False}]
    rt._memo.clear()  # a new process: memo gone, disk cache still there -> no second probe
    assert rt.choose_variant(("llvm_ad_rgb", "scalar_rgb")) == "scalar_rgb"
    assert calls == ["llvm_ad_rgb"]
    # a cached 'yes' is used as such
    fresh.write_text(json.dumps({rt._fingerprint(): {"llvm_ad_rgb": True}}))
    rt._memo.clear()
    assert rt.choose_variant(("llvm_ad_rgb", "scalar_rgb")) == "llvm_ad_rgb"
    assert calls == ["llvm_ad_rgb"]


# --------------------------------------------------------------------------- fddc mitsuba


def _scene_json(tmp_path: Path) -> Path:
    def at(x: float, y: float, z: float) -> tuple[ir.ATState, ...]:
        return (ir.ATState(0.0, 10.0, position=ir.PointPosition((x, y, z))),)

    scene = ir.Scene(objects=(
        ir.Object("ball", ir.Sphere(0.5), surface=(ir.SurfaceState(0, 10, diffuse=(0.9, 0.4, 0.1)),)),
        ir.Object("lamp", ir.Light(intensity=8.0), track=at(-2, 0, 2)),
        ir.Object("cam", ir.Camera(distance=3.0), track=at(-3, 0, 0)),
    ), settings=ir.Settings(width=40, height=30, spp=2))
    path = tmp_path / "scene.json"
    path.write_text(scene.dumps())
    return path


@pytest.mark.slow
def test_cli_writes_loadable_xml(mi, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = _scene_json(tmp_path)
    out = tmp_path / "out" / "frame.xml"
    assert main(["mitsuba", str(src), "--time", "1", "--size", "32x24", "--spp", "4", "-o", str(out)]) == 0
    text = out.read_text()
    assert '<integer name="width" value="32"/>' in text and '<integer name="sample_count" value="4"/>' in text
    from fdd_engine.export.mitsuba import capture_log

    with capture_log() as log:
        img = np.array(mi.render(mi.load_file(str(out))))
    assert log == []
    assert img.shape == (24, 32, 3)
    assert img[12, 16].mean() > 0.0 and img[0, 0].mean() == 0.0  # the ball in the middle, sky black


def test_cli_exports_an_fdd_scene(mi, tmp_path: Path) -> None:
    """The whole chain: .fdd text -> compile -> evaluate at T -> XML that Mitsuba loads and renders."""
    src = Path(__file__).resolve().parent.parent / "examples" / "thesis_demo.fdd"
    out = tmp_path / "demo.xml"
    assert main(["mitsuba", str(src), "--time", "1.5", "--size", "32x24", "--spp", "2", "-o", str(out)]) == 0
    from fdd_engine.export.mitsuba import capture_log

    with capture_log() as log:
        img = np.array(mi.render(mi.load_file(str(out))))
    assert log == [] and img.shape == (24, 32, 3) and img.max() > 0.0


def test_cli_defaults_to_scene_settings(mi, tmp_path: Path) -> None:
    out = tmp_path / "f.xml"
    assert main(["mitsuba", str(_scene_json(tmp_path)), "-o", str(out)]) == 0
    text = out.read_text()
    assert '<integer name="width" value="40"/>' in text and '<integer name="sample_count" value="2"/>' in text


@pytest.mark.parametrize("args,message", [
    (["--size", "32by24"], "--size"),
    (["--spp", "0"], "--spp"),
    (["-o", "frame.png"], ".xml"),
])
def test_cli_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                          message: str) -> None:
    src = _scene_json(tmp_path)
    argv = ["mitsuba", str(src), "-o", str(tmp_path / "x.xml"), *args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_cli_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mitsuba", str(tmp_path / "nope.fdd"), "-o", str(tmp_path / "x.xml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_cli_bad_ir_is_an_input_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"version": 999}')
    assert main(["mitsuba", str(bad), "-o", str(tmp_path / "x.xml")]) == 1
    assert "not a valid compiled scene" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_unknown_texture_is_an_input_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = ir.Scene(objects=(
        ir.Object("board", ir.Plane(), surface=(ir.SurfaceState(0, 10, kind="texture", texture="plaid"),)),
        ir.Object("cam", ir.Camera(distance=3.0),
                  track=(ir.ATState(0.0, 10.0, position=ir.PointPosition((-3, 0, 0))),)),
    ))
    src = tmp_path / "plaid.json"
    src.write_text(scene.dumps())
    assert main(["mitsuba", str(src), "-o", str(tmp_path / "x.xml")]) == 1
    err = capsys.readouterr().err
    assert "object 'board': unknown texture 'plaid'" in err and "Traceback" not in err
    assert not (tmp_path / "x.xml").exists()
