"""`fddc eval`: the DESIGN.md contract (JSON shape, npz arrays, exit codes)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.cli import main
from fdd_lang import ir

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "examples" / "thesis_demo.fdd"


def _ir_file(tmp_path: Path) -> Path:
    base = ir.Object("base", ir.Key(), track=(ir.ATState(0, 0, position=ir.PointPosition((1, 0, 0))),))
    arm = ir.Object("arm", ir.Cylinder(0.2, 1), parent=ir.Ref("base"),
                    track=(ir.ATState(0, 4, position=ir.PointPosition((0, 0, 2)),
                                      displacements=(ir.Displacement("wheel", (0, 0, 1, 0.25)),)),))
    late = ir.Object("late", ir.Sphere(1), track=(ir.ATState(3, 3, position=ir.PointPosition((0, 0, 0))),))
    cam = ir.Object("cam", ir.Camera(), track=(ir.ATState(0, 0, position=ir.PointPosition((-5, 0, 1))),))
    scene = ir.Scene(objects=(base, arm, late, cam), cuts=(ir.Cut(0, ir.Ref("cam")),))
    path = tmp_path / "scene.json"
    path.write_text(scene.dumps(), encoding="utf-8")
    return path


def _json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    assert main(["eval", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_output_of_the_thesis_demo(capsys: pytest.CaptureFixture[str]):
    out = _json(capsys, str(DEMO), "--time", "0")
    assert out["time"] == 0.0 and out["camera"] is None
    names = [o["name"] for o in out["objects"]]
    assert len(names) == 5 and names[0].startswith("sphere")
    sphere = out["objects"][0]
    assert set(sphere) == {"name", "kind", "parent", "exists", "matrix", "params"}
    assert sphere["params"] == {"radius": 1.0}  # the time-variate parameters at T
    assert sphere["kind"] == "sphere" and sphere["parent"] is None and sphere["exists"] is True
    np.testing.assert_allclose(sphere["matrix"], [[1, 0, 0, 3], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1]])
    at_ten = _json(capsys, str(DEMO), "--time", "10")
    np.testing.assert_allclose(np.array(at_ten["objects"][0]["matrix"])[:3, 3], [1, 5, 1], atol=1e-12)


def test_json_from_ir_file_with_parent_camera_and_existence(tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]):
    out = _json(capsys, str(_ir_file(tmp_path)), "--time", "1")
    by = {o["name"]: o for o in out["objects"]}
    assert [o["name"] for o in out["objects"]] == ["base", "arm", "late", "cam"]
    assert out["camera"] == "cam"
    assert by["arm"]["parent"] == "base" and by["arm"]["kind"] == "cylinder"
    m = np.array(by["arm"]["matrix"])
    np.testing.assert_allclose(m[:3, 3], [1, 0, 2], atol=1e-12)
    np.testing.assert_allclose(m[:3, 0], [0, 1, 0], atol=1e-12)  # a quarter turn after 1 s at 0.25 Hz
    assert by["late"]["exists"] is False


def test_human_table_lists_every_object(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    assert main(["eval", str(_ir_file(tmp_path)), "--time", "2.5"]) == 0
    text = capsys.readouterr().out
    assert "camera cam" in text
    for name in ("base", "arm", "late", "cam"):
        assert name in text


def test_frames_write_npz_arrays(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    out = tmp_path / "frames.npz"
    assert main(["eval", str(_ir_file(tmp_path)), "--frames", "0:4:5", "--out", str(out)]) == 0
    data = np.load(out)
    assert list(data["names"]) == ["base", "arm", "late", "cam"]
    np.testing.assert_allclose(data["times"], [0, 1, 2, 3, 4])
    assert data["world"].shape == (5, 4, 4, 4) and data["exists"].shape == (5, 4)
    np.testing.assert_array_equal(data["exists"][:, 2], [False, False, False, True, True])
    np.testing.assert_allclose(data["world"][2, 1, :3, 0], [-1, 0, 0], atol=1e-12)  # half a turn at t = 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames.npz", "scene.json"]  # no temp file left


@pytest.mark.parametrize("spec", ["0:10", "a:1:3", "0:1:x", "0:1:0", "5:1:3", "0:inf:3"])
def test_bad_frames_are_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str], spec: str):
    assert main(["eval", str(_ir_file(tmp_path)), "--frames", spec, "--out", str(tmp_path / "x.npz")]) == 2
    assert "--frames" in capsys.readouterr().err


def test_usage_and_io_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    scene = str(_ir_file(tmp_path))
    assert main(["eval", scene, "--frames", "0:1:2"]) == 2
    assert "--out" in capsys.readouterr().err
    assert main(["eval", str(tmp_path / "missing.fdd"), "--time", "1"]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["eval", scene, "--time", "soon"]) == 2
    assert "--time" in capsys.readouterr().err


def test_compile_errors_are_printed_and_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    bad = tmp_path / "bad.fdd"
    bad.write_text('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 )\n~\n', encoding="utf-8")
    assert main(["eval", str(bad), "--time", "0"]) == 1
    err = capsys.readouterr().err
    assert "bad.fdd:1:" in err and "error" in err


def test_unevaluable_ir_is_an_input_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    lost = ir.Object("a", ir.Sphere(1), track=(ir.ATState(0, 0, position=ir.RefPosition(ir.Ref("ghost"))),))
    path = tmp_path / "lost.json"
    path.write_text(ir.Scene(objects=(lost,)).dumps(), encoding="utf-8")
    assert main(["eval", str(path), "--time", "0"]) == 1
    assert "ghost" in capsys.readouterr().err
