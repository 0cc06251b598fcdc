"""Animated GIF preview, NXNY tiling and the contact sheet."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from fdd_engine.film import PreviewError, contact_sheet, nxny, write_contact_sheet, write_gif
from fdd_engine.film.preview import read_frame8, resize_area

COLOURS = [(200, 0, 0), (0, 200, 0), (0, 0, 200), (200, 200, 0), (0, 200, 200)]


def _flat(n: int, w: int = 320, h: int = 240) -> list[np.ndarray]:
    return [np.full((h, w, 3), COLOURS[i % len(COLOURS)], np.uint8) for i in range(n)]


def _subimages(path: Path) -> list[np.ndarray]:
    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    out = []
    k = 0
    while inp.seek_subimage(k, 0):
        spec = inp.spec()
        out.append(np.asarray(inp.read_image(k, 0, 0, 3, oiio.UINT8)).reshape(spec.height, spec.width, 3))
        k += 1
    inp.close()
    return out


def test_gif_has_every_frame(tmp_path: Path) -> None:
    frames = _flat(5, 40, 30)
    frames[2][10:20, 10:20] = 255
    write_gif(tmp_path / "p.gif", frames, fps=12.5)
    back = _subimages(tmp_path / "p.gif")
    assert len(back) == 5
    assert all(b.shape == (30, 40, 3) for b in back)
    for f, b in zip(frames, back, strict=True):  # flat colours survive the 256-colour palette
        assert np.abs(f.astype(int) - b.astype(int)).max() <= 8
    inp = oiio.ImageInput.open(str(tmp_path / "p.gif"))
    fps = inp.spec().getattribute("FramesPerSecond", oiio.TypeDesc("rational"))
    inp.close()
    assert fps is not None and fps[0] / fps[1] == pytest.approx(12.5, rel=0.05)


def test_gif_refuses_bad_input(tmp_path: Path) -> None:
    with pytest.raises(PreviewError, match="at least one frame"):
        write_gif(tmp_path / "p.gif", [])
    with pytest.raises(PreviewError, match="frame 1 is 4x4"):
        write_gif(tmp_path / "p.gif", [np.zeros((3, 3, 3), np.uint8), np.zeros((4, 4, 3), np.uint8)])
    with pytest.raises(PreviewError, match=".gif"):
        write_gif(tmp_path / "p.mp4", _flat(1, 4, 4))
    assert not list(tmp_path.iterdir())


def test_nxny_hand_computed() -> None:
    # 4 frames 4:3 into 640x480: a row, then a second row -> 2 x 2 tiles of 320x240
    assert nxny(4, 640, 480, 320, 240) == (2, 2, 320, 240)
    # 5 frames: a third row -> tiles 160 high, 213 wide, 3 per row
    assert nxny(5, 640, 480, 320, 240) == (3, 3, 213, 160)
    assert nxny(1, 640, 480, 320, 240) == (1, 1, 640, 480)
    # wide container, square frames: columns are added first
    assert nxny(3, 300, 100, 10, 10) == (3, 1, 100, 100)
    with pytest.raises(PreviewError):
        nxny(0, 640, 480, 320, 240)


def test_contact_sheet_layout(tmp_path: Path) -> None:
    sheet = contact_sheet(_flat(4), width=640)
    assert sheet.shape == (480, 640, 3)
    assert np.array_equal(sheet[:240, :320], _flat(1)[0])  # same size: the frame itself
    five = contact_sheet(_flat(5), width=640)
    assert five.shape == (320, 639, 3)  # 3 columns of 213, 2 used rows of 160
    for k, colour in enumerate(COLOURS):
        r, c = divmod(k, 3)
        assert (five[r * 160:(r + 1) * 160, c * 213:(c + 1) * 213] == colour).all()
    assert (five[160:, 426:] == 0).all()  # the empty sixth tile
    write_contact_sheet(tmp_path / "s.png", _flat(5), width=640)
    assert read_frame8(tmp_path / "s.png").shape == (320, 639, 3)


def test_resize_area_averages() -> None:
    a = (np.arange(16, dtype=np.uint8).reshape(4, 4, 1) * 10)
    assert resize_area(a, 2, 2)[..., 0].tolist() == [[25, 45], [105, 125]]
    assert resize_area(a, 8, 8).shape == (8, 8, 1)
    assert resize_area(a, 8, 8)[::2, ::2, 0].tolist() == a[..., 0].tolist()
