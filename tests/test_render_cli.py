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


def _film_argv(out: Path, *extra: str) -> list[str]:
    return ["render", str(EXAMPLES / "thesis_demo.fdd"), "--frames", "0:2:3", "-o", str(out / "%04d.png"),
            "--shading", "wireframe", "--size", "64x48", "--workers", "1", "--no-progress", *extra]


def test_frames_render_a_film_of_pngs(tmp_path: Path) -> None:
    from fdd_engine.film.preview import read_frame8
    from fdd_engine.render.image import linear_to_srgb
    from fdd_engine.render.wireframe import render_wireframe
    from fdd_engine.time import evaluate_frame
    from fdd_lang import compile_file

    assert main(_film_argv(tmp_path / "film")) == 0
    frames = sorted((tmp_path / "film").iterdir())
    assert [p.name for p in frames] == ["0000.png", "0001.png", "0002.png"]
    images = [read_image(p) for p in frames]
    assert all(img.shape == (48, 64, 3) for img in images)
    assert not np.array_equal(images[0], images[2])  # the demo moves between t = 0 and t = 2
    # frame 1 is the scene at t = 1 (0:2:3 samples 0, 1, 2), as a single `fddc render` draws it
    scene = compile_file(EXAMPLES / "thesis_demo.fdd").scene
    expect = np.round(linear_to_srgb(render_wireframe(evaluate_frame(scene, 1.0), 64, 48)) * 255)
    assert np.array_equal(read_frame8(frames[1]), expect.astype(np.uint8))


def test_frames_resume_keeps_complete_frames(tmp_path: Path) -> None:
    out = tmp_path / "film"
    assert main(_film_argv(out)) == 0
    paths = sorted(out.iterdir())
    paths[1].write_bytes(paths[1].read_bytes()[:40])  # a truncated frame, as a crash could leave
    kept = {p.name: p.stat().st_mtime_ns for p in (paths[0], paths[2])}
    assert main(_film_argv(out, "--resume")) == 0
    for name, mtime in kept.items():
        assert (out / name).stat().st_mtime_ns == mtime
    assert read_image(paths[1]).shape == (48, 64, 3)


@pytest.mark.parametrize("frames, extra, message", [
    ("0:2", (), "--frames"),
    ("2:0:3", (), "--frames"),
    ("0:2:0", (), "--frames"),
    ("0:2:3", ("--trace", "ball"), "--trace"),
])
def test_bad_frames_exit_2(tmp_path: Path, capsys, frames: str, extra: tuple[str, ...], message: str) -> None:
    argv = _film_argv(tmp_path / "film", *extra)
    argv[argv.index("--frames") + 1] = frames
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "film").exists()


def test_frames_render_errors_exit_1(tmp_path: Path, capsys) -> None:
    scene = ir.Scene(objects=(
        ir.Object("ball", ir.Sphere(1.0),
                  surface=(ir.SurfaceState(0, 1, kind="picture", picture="nope.exr"),)),
        ir.Object("lamp", ir.Light(), track=(_at(-3, -3, 6),)),
    ))
    src = tmp_path / "pic.json"
    src.write_text(scene.dumps(), encoding="utf-8")
    argv = ["render", str(src), "--frames", "0:1:2", "-o", str(tmp_path / "film" / "%02d.png"),
            "--size", "16x12", "--workers", "1", "--no-progress"]
    assert main(argv) == 1
    assert "nope.exr" in capsys.readouterr().err
    assert not list((tmp_path / "film").glob("*.png"))
