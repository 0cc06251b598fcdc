"""`fddc render`'s flat-image warning (cli/blank.py): is_blank answers from a sample of the pixels
when the sample already differs, and from every pixel otherwise, with the same 1e-6 tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.cli.blank import _SAMPLE_STRIDE, is_blank


@pytest.mark.parametrize("shape", [(48, 64, 3), (48, 64), (1, 1, 3), (300, 400, 4)])
def test_one_colour_is_blank(shape: tuple[int, ...]) -> None:
    assert is_blank(np.full(shape, 0.25, np.float32))
    assert is_blank(np.zeros((0, 4, 3), np.float32))


def test_a_one_channel_image_whose_columns_differ_is_not_blank() -> None:
    """Every pixel is compared with every other, not only with those of its column."""
    a = np.tile(np.linspace(0.0, 1.0, 64, dtype=np.float32), (48, 1))  # each column one value
    assert not is_blank(a)
    assert not is_blank(np.repeat(a[:, :, None], 3, axis=2))


def test_a_spread_below_the_tolerance_is_still_blank() -> None:
    a = np.full((40, 50, 3), 0.5, np.float32)
    a[7, 3, 1] += 4e-7
    assert is_blank(a)


@pytest.mark.parametrize("where", ["sampled", "between samples", "last pixel"])
def test_one_different_pixel_is_not_blank_wherever_it_is(where: str) -> None:
    a = np.full((120, 160, 3), 0.5, np.float32)
    flat = a.reshape(-1, 3)
    index = {"sampled": 2 * _SAMPLE_STRIDE, "between samples": _SAMPLE_STRIDE + 1,
             "last pixel": flat.shape[0] - 1}[where]
    flat[index, 2] = 0.75
    assert not is_blank(a)
    assert not is_blank(a[:, :, 2])  # a one-channel image


def test_a_rendered_scene_is_not_blank_and_an_empty_view_is(tmp_path) -> None:
    """Through the command: a scene seen gives no warning, the same camera turned away gives one."""
    import subprocess
    import sys

    seen = """light lamp at (-3, -4, 6)
sphere ball radius 0.8 at (0, 0, 1) { surface { at 0: color diffuse (0.6, 0.2, 0.15) } }
camera cam distance 1.5 magnification 1 { track { at 0: p (-6, -3, 3) l ball target } }
"""
    away = seen.replace("l ball target", "l lamp target")  # the ball 73° off the view axis
    for name, text, warned in (("seen", seen, False), ("away", away, True)):
        src = tmp_path / f"{name}.fdd"
        src.write_text(text)
        done = subprocess.run([sys.executable, "-m", "fdd_engine.cli", "render", str(src), "-o",
                               str(tmp_path / f"{name}.png"), "--size", "64x48", "--spp", "1"],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        assert ("one flat colour" in done.stderr) is warned, done.stderr
        if not warned:  # nothing else on stderr: no leak reports at exit after the scene was frozen
            assert done.stderr == ""
