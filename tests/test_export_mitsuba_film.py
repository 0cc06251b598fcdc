"""`fddc mitsuba --frames`: one XML per frame, the cut list choosing each frame's sensor, resources
shared across frames and written once, the film's naming rules and frame times."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.cli import main
from fdd_engine.export import mitsuba as mx
from fdd_engine.export import mitsuba_resources
from fdd_engine.export.mitsuba_film import OutputError, resources_folder, write_film, xml_pattern
from fdd_engine.export.mitsuba_sensor import sensor_to_world
from fdd_engine.time import evaluate_frame, frame_times
from fdd_lang import compile_file

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FLIGHT = EXAMPLES / "flight_camera.fdd"
W, H = 32, 24


@pytest.fixture
def writes(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """How often each resource file is written (the real writer still runs)."""
    counts: dict[str, int] = {}
    real = mitsuba_resources.write_bytes

    def counting(path: str | os.PathLike[str], data: bytes) -> Path:
        counts[os.fspath(path)] = counts.get(os.fspath(path), 0) + 1
        return real(path, data)

    monkeypatch.setattr(mitsuba_resources, "write_bytes", counting)
    return counts


def _unit(v: tuple[float, float, float]) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    return a / np.linalg.norm(a)


@pytest.mark.slow
def test_film_across_the_cut(mi, tmp_path: Path, writes: dict[str, int]) -> None:
    """flight_camera.fdd cuts from the flyer (d 1, m 1) to the watcher (d 2, m 1.5) at t = 5: frames
    at 0 and 4 get the flyer's sensor, the frame at 8 the watcher's, each loads and renders."""
    out = tmp_path / "film"
    argv = ["mitsuba", str(FLIGHT), "--frames", "0:8:3", "--size", f"{W}x{H}", "--spp", "4", "-o", str(out)]
    assert main(argv) == 0
    paths = [out / f"frame_{i:04d}.xml" for i in range(3)]
    assert sorted(p.name for p in out.iterdir() if p.is_file()) == [p.name for p in paths]
    to_world, x_fov = [], []
    with mx.capture_log() as log:
        for p in paths:
            scene = mi.load_file(str(p))
            img = np.array(mi.render(scene))
            assert img.shape == (H, W, 3) and img.max() > 0.0
            to_world.append(np.array(scene.sensors()[0].world_transform().matrix, dtype=np.float64))
            x_fov.append(float(mi.traverse(scene)["sensor.x_fov"]))
    assert log == []

    # Before the cut: the flyer half a metre above the route's first key (-8, -8, 3), looking along
    # its tangent +x, eye 1 unit behind; camera +z (the sensor's up) is world +z.
    np.testing.assert_allclose(to_world[0][:3, 3], (-9.0, -8.0, 3.5), atol=1e-5)
    np.testing.assert_allclose(to_world[0][:3, 2], (1.0, 0.0, 0.0), atol=1e-5)
    np.testing.assert_allclose(to_world[0][:3, 1], (0.0, 0.0, 1.0), atol=1e-5)
    # After it: the watcher at (10, -10, 6) looks at the landmark (0, 0, 1.5), eye 2 units behind.
    view = _unit((-10.0, 10.0, -4.5))
    np.testing.assert_allclose(to_world[2][:3, 2], view, atol=1e-5)
    np.testing.assert_allclose(to_world[2][:3, 3], np.array([10.0, -10.0, 6.0]) - 2.0 * view, atol=1e-4)
    # ... and its field of view: vertical 2·atan(1/(m·d)), horizontal from the 4:3 film.
    for fov, (d, m) in zip((x_fov[0], x_fov[2]), ((1.0, 1.0), (2.0, 1.5)), strict=True):
        expected = 2.0 * math.degrees(math.atan(W / H / (m * d)))
        assert fov == pytest.approx(expected, abs=1e-3)
    # Every frame's sensor is the one of the camera the cut list names at its time.
    scene_ir = compile_file(FLIGHT).scene
    for k, (t, name, d) in enumerate(((0.0, "flyer", 1.0), (4.0, "flyer", 1.0), (8.0, "watcher", 2.0))):
        fr = evaluate_frame(scene_ir, t)
        assert fr.camera.obj.name == name
        np.testing.assert_allclose(to_world[k], sensor_to_world(fr.camera.world, d), atol=1e-5)
    assert not np.allclose(to_world[0], to_world[1])  # the flyer moves

    # The baked landmark texture and the route's points are the same in every frame: one file each,
    # written once, named by all three XMLs.
    res = out / "frame_files"
    files = sorted(res.iterdir())
    assert len(files) == 2 and {f.suffix for f in files} == {".pfm", ".txt"}
    assert writes == {os.fspath(f): 1 for f in files}
    for p in paths:
        text = p.read_text()
        assert all(f"frame_files/{f.name}" in text for f in files)

    # Exporting again finds them in place and writes none of them.
    writes.clear()
    assert main(argv) == 0
    assert writes == {} and sorted(res.iterdir()) == files


@pytest.mark.slow
def test_film_frames_are_the_single_frame_exports(tmp_path: Path) -> None:
    """Frame i is exactly the export at frame_times(A, B, N, cyclic)[i]; salto_metamorphose is cyclic,
    so 0:8:4 samples 0, 2, 4, 6 (8 would repeat frame 0). Its surfaces change over time, and the
    resource folder keeps exactly the files the frames name."""
    scene = compile_file(EXAMPLES / "salto_metamorphose.fdd").scene
    assert scene.settings.cyclic
    times = frame_times(0.0, 8.0, 4, True)
    np.testing.assert_allclose(times, [0.0, 2.0, 4.0, 6.0])
    out = tmp_path / "shot_%02d.xml"
    assert main(["mitsuba", str(EXAMPLES / "salto_metamorphose.fdd"), "--frames", "0:8:4", "--size", "16x12",
                 "-o", str(out)]) == 0
    res = tmp_path / "shot_files"
    for i, t in enumerate(times):
        ref = tmp_path / f"ref_{i}.xml"
        mx.write_frame_xml(evaluate_frame(scene, float(t)), ref, res, size=(16, 12), base_dir=EXAMPLES,
                           lights="matched")  # the CLI's default light model
        assert (tmp_path / f"shot_{i:02d}.xml").read_text() == ref.read_text()
    named = {f.name for f in res.iterdir() if any(f.name in (tmp_path / f"shot_{i:02d}.xml").read_text()
                                                   for i in range(4))}
    assert named == {f.name for f in res.iterdir()} and len(named) >= 2


@pytest.mark.slow
def test_write_film_removes_stale_resources_once_at_the_end(tmp_path: Path) -> None:
    """A resource only frame 0 names survives frames 1.. (removal waits for the last frame); one from
    an earlier export that no frame names is removed."""
    scene = compile_file(EXAMPLES / "salto_metamorphose.fdd").scene
    frames = [evaluate_frame(scene, t) for t in (4.0, 0.0)]  # textured drum, then a colour one
    res = tmp_path / "films" / "files"
    res.mkdir(parents=True)
    stale = res / "old-0123456789ab.pfm"
    stale.write_bytes(b"x")
    film = write_film(frames, tmp_path / "films" / "%d.xml", size=(16, 12), base_dir=EXAMPLES)
    assert film.resources_dir == res and not stale.exists()
    assert sorted(film.resources) == sorted(res.iterdir())
    texts = [p.read_text() for p in film.paths]
    only_first = [r for r in film.resources if r.name in texts[0] and r.name not in texts[1]]
    assert only_first, "the frames were expected to differ in a resource"


@pytest.mark.parametrize("out,pattern", [
    ("out/%04d.xml", "out/%04d.xml"),
    ("out/take%%1_%3d.XML", "out/take%%1_%3d.XML"),
    ("film", os.path.join("film", "frame_%04d.xml")),
    ("film.v2/", os.path.join("film.v2/", "frame_%04d.xml")),
])
def test_xml_pattern(out: str, pattern: str) -> None:
    assert xml_pattern(out) == pattern


@pytest.mark.parametrize("out,message", [
    ("out/%04d.png", ".xml files"),
    ("out/%d_%d.xml", "exactly one integer field"),
    ("out%d/frame.xml", "in the file name"),
    ("film.xml", "not a single file name"),
    ("film.txt", "not a single file name"),
    ("", "frame pattern"),
])
def test_xml_pattern_refuses(out: str, message: str) -> None:
    with pytest.raises(OutputError, match=message):
        xml_pattern(out)


def test_resources_folder_names() -> None:
    assert resources_folder("out/shot_%04d.xml") == Path("out/shot_files")
    assert resources_folder("out/%04d.xml") == Path("out/files")
    assert resources_folder(os.path.join("film", "frame_%04d.xml")) == Path("film/frame_files")


@pytest.mark.parametrize("args,message", [
    (["--frames", "0:10"], "START:END:COUNT"),
    (["--frames", "0:10:0"], "at least 1"),
    (["--frames", "5:1:3"], "before START"),
    (["--frames", "a:1:3"], "START must be a number"),
    (["--frames", "0:1:x"], "whole number"),
    (["--frames", "0:nan:3"], "finite"),
    (["--frames", "0:1:3", "--time", "1"], "not both"),
    (["--frames", "0:1:3", "-o", "{tmp}/film.xml"], "not a single file name"),
    (["--frames", "0:1:3", "-o", "{tmp}/%04d.png"], ".xml files"),
])
def test_bad_film_options_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                                 message: str) -> None:
    argv = ["mitsuba", str(FLIGHT), "-o", str(tmp_path / "film"), "--size", "8x6",
            *(a.replace("{tmp}", str(tmp_path)) for a in args)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # refused before anything was written
