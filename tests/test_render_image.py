"""Image output: sRGB PNG, linear EXR, atomic writes."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.render.image import ImageError, linear_to_srgb, read_image, srgb_to_linear, write_image


def _gradient() -> np.ndarray:
    x = np.linspace(0, 1, 16, dtype=np.float32)
    img = np.zeros((4, 16, 3), np.float32)
    img[:, :, 0] = x
    img[:, :, 1] = 0.5
    img[:, :, 2] = 1 - x
    return img


def test_exr_round_trip_is_exact(tmp_path) -> None:
    img = _gradient() * 3.0  # linear values above 1 survive in EXR
    write_image(tmp_path / "a.exr", img)
    assert np.array_equal(read_image(tmp_path / "a.exr"), img)


def test_png_is_srgb_8bit(tmp_path) -> None:
    img = _gradient()
    write_image(tmp_path / "a.png", img)
    raw = read_image(tmp_path / "a.png", linear=False)
    assert raw[0, 0, 1] == pytest.approx(round(float(linear_to_srgb(np.array(0.5))) * 255) / 255)
    back = read_image(tmp_path / "a.png")
    assert np.abs(back - img).max() < 0.01  # 8-bit quantisation in sRGB


def test_srgb_curve_round_trip() -> None:
    x = np.linspace(0, 1, 101)
    assert srgb_to_linear(linear_to_srgb(x)) == pytest.approx(x, abs=1e-12)
    assert linear_to_srgb(np.array(0.5)) == pytest.approx(0.7353569830524495)


def test_write_is_atomic_and_leaves_no_temporary(tmp_path) -> None:
    target = tmp_path / "out.png"
    write_image(target, _gradient())
    before = target.read_bytes()
    with pytest.raises(ValueError):
        write_image(target, np.zeros((0, 3, 3)))  # invalid image: the old file stays untouched
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_missing_folder_and_unreadable_file_are_clear_errors(tmp_path) -> None:
    with pytest.raises(ImageError, match="does not exist"):
        write_image(tmp_path / "nope" / "a.png", _gradient())
    (tmp_path / "junk.png").write_text("not an image")
    with pytest.raises(ImageError, match="junk.png"):
        read_image(tmp_path / "junk.png")


def test_a_failed_write_keeps_the_old_image_and_cleans_up(tmp_path, monkeypatch) -> None:
    import fdd_engine.render.image as image_mod

    target = tmp_path / "out.exr"
    write_image(target, _gradient())
    before = target.read_bytes()

    seen: list[int] = []

    def broken_replace(src, dst):
        seen.append(len(open(src, "rb").read()))  # the complete temporary exists beside the target
        raise OSError("disk full")

    monkeypatch.setattr(image_mod.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_image(target, _gradient() * 2)
    assert seen and seen[0] > 0
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.exr"]
