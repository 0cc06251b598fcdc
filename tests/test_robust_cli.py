"""Regression tests for what a user tripped over, each run as the user runs it (`fddc …` in a
subprocess): issue 14's numbered bugs and the adversarial pass (docs/robustness.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from cli_run import EXAMPLES, assert_clean_failure, fddc

from fdd_engine.film.output import encode_image

LIGHT = "light lamp intensity 1 at (0, 0, 5)\n"


def _frames(folder: Path, n: int = 3) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        a = np.zeros((6, 8, 3), np.uint8)
        a[:, i] = 200
        p = folder / f"{i:04d}.png"
        p.write_bytes(encode_image(a, ".png"))
        out.append(p)
    return out


def test_film_pack_unpack_info_from_the_command_line(tmp_path: Path) -> None:
    frames = _frames(tmp_path / "frames")
    r = fddc("film", "pack", *frames, "-o", tmp_path / "x.fddfilm")
    assert r.returncode == 0, r.stderr
    r = fddc("film", "info", tmp_path / "x.fddfilm", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["frames"] == 3
    r = fddc("film", "unpack", tmp_path / "x.fddfilm", "-o", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert [p.read_bytes() for p in sorted((tmp_path / "out").iterdir())] == [p.read_bytes() for p in frames]


def test_ir_json_input_is_type_checked_and_semantically_checked(tmp_path: Path) -> None:
    good = fddc("compile", EXAMPLES / "bouncing_ball.fdd")
    assert good.returncode == 0, good.stderr
    ir_json = json.loads(good.stdout)
    cases = {"null.json": "null", "list.json": "[]", "deep.json": "[" * 100_000 + "]" * 100_000,
             "text.json": "not json", "empty.json": ""}
    wrong = json.loads(good.stdout)
    wrong["objects"][0]["name"] = 7
    cases["types.json"] = json.dumps(wrong)
    unknown = json.loads(good.stdout)
    unknown["objects"][0]["geometry"] = {"type": "Teapot"}
    cases["unknown.json"] = json.dumps(unknown)
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        for command in (("render", "-o", tmp_path / "x.png", "--size", "8x6"), ("eval", "--time", "0")):
            r = fddc(command[0], tmp_path / name, *command[1:])
            assert_clean_failure(r, 1)
            assert "not a valid compiled scene" in r.stderr, (name, r.stderr)
    r = fddc("eval", tmp_path / "types.json", "--time", "0")
    assert "objects[0].name: expected a string, got 7" in r.stderr
    # the semantic checks run on IR input as on text: a negative radius, a state with ta > tb
    spheres = [o for o in ir_json["objects"] if o["geometry"]["type"] == "Sphere"]
    spheres[0]["geometry"]["radius"] = -1.0
    (tmp_path / "neg.json").write_text(json.dumps(ir_json))
    r = fddc("render", tmp_path / "neg.json", "-o", tmp_path / "neg.png", "--size", "8x6")
    assert_clean_failure(r, 1)
    assert "E404" in r.stderr and not (tmp_path / "neg.png").exists()


def _pattern_frames(folder: Path, n: int = 4, size: tuple[int, int] = (33, 25)) -> list[np.ndarray]:
    """Frames with a smooth gradient and a moving block (what yuv420p keeps well)."""
    folder.mkdir(parents=True, exist_ok=True)
    w, h = size
    out = []
    for i in range(n):
        a = np.zeros((h, w, 3), np.uint8)
        a[..., 0] = np.linspace(0, 255, w, dtype=np.uint8)[None, :]
        a[..., 2] = np.linspace(255, 0, h, dtype=np.uint8)[:, None]
        a[4:12, 3 + 5 * i:11 + 5 * i] = (240, 240, 40)
        (folder / f"{i:04d}.png").write_bytes(encode_image(a, ".png"))
        out.append(a)
    return out


def test_film_encode_mp4_decodes_back_to_the_frames(tmp_path: Path) -> None:
    from fdd_engine.film.video import read_mp4

    frames = _pattern_frames(tmp_path / "f")
    r = fddc("film", "encode", tmp_path / "f", "-o", tmp_path / "film.mp4", "--fps", "12")
    assert r.returncode == 0, r.stderr
    back = read_mp4(tmp_path / "film.mp4")
    assert len(back) == len(frames)
    def err(got: np.ndarray, want: np.ndarray) -> float:
        return float(np.abs(got[:25, :33].astype(int) - want).mean())

    for i, got in enumerate(back):
        assert got.shape == (26, 34, 3)  # odd sides padded to even for yuv420p
        assert err(got, frames[i]) < 8  # yuv420p halves the chroma: close, not equal
        # each decoded frame is its own source, in order (the block moves 5 pixels a frame)
        assert err(got, frames[i]) < min(err(got, f) for j, f in enumerate(frames) if j != i)
    r = fddc("film", "encode", tmp_path / "f", "-o", tmp_path / "film.avi")
    assert_clean_failure(r, 2)


def test_render_preview_mp4_and_fps_checked_before_rendering(tmp_path: Path) -> None:
    from fdd_engine.film.video import read_mp4

    scene = EXAMPLES / "bouncing_ball.fdd"
    r = fddc("render", scene, "--frames", "0:1:3", "--size", "32x24", "-o", tmp_path / "fr/%04d.png",
             "--preview", tmp_path / "p.mp4", "--workers", "1", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert len(read_mp4(tmp_path / "p.mp4")) == 3
    for extra in (("--fps", "0"), ("--preview", str(tmp_path / "p.webm"))):
        r = fddc("render", scene, "--frames", "0:1:3", "--size", "32x24", "-o", tmp_path / "g/%04d.png",
                 "--preview", tmp_path / "q.gif", *extra)
        assert_clean_failure(r, 2)
        assert not (tmp_path / "g").exists()  # refused before any frame


def test_black_frames_are_never_silent(tmp_path: Path) -> None:
    demo = EXAMPLES / "thesis_demo.fdd"
    r = fddc("render", demo, "--time", "-5", "--size", "32x24", "-o", tmp_path / "a.png")
    assert r.returncode == 0
    assert "warning" in r.stderr and "no object exists at t = -5: the first state starts at 0" in r.stderr
    r = fddc("render", demo, "--time", "2", "--size", "32x24", "-o", tmp_path / "b.png")
    assert r.returncode == 0 and "warning" not in r.stderr
    (tmp_path / "dark.fdd").write_text("scene { ambient (0, 0, 0) }\nsphere s radius 1\n")
    r = fddc("render", tmp_path / "dark.fdd", "--size", "32x24", "-o", tmp_path / "c.png")
    assert r.returncode == 0 and "no light exists at t = 0" in r.stderr
    r = fddc("render", demo, "--frames", "-2:2:5", "--size", "32x24", "-o", tmp_path / "f/%04d.png",
             "--workers", "1", "--no-progress")
    assert r.returncode == 0 and "2 of 5 frames show no object" in r.stderr, r.stderr


def test_eval_prints_no_float_noise_and_never_non_json(tmp_path: Path) -> None:
    wheel = "sphere q radius 1 { track { at 0 .. 2: d wheel((0, 0, 1), %s) } }\n"
    (tmp_path / "w.fdd").write_text(LIGHT + wheel % "0.25")
    r = fddc("eval", tmp_path / "w.fdd", "--time", "1")
    assert r.returncode == 0 and "e-1" not in r.stdout and "(0, 1, 0)" in r.stdout, r.stdout
    r = fddc("eval", tmp_path / "w.fdd", "--time", "1", "--json")
    m = json.loads(r.stdout)["objects"][1]["matrix"]
    assert 0 < abs(m[0][0]) < 1e-12  # JSON keeps the full float
    (tmp_path / "nan.fdd").write_text(LIGHT + wheel % "1e308")
    npz = ("--frames", "0:1:3", "--out", tmp_path / "x.npz")
    for extra in (("--time", "1", "--json"), ("--time", "1"), npz):
        r = fddc("eval", tmp_path / "nan.fdd", *extra)
        assert_clean_failure(r, 1)
        assert r.stdout == "" and "non-finite" in r.stderr and "RuntimeWarning" not in r.stderr
    assert not (tmp_path / "x.npz").exists()
    # a salto's angle overflowing the same way (math.cos(inf) raised), and both rendered
    (tmp_path / "salto.fdd").write_text(LIGHT + wheel.replace("wheel", "salto") % "1e308")
    r = fddc("eval", tmp_path / "salto.fdd", "--time", "1")
    assert_clean_failure(r, 1)
    assert "object 'q' has a non-finite transform" in r.stderr
    for scene in ("nan.fdd", "salto.fdd"):
        r = fddc("render", tmp_path / scene, "-o", tmp_path / "x.png", "--size", "32x24")
        assert_clean_failure(r, 1)
        assert "object 'q': its transform or size is not finite" in r.stderr, r.stderr
    assert not (tmp_path / "x.png").exists()


def test_sizes_counts_and_numbers_have_limits(tmp_path: Path) -> None:
    demo = EXAMPLES / "thesis_demo.fdd"
    out = tmp_path / "x.png"
    for extra, says in ((("--size", "16384x16384"), "too large"), (("--spp", "1000000"), "--spp"),
                        (("--frames", "0:1:1000000000"), "at most 100,000"), (("--size", "-5x5"), "WxH")):
        r = fddc("render", demo, "-o", out, *extra)
        assert_clean_failure(r, 2)
        assert says in r.stderr, r.stderr
    r = fddc("eval", demo, "--frames", "0:1:1000000000", "--out", tmp_path / "x.npz")
    assert_clean_failure(r, 2)
    (tmp_path / "huge.fdd").write_text("scene { size 100000 100000 }\n" + LIGHT + "sphere s radius 1\n")
    r = fddc("render", tmp_path / "huge.fdd", "-o", out)
    assert_clean_failure(r, 2)
    assert "100000x100000 is too large" in r.stderr
    (tmp_path / "big.fdd").write_text(LIGHT + "sphere s radius 1e308\n")
    r = fddc("render", tmp_path / "big.fdd", "-o", out, "--size", "32x24")
    assert_clean_failure(r, 1)
    # the renderer refuses the non-finite camera the scene's extent gives (or the CLI the radius)
    assert "too large to render" in r.stderr or "not finite" in r.stderr
    assert "RuntimeWarning" not in r.stderr
    assert not out.exists()


def test_outputs_are_checked_before_any_work(tmp_path: Path) -> None:
    demo = EXAMPLES / "thesis_demo.fdd"
    (tmp_path / "dir.png").mkdir()
    r = fddc("render", demo, "-o", tmp_path / "dir.png", "--size", "32x24")
    assert_clean_failure(r, 2)
    assert "is a folder" in r.stderr
    r = fddc("eval", demo, "--frames", "0:1:3", "--out", tmp_path / "nope" / "x.npz")
    assert_clean_failure(r, 2)
    assert "does not exist" in r.stderr


def test_resume_over_a_damaged_frame_says_so_without_libpng_noise(tmp_path: Path) -> None:
    argv = ("render", EXAMPLES / "thesis_demo.fdd", "--frames", "0:2:3", "--size", "32x24", "-o",
            tmp_path / "%04d.png", "--workers", "1", "--no-progress")
    assert fddc(*argv).returncode == 0
    clean = (tmp_path / "0001.png").read_bytes()
    (tmp_path / "0001.png").write_bytes(clean[:100])
    r = fddc(*argv, "--resume")
    assert r.returncode == 0
    assert "frame 0001.png is damaged" in r.stderr and "libpng" not in r.stderr, r.stderr
    assert (tmp_path / "0001.png").read_bytes() == clean


def test_live_writers_temporaries_survive_and_dead_ones_are_removed(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    from fdd_engine.film.output import remove_stale_temps

    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_path / f".frame_0000.png.p{sleeper.pid}.abc.tmp.png"
        live.write_bytes(b"x")
        gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                              text=True, check=True)
        dead = tmp_path / f".frame_0000.png.p{int(gone.stdout)}.abc.tmp.png"
        dead.write_bytes(b"x")
        assert remove_stale_temps([tmp_path / "frame_0000.png"]) == 1
        assert live.exists() and not dead.exists()
    finally:
        sleeper.kill()
        sleeper.wait()
    assert os.getpid() > 0


def test_frame_encoding_leaves_nothing_in_the_system_temp_folder(tmp_path: Path) -> None:
    import os

    from fdd_engine.film.output import encode_frame

    tmp = tmp_path / "systmp"
    tmp.mkdir()
    env = {"TMPDIR": str(tmp)}
    r = fddc("render", EXAMPLES / "thesis_demo.fdd", "--frames", "0:2:2", "--size", "32x24", "-o",
             tmp_path / "f/%04d.png", "--workers", "2", "--no-progress", env=env)
    assert r.returncode == 0, r.stderr
    # (Lark keeps its grammar cache there, by design; no frame may pass through it)
    assert [n for n in os.listdir(tmp) if not n.startswith(".lark_cache")] == []
    assert encode_frame(np.zeros((4, 5, 3)))[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_key_that_is_its_own_parent_is_one_error_not_an_unused_warning(tmp_path: Path) -> None:
    (tmp_path / "k.fdd").write_text(LIGHT + "key k in k\nsphere s radius 1\n")
    r = fddc("check", tmp_path / "k.fdd", "--json")
    codes = [d["code"] for d in json.loads(r.stdout)["diagnostics"]]
    assert r.returncode == 1 and codes == ["E213"], r.stdout


def _varint(v: int) -> bytes:
    out = bytearray()
    while True:
        b, v = v & 0x7F, v >> 7
        out.append(b | (0x80 if v else 0))
        if not v:
            return bytes(out)


def test_fddfilm_decompression_bomb_and_trailing_bytes_are_refused(tmp_path: Path) -> None:
    import struct
    import zlib

    w = h = 65536
    payload = _varint(1) + _varint(w * h) + b"\xff" * 4  # one run: 16 GiB of pixels in 10 bytes
    data_start = 26 + 8 + 17 + 4
    head = struct.pack("<8sHBBIII", b"FDDFILM\x1a", 1, 4, 0, w, h, 1)
    meta = head + struct.pack("<d", 0.0) + struct.pack("<BQII", ord("R"), data_start, len(payload),
                                                       zlib.crc32(payload))
    bomb = tmp_path / "bomb.fddfilm"
    bomb.write_bytes(meta + struct.pack("<I", zlib.crc32(meta)) + payload)
    assert bomb.stat().st_size < 100
    for command in (("info", bomb), ("unpack", bomb, "-o", tmp_path / "out")):
        r = fddc("film", *command, timeout=60)
        assert_clean_failure(r, 1)
        assert "larger than" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
    frames = _frames(tmp_path / "frames")
    film = tmp_path / "x.fddfilm"
    assert fddc("film", "pack", *frames, "-o", film).returncode == 0
    film.write_bytes(film.read_bytes() + b"\0")
    r = fddc("film", "info", film)
    assert_clean_failure(r, 1)
    assert "1 stray bytes after the last frame" in r.stderr


def test_a_huge_picture_texture_is_refused_before_it_is_decoded(tmp_path: Path) -> None:
    import OpenImageIO as oiio

    spec = oiio.ImageSpec(8192, 4097, 1, oiio.UINT8)  # one row over the limit; compresses to nothing
    out = oiio.ImageOutput.create(str(tmp_path / "huge.png"))
    assert out.open(str(tmp_path / "huge.png"), spec)
    assert out.write_image(np.zeros((4097, 8192, 1), np.uint8))
    out.close()
    (tmp_path / "p.fdd").write_text(LIGHT + 'sphere s radius 1 { surface { at 0: picture "huge.png" } }\n')
    r = fddc("render", tmp_path / "p.fdd", "-o", tmp_path / "x.png", "--size", "8x6")
    assert_clean_failure(r, 1)
    assert "8192x4097" in r.stderr and "E406" in r.stderr and not (tmp_path / "x.png").exists()


def test_thousands_of_diagnostics_are_capped_and_summarised(tmp_path: Path) -> None:
    (tmp_path / "b.fdd").write_text(LIGHT + "sphere s radius 1 " + "{ " * 10_000 + "\n")
    r = fddc("check", tmp_path / "b.fdd")
    assert_clean_failure(r, 1)
    lines = r.stdout.splitlines()
    assert len(lines) < 400 and "more diagnostics not shown" in r.stdout
    assert lines[-1].startswith("10000 errors") or "errors" in lines[-1]
    r = fddc("check", tmp_path / "b.fdd", "--json")
    assert len(json.loads(r.stdout)["diagnostics"]) > 1000
