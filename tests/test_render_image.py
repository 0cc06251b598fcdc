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


def test_srgb8_thresholds_are_exactly_where_the_float64_formula_changes_code() -> None:
    """Each threshold T[v-1] has code v by the float64 formula and the float32 just below it code v-1,
    so (the code being monotone) the table gives every float32 the formula's code."""
    from fdd_engine.render.image import linear_to_srgb, srgb8, srgb8_thresholds

    def formula(x: np.ndarray) -> np.ndarray:
        return np.round(linear_to_srgb(x.astype(np.float64)) * 255.0).astype(np.int64)

    t = srgb8_thresholds()
    below = np.nextafter(t, np.float32(0.0))
    assert np.array_equal(formula(t), np.arange(1, 256))
    assert np.array_equal(formula(below), np.arange(0, 255))
    assert np.array_equal(srgb8(t), np.arange(1, 256)) and np.array_equal(srgb8(below), np.arange(0, 255))
    rng = np.random.default_rng(4)
    x = np.concatenate([rng.uniform(-0.5, 1.5, 200_000), rng.uniform(0, 0.01, 100_000)]).astype(np.float32)
    assert np.array_equal(srgb8(x), formula(x))
    odd = np.array([np.nan, -np.nan, np.inf, -np.inf, -0.0, 1e-45, 1.0, 2.0], dtype=np.float32)
    assert srgb8(odd).tolist() == [0, 0, 255, 0, 0, 0, 255, 255]


def test_png_is_written_without_a_row_filter_and_reads_back_the_same_codes(tmp_path) -> None:
    import OpenImageIO as oiio

    from fdd_engine.render.image import file_data

    rng = np.random.default_rng(8)
    img = rng.uniform(0, 1, (30, 40, 3)).astype(np.float32)
    write_image(tmp_path / "a.png", img)
    back = oiio.ImageInput.open(str(tmp_path / "a.png"))
    codes = back.read_image(0, 0, 0, 3, oiio.UINT8)
    back.close()
    assert np.array_equal(codes, file_data(img, ".png"))
    raw = (tmp_path / "a.png").read_bytes()
    import zlib

    start = raw.index(b"IDAT") + 4
    length = int.from_bytes(raw[start - 8:start - 4], "big")
    rows = zlib.decompress(raw[start:start + length])
    assert {rows[r * (1 + 40 * 3)] for r in range(30)} == {0}  # every row's filter byte: None


@pytest.mark.parametrize("ext", [".png", ".exr"])
def test_the_film_encoder_writes_the_bytes_store_image_writes(tmp_path, ext: str) -> None:
    """One spec for both writers (image_spec): a single `fddc render` PNG and a film's frame of the
    same pixels are the same file, row filter included."""
    from fdd_engine.film.output import encode_image
    from fdd_engine.render.image import file_data, store_image

    rng = np.random.default_rng(11)
    data = file_data(rng.uniform(0, 1, (24, 32, 3)).astype(np.float32), ext)
    store_image(tmp_path / f"a{ext}", data)
    assert encode_image(data, ext) == (tmp_path / f"a{ext}").read_bytes()


def test_srgb8_keeps_the_shape_and_the_kernel_loop_refuses_wrong_arrays() -> None:
    from fdd_engine.render import kernel
    from fdd_engine.render.image import _bucket_table, srgb8

    x = np.linspace(-0.1, 1.1, 2 * 5 * 3, dtype=np.float32).reshape(2, 5, 3)
    codes = srgb8(x)
    assert codes.shape == (2, 5, 3) and codes.dtype == np.uint8
    assert np.array_equal(srgb8(x[:, ::2]), codes[:, ::2])  # a strided view is copied first
    base, thresholds = _bucket_table()
    src = np.zeros(4, np.float32)
    with pytest.raises(ValueError, match="different lengths"):
        kernel.ext.srgb8(src, base, thresholds, np.zeros(3, np.uint8))
    with pytest.raises(ValueError, match="uint8"):
        kernel.ext.srgb8(src, base, thresholds, np.zeros(4, np.int64))
    with pytest.raises(ValueError, match="does not reach 1.0"):
        kernel.ext.srgb8(src, base[:10], thresholds, np.zeros(4, np.uint8))
    with pytest.raises(ValueError, match="thresholds"):
        kernel.ext.srgb8(src, base, thresholds[:255], np.zeros(4, np.uint8))
