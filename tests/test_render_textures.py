"""The seven procedural textures and picture textures."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.render.image import write_image
from fdd_engine.render.kernel import ext
from fdd_engine.render.textures import (
    DARK,
    LIGHT,
    TEXTURE_NAMES,
    PictureCache,
    TextureError,
    evaluate_texture,
    sample_bilinear,
)

RUBIK_COLOURS = np.array(ext.RUBIK)
WATER_CREST, WATER_DEEP = np.array(ext.CREST), np.array(ext.DEEP)
RNG = np.random.default_rng(7)
UV = RNG.random((500, 2))
P = RNG.uniform(-2, 2, (500, 3))


def test_the_seven_textures_exist() -> None:
    assert set(TEXTURE_NAMES) == {"chessboard", "chessboard3d", "mandelbrot", "rainbow", "rubik", "waves",
                                  "yinyang"}


@pytest.mark.parametrize("name", TEXTURE_NAMES)
def test_every_texture_gives_valid_colours_and_a_pattern(name: str) -> None:
    c = evaluate_texture(name, UV, P, 1.0)
    assert c.shape == (500, 3)
    assert np.all(np.isfinite(c)) and np.all((c >= 0) & (c <= 1))
    assert np.ptp(c, axis=0).max() > 0.3  # not a flat colour


def test_chessboard_alternates_across_a_square_boundary() -> None:
    edge = 1 / 8
    uv = np.array([[edge - 0.01, 0.05], [edge + 0.01, 0.05], [edge + 0.01, edge + 0.01]])
    c = evaluate_texture("chessboard", uv, np.zeros((3, 3)))
    assert c[0] == pytest.approx(LIGHT) and c[1] == pytest.approx(DARK) and c[2] == pytest.approx(LIGHT)
    # scale 2 halves the squares
    c2 = evaluate_texture("chessboard", np.array([[0.07, 0.01]]), np.zeros((1, 3)), scale=2.0)
    assert c2[0] == pytest.approx(DARK)


def test_chessboard3d_uses_object_space_cubes() -> None:
    p = np.array([[0.1, 0.1, 0.1], [0.1, 0.1, 0.3], [0.3, 0.1, 0.3], [-0.2, 0.1, 0.1]])
    c = evaluate_texture("chessboard3d", np.zeros((4, 2)), p)
    assert c[0] == pytest.approx(LIGHT) and c[1] == pytest.approx(DARK)
    assert c[2] == pytest.approx(LIGHT) and c[3] == pytest.approx(DARK)
    # cells are centred on the origin: the plane z = 0 (and round-off around it) is mid-cell
    flat = np.array([[0.05, 0.05, 1e-17], [0.05, 0.05, -1e-17]])
    assert np.array_equal(*evaluate_texture("chessboard3d", np.zeros((2, 2)), flat))


def test_mandelbrot_is_black_inside_the_set() -> None:
    # c = 0 and c = -1 are in the set; c = 0.7 + 1.2i is not
    def uv_of(c: complex) -> list[float]:
        return [(c.real + 2.25) / 3.0, (c.imag + 1.5) / 3.0]

    uv = np.array([uv_of(0j), uv_of(-1 + 0j), uv_of(0.7 + 1.2j)])
    out = evaluate_texture("mandelbrot", uv, np.zeros((3, 3)))
    assert out[0] == pytest.approx([0, 0, 0]) and out[1] == pytest.approx([0, 0, 0])
    assert out[2].max() > 0.1


def test_rainbow_runs_through_the_hues() -> None:
    c = evaluate_texture("rainbow", np.array([[0.0, 0.5], [1 / 3, 0.5], [2 / 3, 0.5]]), np.zeros((3, 3)))
    assert c[0] == pytest.approx([1, 0, 0]) and c[1] == pytest.approx([0, 1, 0])
    assert c[2] == pytest.approx([0, 0, 1])


def test_rubik_has_black_borders_and_cube_colours() -> None:
    c = evaluate_texture("rubik", np.array([[1 / 3, 0.5], [1 / 6, 1 / 6]]), np.zeros((2, 3)))
    assert c[0] == pytest.approx([0.02, 0.02, 0.02])
    assert any(np.allclose(c[1], rc) for rc in RUBIK_COLOURS)


def test_yinyang_halves_and_dots() -> None:
    uv = np.array([[0.9, 0.5], [0.1, 0.5], [0.5, 0.75], [0.5, 0.25], [0.02, 0.02]])
    c = evaluate_texture("yinyang", uv, np.zeros((5, 3)))
    assert c[0] == pytest.approx(LIGHT) and c[1] == pytest.approx(DARK)
    assert c[2] == pytest.approx(DARK) and c[3] == pytest.approx(LIGHT)  # the dots
    assert c[4] == pytest.approx([0.5, 0.5, 0.5])  # outside the disc


def test_waves_follow_the_two_plane_waves() -> None:
    # s = 1/2 + 1/4 sin(2π·4(x+z)) + 1/4 sin(2π·4(y - z/2)): crest where both sines are 1
    p = np.array([[1 / 16, 1 / 16, 0.0], [-1 / 16, -1 / 16, 0.0], [0.0, 0.0, 0.0]])
    c = evaluate_texture("waves", np.zeros((3, 2)), p)
    assert c[0] == pytest.approx(WATER_CREST) and c[1] == pytest.approx(WATER_DEEP)
    assert c[2] == pytest.approx(0.5 * (WATER_CREST + WATER_DEEP))
    # it varies over a sphere's surface too (all points at the same distance from the origin)
    ang = np.linspace(0, 2 * np.pi, 50)
    ring = 0.45 * np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], -1)
    assert np.ptp(evaluate_texture("waves", np.zeros((50, 2)), ring)[:, 2]) > 0.3


def test_unknown_texture_is_an_error() -> None:
    with pytest.raises(TextureError, match="unknown texture 'marble'"):
        evaluate_texture("marble", UV, P)


def test_bilinear_sampling_interpolates_between_texels() -> None:
    img = np.zeros((2, 2, 3))
    img[0, 0] = [1, 0, 0]  # top-left
    img[1, 1] = [0, 0, 1]  # bottom-right
    # texel centres: (0.25, 0.75) is the top-left texel, v up
    c = sample_bilinear(img, np.array([[0.25, 0.75], [0.75, 0.25], [0.5, 0.5]]))
    assert c[0] == pytest.approx([1, 0, 0]) and c[1] == pytest.approx([0, 0, 1])
    assert c[2] == pytest.approx([0.25, 0, 0.25])


def test_picture_is_read_once_and_sampled(tmp_path) -> None:
    img = np.zeros((4, 8, 3), np.float32)
    img[:, :4] = [1.0, 0.0, 0.0]
    img[:, 4:] = [0.0, 1.0, 0.0]
    write_image(tmp_path / "pic.exr", img)
    cache = PictureCache(tmp_path)
    c = cache.sample("pic.exr", np.array([[0.1, 0.5], [0.9, 0.5]]))
    assert c[0] == pytest.approx([1, 0, 0]) and c[1] == pytest.approx([0, 1, 0])
    first = cache.get("pic.exr")
    (tmp_path / "pic.exr").unlink()
    assert cache.get("pic.exr") is first  # cached: no second read
    with pytest.raises(TextureError, match="missing.png"):
        cache.get("missing.png")
