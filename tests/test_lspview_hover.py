"""Hover end to end: the real `fdd-lsp` over stdio, its Markdown and its PNG pictures decoded."""

from __future__ import annotations

import numpy as np
import pytest
import pytest_lsp
from fdd_lsp import canvas, timeline
from lsprotocol import types
from lspview_client import CONFIG, EXAMPLES, change, decode_png, hover, hover_until_images, images, open_doc
from pytest_lsp import LanguageClient

pytestmark = pytest.mark.asyncio


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(types.InitializeParams(capabilities=types.ClientCapabilities()))
    yield
    await lsp_client.shutdown_session()


def _rgb8(c: tuple[float, float, float]) -> np.ndarray:
    return np.round(np.asarray(c) * 255).astype(np.uint8)


async def test_object_hover_has_track_table_and_two_pictures(client: LanguageClient):
    uri = open_doc(client, EXAMPLES / "thesis_demo.fdd")
    md = await hover_until_images(client, uri, 1, 10, 2)  # on "FDDObj.ReadSphere"
    assert "**`sphere_1`** · sphere" in md
    assert "| # | ta | tb | interp. | position |" in md
    assert "| 1 | 0 | 0 | C1 | (3, 0, 1) |" in md
    assert "salto(1, 0, 0, 1)" in md
    pics = dict(images(md))
    strip = decode_png(pics["timeline of sphere_1"])
    path = decode_png(pics["path of sphere_1"])
    assert strip.shape == (timeline.HEIGHT, timeline.WIDTH, 3) == (72, 480, 3)
    assert path.shape == (200, 320, 3)
    assert all(len(b) <= 40_000 for b in pics.values())
    lay = timeline.Layout(480, 72, 10.0)
    top, bottom = lay.row("at")
    y = (top + bottom) // 2 - 2
    x = int((lay.x(5.0) + lay.x(7.0)) / 2)  # the middle of state 2, [5, 7]
    assert (strip[y, x] == _rgb8(canvas.AT_BAR)).all()
    assert (strip[y, int(lay.x(3.0))] == _rgb8(canvas.BACKGROUND)).all()  # no state at t = 3
    # the path view shows the orange path and the numbered keys on the neutral background
    assert (np.abs(path.astype(int) - _rgb8(canvas.BACKGROUND)).sum(axis=2) > 60).sum() > 200


async def test_state_hover_highlights_the_state_and_shows_the_scene(client: LanguageClient):
    uri = open_doc(client, EXAMPLES / "thesis_demo.fdd")
    md = await hover_until_images(client, uri, 1, 54, 3)  # inside "( 5 7 C1 d ... )"
    assert "**state 2 of `sphere_1`** · [5, 7]" in md
    assert "| t | world position | orientation |" in md
    # the state has no position of its own (it moves between its neighbours'); a salto's turns are
    # whole at both ends
    assert "| 5 | (2, 2.5, 1) | identity |" in md
    assert "| 7 | (1.466, 3.836, 1) | identity |" in md
    pics = images(md)
    scenes = [decode_png(b) for alt, b in pics if alt.startswith("scene at t = ")]
    assert [s.shape for s in scenes] == [(180, 240, 3)] * 2  # at ta = 5 and tb = 7
    strip = decode_png(dict(pics)["timeline of sphere_1"])
    lay = timeline.Layout(480, 72, 10.0)
    top, bottom = lay.row("at")
    y = (top + bottom) // 2 - 2
    assert (strip[y, int(lay.x(6.0))] == _rgb8(canvas.HIGHLIGHT)).all()
    assert (strip[y, int(lay.x(0.0)) + 1] == _rgb8(canvas.AT_BAR)).all()  # state 1 is not highlighted
    # the hovered sphere is drawn in the highlight colour
    hot = _rgb8(canvas.HIGHLIGHT).astype(int)
    assert min((np.abs(s.astype(int) - hot).sum(axis=2) < 30).sum() for s in scenes) > 20


async def test_hover_on_numbers_displacements_textures_and_cuts(client: LanguageClient):
    uri = open_doc(client, EXAMPLES / "thesis_demo.fdd")
    assert "**radius** — parameter 1 of FDDObj.ReadSphere" in await hover(client, uri, 1, 24)
    assert "**tb** — state 2 of sphere_1" in await hover(client, uri, 1, 51)
    md = await hover(client, uri, 1, 81)
    assert "**turns of FDDDis.NewSalto** — state 2 of sphere_1" in md
    md = await hover(client, uri, 1, 62)
    assert "**FDDDis.NewSalto** · classic displacement" in md and "`turns`" in md and "turns = 1" in md
    ball = open_doc(client, EXAMPLES / "bouncing_ball.fdd")
    md = await hover_until_images(client, ball, 26, 20, 1)  # "texture chessboard"
    assert "**chessboard** · texture" in md and "8 x 8 squares" in md
    swatch = decode_png(dict(images(md))["texture chessboard"])
    assert swatch.shape == (96, 96, 3)
    assert swatch.max() > 200 and swatch.min() < 80  # light and dark squares (0.9 and 0.05 linear)
    md = await hover_until_images(client, ball, 36, 1, 1)  # "cut 0 cam"
    assert "**cut** at t = 0 → camera `cam`" in md
    view = decode_png(dict(images(md))["scene at t = 0"])
    assert view.shape == (180, 240, 3)
    assert await hover(client, uri, 0, 3) is None  # the header line is no object


async def test_cold_hover_answers_with_text_first_and_never_fails(client: LanguageClient):
    uri = open_doc(client, EXAMPLES / "ballet.fdd")
    for line in range(0, 40):
        for ch in (0, 4, 8, 14, 22):
            await hover(client, uri, line, ch)  # every answer is valid Markdown or None
    md = await hover(client, uri, 0, 0)
    assert md is None or isinstance(md, str)


@pytest.mark.parametrize("where", [(15, 8)])
async def test_hover_follows_edits(client: LanguageClient, where):
    path = EXAMPLES / "bouncing_ball.fdd"
    text = path.read_text()
    uri = open_doc(client, path, text)
    md = await hover_until_images(client, uri, *where, 2)
    assert "| 1 | 0 | 3 | C1 | `hops` |" in md
    change(client, uri, text.replace("at 0 .. 3: p hops", "at 0 .. 2: p hops"), 2)
    md = await hover_until_images(client, uri, *where, 2)
    assert "| 1 | 0 | 2 | C1 | `hops` |" in md
