"""Frame naming, atomic writes under a real crash, and resume (fdd_engine.film.output / render_film)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.film import OutputError, frame_is_complete, frame_paths, render_film, resolve_pattern
from fdd_engine.film.output import atomic_write_bytes, encode_frame, remove_stale_temps
from fdd_engine.film.synthetic import moving_square


def test_pattern_and_folder_naming(tmp_path: Path) -> None:
    assert [p.name for p in frame_paths(tmp_path / "%04d.png", 3)] == ["0000.png", "0001.png", "0002.png"]
    assert frame_paths(str(tmp_path / "f_%d.exr"), 11)[10].name == "f_10.exr"
    assert frame_paths(tmp_path, 2)[1] == tmp_path / "frame_0001.png"
    # a folder that does not exist yet: a trailing slash or no extension
    assert resolve_pattern("renders/") == os.path.join("renders/", "frame_%04d.png")
    assert resolve_pattern("renders") == os.path.join("renders", "frame_%04d.png")
    assert frame_paths(tmp_path / "100%%_%03d.png", 1)[0].name == "100%_000.png"


@pytest.mark.parametrize("bad", ["out/%04d_%04d.png", "out/%s.png", "%04d/frame.png", "out/%04d.jpg",
                                 "film.png", "out/%x.png"])
def test_bad_outputs_are_refused(bad: str) -> None:
    with pytest.raises(OutputError):
        resolve_pattern(bad)


def test_create_makes_the_folder(tmp_path: Path) -> None:
    paths = frame_paths(tmp_path / "a" / "b" / "%02d.png", 2, create=True)
    assert paths[0].parent.is_dir()


_CRASH = textwrap.dedent("""
    import importlib, os, sys
    rf = importlib.import_module("fdd_engine.film.render_film")  # the module, not the function
    from fdd_engine.film.output import atomic_write_bytes
    from fdd_engine.film.synthetic import moving_square
    crash_frame = int(sys.argv[2])
    calls = []
    def writer(tmp, data):
        with open(tmp, "wb") as fh:
            fh.write(data[: len(data) // 2])
            fh.flush()
        os._exit(3)  # the process dies mid-write, as under SIGKILL or a power cut
    def sink_write(path, data):
        calls.append(path)
        if len(calls) == crash_frame + 1:
            return atomic_write_bytes(path, data, write=writer)
        return atomic_write_bytes(path, data)
    rf.atomic_write_bytes = sink_write
    rf.render_film(None, range(6), sys.argv[1], moving_square, workers=1, progress=False)
""")


def _serial(tmp: Path) -> list[bytes]:
    return [p.read_bytes() for p in render_film(None, range(6), tmp / "ref", moving_square, workers=1)]


@pytest.mark.slow
def test_crash_mid_write_leaves_no_partial_frame_and_resume_finishes(tmp_path: Path) -> None:
    out = tmp_path / "film"
    proc = subprocess.run([sys.executable, "-c", _CRASH, str(out), "3"], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 3, proc.stderr
    names = sorted(p.name for p in out.iterdir())
    assert [n for n in names if not n.startswith(".")] == [f"frame_{i:04d}.png" for i in range(3)]
    strays = [n for n in names if n.startswith(".frame_0003.png.")]
    assert len(strays) == 1  # the half-written temporary file, never under the final name
    assert (out / strays[0]).stat().st_size > 0
    kept = {p.name: p.stat().st_mtime_ns for p in out.glob("frame_*.png")}

    paths = render_film(None, range(6), out, moving_square, workers=1, resume=True, progress=False)
    assert [p.read_bytes() for p in paths] == _serial(tmp_path)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # the stray is cleaned up
    for name, mtime in kept.items():
        assert (out / name).stat().st_mtime_ns == mtime  # complete frames were not rendered again


def test_atomic_write_failure_keeps_old_file(tmp_path: Path) -> None:
    target = tmp_path / "x.bin"
    target.write_bytes(b"old")

    def failing(tmp: Path, data: bytes) -> None:
        tmp.write_bytes(data[:2])
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write_bytes(target, b"new contents", write=failing)
    assert target.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [target]


def test_resume_rerenders_truncated_foreign_and_wrong_size_frames(tmp_path: Path) -> None:
    out = tmp_path / "film"
    ref = _serial(tmp_path)
    paths = render_film(None, range(6), out, moving_square, workers=1, progress=False)
    paths[1].write_bytes(ref[1][: len(ref[1]) // 2])  # truncated PNG
    paths[2].write_bytes(b"not an image at all")
    paths[4].write_bytes(encode_frame(np.zeros((5, 7, 3))))  # a valid PNG of the wrong size
    paths[5].unlink()
    assert not frame_is_complete(paths[1]) and not frame_is_complete(paths[2])
    assert frame_is_complete(paths[4]) and not frame_is_complete(paths[4], (32, 24))
    before = paths[0].stat().st_mtime_ns
    render_film(None, range(6), out, moving_square, workers=1, resume=True, progress=False, size=(32, 24))
    assert [p.read_bytes() for p in paths] == ref
    assert paths[0].stat().st_mtime_ns == before


def test_without_resume_everything_is_rendered(tmp_path: Path) -> None:
    out = tmp_path / "f"
    paths = render_film(None, range(2), out, moving_square, workers=1, progress=False)
    paths[0].write_bytes(encode_frame(np.zeros((24, 32, 3))))
    render_film(None, range(2), out, moving_square, workers=1, progress=False)
    assert paths[0].read_bytes() == encode_frame(moving_square(None, 0.0))


def test_remove_stale_temps_only_touches_our_frames(tmp_path: Path) -> None:
    (tmp_path / ".frame_0000.png.abc.tmp.png").write_bytes(b"x")
    (tmp_path / ".other.png.abc.tmp.png").write_bytes(b"x")
    assert remove_stale_temps([tmp_path / "frame_0000.png"]) == 1
    assert [p.name for p in tmp_path.iterdir()] == [".other.png.abc.tmp.png"]


def test_frames_are_srgb_png_of_the_render(tmp_path: Path) -> None:
    from fdd_engine.film.preview import read_frame8
    from fdd_engine.render.image import linear_to_srgb

    [path] = render_film(None, [3.0], tmp_path / "%d.png", moving_square, workers=1, progress=False)
    expect = np.round(linear_to_srgb(moving_square(None, 3.0)) * 255).astype(np.uint8)
    assert np.array_equal(read_frame8(path), expect)


def test_exr_frames_are_linear_and_resumable(tmp_path: Path) -> None:
    from fdd_engine.render.image import read_image

    paths = render_film(None, [0.0, 1.0], tmp_path / "f_%d.exr", moving_square, workers=1, progress=False)
    assert np.allclose(read_image(paths[1]), moving_square(None, 1.0), atol=1e-6)
    before = paths[0].stat().st_mtime_ns
    render_film(None, [0.0, 1.0], tmp_path / "f_%d.exr", moving_square, workers=1, progress=False,
                resume=True, size=(32, 24))
    assert paths[0].stat().st_mtime_ns == before
