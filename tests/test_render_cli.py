"""`fddc render`: images written, exit codes, errors without tracebacks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fdd_engine.cli import main
from fdd_engine.render.image import read_image
from fdd_lang import ir

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _at(x: float, y: float, z: float, t: float = 0.0) -> ir.ATState:
    return ir.ATState(t, t, position=ir.PointPosition((x, y, z)))


@pytest.fixture()
def scene_json(tmp_path: Path) -> Path:
    """A red sphere moving from x = 0 to x = 2 over 2 s, lit from above; no camera (default one)."""
    objs = (
        ir.Object("ball", ir.Sphere(1.0), track=(_at(0, 0, 1), _at(2, 0, 1, 2.0)),
                  surface=(ir.SurfaceState(0, 0, diffuse=(0.9, 0.1, 0.1)),)),
        ir.Object("lamp", ir.Light(), track=(_at(-3, -3, 6),)),
    )
    scene = ir.Scene(objects=objs, settings=ir.Settings(width=40, height=30, duration=2.0))
    p = tmp_path / "ball.json"
    p.write_text(scene.dumps(), encoding="utf-8")
    return p


def test_phong_png_at_the_scene_size(scene_json: Path, tmp_path: Path) -> None:
    out = tmp_path / "a.png"
    assert main(["render", str(scene_json), "-o", str(out), "--time", "1"]) == 0
    img = read_image(out)
    assert img.shape == (30, 40, 3)
    centre = img[15, 20]  # the default camera frames the ball
    assert centre[0] > 0.2 and centre[0] > 3 * centre[1]
    assert img[0, 0].max() < 0.01


def test_exr_with_size_and_spp(scene_json: Path, tmp_path: Path) -> None:
    out = tmp_path / "a.exr"
    assert main(["render", str(scene_json), "-o", str(out), "--size", "24x16", "--spp", "4"]) == 0
    img = read_image(out)
    assert img.shape == (16, 24, 3) and img.dtype == np.float32
    assert np.all(np.isfinite(img)) and img.max() > 0.1


def test_wireframe_with_floor_and_trace(scene_json: Path, tmp_path: Path) -> None:
    plain, rich = tmp_path / "w.png", tmp_path / "wf.png"
    assert main(["render", str(scene_json), "-o", str(plain), "--shading", "wireframe"]) == 0
    assert main(["render", str(scene_json), "-o", str(rich), "--shading", "wireframe", "--floor",
                 "--trace", "ball"]) == 0
    a, b = read_image(plain), read_image(rich)
    assert (a.max(axis=2) > 0.05).sum() > 20
    assert (b.max(axis=2) > 0.05).sum() > (a.max(axis=2) > 0.05).sum()


@pytest.mark.parametrize("args, message", [
    (["--size", "12by4"], "--size"),
    (["--size", "0x4"], "--size"),
    (["--spp", "0"], "--spp"),
    (["--trace", "nobody"], "nobody"),
])
def test_usage_errors_exit_2(scene_json: Path, tmp_path: Path, capsys, args, message) -> None:
    assert main(["render", str(scene_json), "-o", str(tmp_path / "x.png"), *args]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_io_errors_exit_2(scene_json: Path, tmp_path: Path, capsys) -> None:
    assert main(["render", str(tmp_path / "missing.fdd"), "-o", str(tmp_path / "x.png")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["render", str(scene_json), "-o", str(tmp_path / "x.gif")]) == 2
    assert "extension" in capsys.readouterr().err
    assert main(["render", str(scene_json), "-o", str(tmp_path / "no" / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_broken_ir_exits_1(tmp_path: Path, capsys) -> None:
    p = tmp_path / "bad.json"
    p.write_text('{"version": 999}', encoding="utf-8")
    assert main(["render", str(p), "-o", str(tmp_path / "x.png")]) == 1
    assert "bad.json" in capsys.readouterr().err


def test_compile_errors_exit_1_with_diagnostics(tmp_path: Path, capsys) -> None:
    p = tmp_path / "broken.fdd"
    p.write_text('NEW "FDDObj.ReadSphere" t( 0 0 C1 p 1 2 )\n', encoding="utf-8")
    assert main(["render", str(p), "-o", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err
    assert "broken.fdd:1:" in err and "error" in err
    assert not (tmp_path / "x.png").exists()


def test_thesis_demo_renders(tmp_path: Path) -> None:
    demo = EXAMPLES / "thesis_demo.fdd"
    out = tmp_path / "demo.png"
    assert main(["render", str(demo), "-o", str(out), "--time", "6", "--size", "48x36"]) == 0
    img = read_image(out)
    assert img.shape == (36, 48, 3) and (img.max(axis=2) > 0.1).sum() > 30


def test_undecodable_scene_file_exits_2(tmp_path: Path, capsys) -> None:
    p = tmp_path / "latin1.fdd"
    p.write_bytes(b"NEW \xff\xfe\n")
    assert main(["render", str(p), "-o", str(tmp_path / "x.png")]) == 2
    assert "UTF-8" in capsys.readouterr().err
