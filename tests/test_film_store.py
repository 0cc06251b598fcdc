"""The .fddfilm store: lossless round trips, record choice, damaged files, and `fddc film`."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd_engine.cli import main
from fdd_engine.film import FilmFormatError, iter_frames, pack, read_info, render_film, unpack, write_film
from fdd_engine.film.output import encode_image
from fdd_engine.film.preview import read_frame8
from fdd_engine.film.store import count_adjustments, decode_delta, encode_delta, encode_runlength
from fdd_engine.film.synthetic import moving_square, static_with_ball


def _film(n: int = 6, w: int = 32, h: int = 24) -> list[np.ndarray]:
    """Frames with a moving square plus some noise pixels, so both record kinds are exercised."""
    rng = np.random.default_rng(7)
    out = []
    for t in range(n):
        f = np.full((h, w, 3), 40, np.uint8)
        f[5:11, 2 * t:2 * t + 6] = (220, 30, 30)
        f[rng.integers(0, h, 5), rng.integers(0, w, 5)] = rng.integers(0, 256, (5, 3))
        out.append(f)
    return out


def _decoded(path: Path) -> list[np.ndarray]:
    return [f for _t, f in iter_frames(path)]


@pytest.mark.parametrize("method", ["runlength", "delta", "auto"])
def test_round_trip_is_bit_exact(tmp_path: Path, method: str) -> None:
    frames = _film()
    times = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
    info = write_film(tmp_path / "f.fddfilm", frames, times, method)
    back = list(iter_frames(tmp_path / "f.fddfilm"))
    assert [t for t, _ in back] == times
    assert all(np.array_equal(a, b) for a, (_, b) in zip(frames, back, strict=True))
    assert (info.width, info.height, info.channels, info.frames, info.method) == (32, 24, 3, 6, method)
    if method == "runlength":
        assert set(info.kinds) == {"R"}
    if method == "delta":
        assert info.kinds == ("R",) + ("D",) * 5  # first frame run-length coded, as (B.1) suggests


def test_auto_is_never_larger_than_either_method(tmp_path: Path) -> None:
    frames = [(static_with_ball(None, t, width=60, height=40) * 255).astype(np.uint8) for t in range(4)]
    frames += _film(4, 60, 40)
    sizes = {m: write_film(tmp_path / f"{m}.fddfilm", frames, range(8), m).record_sizes
             for m in ("runlength", "delta", "auto")}
    for k in range(8):
        assert sizes["auto"][k] == min(sizes["runlength"][k], sizes["delta"][k])
    assert "R" in read_info(tmp_path / "auto.fddfilm").kinds[1:]  # the cut back to a new scene


@pytest.mark.parametrize("channels", [1, 2, 4])
def test_other_channel_counts(tmp_path: Path, channels: int) -> None:
    rng = np.random.default_rng(channels)
    frames = [rng.integers(0, 3, (9, 13, channels)).astype(np.uint8) for _ in range(3)]
    write_film(tmp_path / "c.fddfilm", frames, [0, 1, 2], "delta")
    assert all(np.array_equal(a, b) for a, b in zip(frames, _decoded(tmp_path / "c.fddfilm"), strict=True))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.integers(0, 2**32 - 1), st.integers(1, 4))
@pytest.mark.slow
def test_codecs_invert_on_random_frames(w: int, h: int, seed: int, colours: int) -> None:
    rng = np.random.default_rng(seed)
    a = (rng.integers(0, colours, (h, w, 3)) * 60).astype(np.uint8)
    b = a.copy()
    mask = rng.random((h, w)) < 0.3
    b[mask] = (rng.integers(0, colours, (int(mask.sum()), 3)) * 60).astype(np.uint8)
    assert np.array_equal(_rle_back(a), a)
    assert np.array_equal(decode_delta(encode_delta(a, b), a), b)
    assert count_adjustments(a, b) == int(np.any(a != b, axis=2).sum())


def _rle_back(a: np.ndarray) -> np.ndarray:
    from fdd_engine.film.store import decode_runlength

    return decode_runlength(encode_runlength(a), a.shape[1], a.shape[0], a.shape[2])


def test_delta_codes_only_changed_pixels() -> None:
    a = np.zeros((100, 100, 3), np.uint8)
    b = a.copy()
    b[50, 10:20] = 255
    assert count_adjustments(a, b) == 10
    assert count_adjustments(None, b) == 10  # against a blank frame (Table B.4 row iii)
    assert len(encode_delta(a, b)) < 12  # one span, one run of one colour
    assert len(encode_delta(a, a)) == 2  # no spans, no runs


def test_large_values_need_multibyte_varints(tmp_path: Path) -> None:
    # one run covering 300 x 300 pixels: lengths beyond 2**14 must survive the varint coding
    frames = [np.zeros((300, 300, 3), np.uint8), np.full((300, 300, 3), 9, np.uint8)]
    frames[1][299, 299] = 0
    write_film(tmp_path / "big.fddfilm", frames, [0, 1], "delta")
    assert all(np.array_equal(a, b) for a, b in zip(frames, _decoded(tmp_path / "big.fddfilm"), strict=True))


def test_bad_input_frames_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="8-bit"):
        write_film(tmp_path / "x.fddfilm", [np.zeros((2, 2, 3), np.float32)], [0])
    with pytest.raises(ValueError, match="frame 1 is 3x2x3"):
        write_film(tmp_path / "x.fddfilm", [np.zeros((2, 2, 3), np.uint8), np.zeros((2, 3, 3), np.uint8)],
                   [0, 1])
    with pytest.raises(ValueError, match="frames for"):
        write_film(tmp_path / "x.fddfilm", [np.zeros((2, 2, 3), np.uint8)], [0, 1])
    assert not (tmp_path / "x.fddfilm").exists()  # nothing half-written is left behind


def _small_film(tmp_path: Path) -> bytes:
    frames = [np.full((3, 4, 3), 10 * i, np.uint8) for i in range(3)]
    frames[2][1, 1] = 200
    write_film(tmp_path / "s.fddfilm", frames, [0, 1, 2], "delta")
    return (tmp_path / "s.fddfilm").read_bytes()


@pytest.mark.slow
def test_every_truncation_is_a_clear_error(tmp_path: Path) -> None:
    data = _small_film(tmp_path)
    bad = tmp_path / "t.fddfilm"
    for n in range(len(data)):
        bad.write_bytes(data[:n])
        with pytest.raises(FilmFormatError, match=r"t\.fddfilm: .*\(at byte \d+\)"):
            _decoded(bad)


@pytest.mark.slow
def test_every_flipped_byte_is_detected(tmp_path: Path) -> None:
    data = _small_film(tmp_path)
    bad = tmp_path / "c.fddfilm"
    for k in range(len(data)):
        corrupt = bytearray(data)
        corrupt[k] ^= 0x5A
        bad.write_bytes(bytes(corrupt))
        with pytest.raises(FilmFormatError):
            _decoded(bad)


def test_other_version_and_foreign_files(tmp_path: Path) -> None:
    data = bytearray(_small_film(tmp_path))
    struct.pack_into("<H", data, 8, 2)
    (tmp_path / "v.fddfilm").write_bytes(bytes(data))
    with pytest.raises(FilmFormatError, match="version 2 is not supported"):
        read_info(tmp_path / "v.fddfilm")
    (tmp_path / "p.fddfilm").write_bytes(encode_image(np.zeros((2, 2, 3), np.uint8)))
    with pytest.raises(FilmFormatError, match="not an .fddfilm file"):
        read_info(tmp_path / "p.fddfilm")


def test_pack_unpack_png_frames_byte_identical(tmp_path: Path) -> None:
    frames = render_film(None, range(5), tmp_path / "in" / "%03d.png", moving_square, workers=1,
                         progress=False)
    info = pack([tmp_path / "in" / "%03d.png"], tmp_path / "f.fddfilm", "delta", fps=10)
    assert info.times == (0.0, 0.1, 0.2, 0.3, 0.4)
    out = unpack(tmp_path / "f.fddfilm", tmp_path / "out")
    assert [p.name for p in out] == [f"frame_{i:04d}.png" for i in range(5)]
    for a, b in zip(frames, out, strict=True):
        assert np.array_equal(read_frame8(a), read_frame8(b))
        assert a.read_bytes() == b.read_bytes()  # the same encoder, so even the files agree


def test_cli_pack_info_unpack(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    render_film(None, range(4), tmp_path / "in", moving_square, workers=1, progress=False)
    film = tmp_path / "f.fddfilm"
    assert main(["film", "pack", str(tmp_path / "in"), "-o", str(film), "--method", "runlength",
                 "--times", "0:2", "--cyclic"]) == 0
    capsys.readouterr()
    assert main(["film", "info", str(film), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["frames"] == 4 and info["kinds"] == "RRRR" and info["times"] == [0.0, 0.5, 1.0, 1.5]
    assert main(["film", "unpack", str(film), "-o", str(tmp_path / "o" / "%02d.png")]) == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["00.png", "01.png", "02.png", "03.png"]


def test_cli_damaged_film_exit_1_no_traceback(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = _small_film(tmp_path)
    bad = tmp_path / "bad.fddfilm"
    bad.write_bytes(data[:-3])
    capsys.readouterr()
    assert main(["film", "unpack", str(bad), "-o", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert "bad.fddfilm" in err and "at byte" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").iterdir())
    assert main(["film", "info", str(tmp_path / "missing.fddfilm")]) == 2
    assert main(["film", "pack", str(tmp_path / "nothing_here"), "-o", str(tmp_path / "x.fddfilm")]) == 2


def test_cli_pack_mixed_sizes_names_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "a.png").write_bytes(encode_image(np.zeros((4, 4, 3), np.uint8)))
    (tmp_path / "b.png").write_bytes(encode_image(np.zeros((4, 5, 3), np.uint8)))
    capsys.readouterr()
    assert main(["film", "pack", str(tmp_path / "a.png"), str(tmp_path / "b.png"), "-o",
                 str(tmp_path / "m.fddfilm")]) == 1
    err = capsys.readouterr().err
    assert "b.png: 5x4" in err and "a.png is 4x4" in err
    assert not (tmp_path / "m.fddfilm").exists()
