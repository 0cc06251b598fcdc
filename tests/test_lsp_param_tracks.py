"""Parameter tracks in the editor, end to end over stdio (the real `fdd-lsp`): the object hover's
table per track and the strip's row per track, a hover on a track and on one of its states (an
object's and the scene's `ambient`), a document symbol per track with its states, folding and
semantic tokens of a track's name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import pytest_lsp
from fdd_lsp import canvas, timeline
from fdd_lsp.features.semantic import TOKEN_TYPES
from lsprotocol import types
from lspview_client import CONFIG, decode_png, hover, hover_until_images, images, open_doc
from pytest_lsp import LanguageClient

pytestmark = pytest.mark.asyncio

TEXT = """scene {
  duration 4
  ambient {
    at 0: (0.1, 0.1, 0.1) C0
    at 4: (0.3, 0.3, 0.3)
  }
}
sphere ball radius 1 {
  track { at 0: p (0, 0, 1) }
  radius {
    at 0: 1
    at 2 .. 3: 2 C0
  }
  up { at 0: (0, 1, 0) }
}
light lamp at (0, -5, 6)
"""


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(types.InitializeParams(capabilities=types.ClientCapabilities(
        text_document=types.TextDocumentClientCapabilities(
            document_symbol=types.DocumentSymbolClientCapabilities(hierarchical_document_symbol_support=True))
    )))
    yield
    await lsp_client.shutdown_session()


@pytest.fixture
def uri(client: LanguageClient, tmp_path: Path) -> str:
    path = tmp_path / "tracks.fdd"
    path.write_text(TEXT, encoding="utf-8")
    return open_doc(client, path)


def _rgb8(c: tuple[float, float, float]) -> np.ndarray:
    return np.round(np.asarray(c) * 255).astype(np.uint8)


async def test_object_hover_lists_each_track_and_the_strip_has_a_row_per_track(client, uri):
    md = await hover_until_images(client, uri, 7, 8, 2)  # on "ball"
    assert "**`radius`** track · 2 states" in md and "**`up`** track · 1 state" in md
    assert "| # | ta | tb | interp. | radius | va | vb |" in md
    assert "| 1 | 0 | 0 | C1 | 1 | 1 | 1 |" in md
    assert "| 2 | 2 | 3 | C0 | 2 | 1 | 1 |" in md
    assert "| 1 | 0 | 0 | C1 | (0, 1, 0) | 1 | 1 |" in md
    strip = decode_png(dict(images(md))["timeline of ball"])
    assert strip.shape == (timeline.HEIGHT + 2 * timeline.PARAM_ROW, timeline.WIDTH, 3)
    lay = timeline.Layout(timeline.WIDTH, strip.shape[0], 4.0, 2)
    top, bottom = lay.row("param:0")
    y = (top + bottom) // 2
    assert (strip[y, int((lay.x(2.0) + lay.x(3.0)) / 2)] == _rgb8(canvas.PARAM_BAR)).all()  # [2, 3]
    assert (strip[y, int(lay.x(1.0))] != _rgb8(canvas.PARAM_BAR)).any()  # between the states
    top, bottom = lay.row("param:1")
    assert (strip[(top + bottom) // 2, int(lay.x(0.0)) + 1] == _rgb8(canvas.PARAM_BAR)).all()
    cut_top, _ = lay.row("cut")
    assert cut_top > bottom  # the cut row moved below the track rows


async def test_hover_on_a_track_and_on_its_states(client, uri):
    md = await hover_until_images(client, uri, 11, 9, 3)  # inside "at 2 .. 3: 2 C0"
    assert "**state 2 of the `radius` track of `ball`** · [2, 3] · C0" in md
    assert "radius 2 · va 1 · vb 1" in md
    strip = decode_png(dict(images(md))["timeline of ball"])
    lay = timeline.Layout(timeline.WIDTH, strip.shape[0], 4.0, 2)
    top, bottom = lay.row("param:0")
    y = (top + bottom) // 2
    assert (strip[y, int(lay.x(2.5))] == _rgb8(canvas.HIGHLIGHT)).all()
    assert (strip[y, int(lay.x(0.0)) + 1] == _rgb8(canvas.PARAM_BAR)).all()  # state 1 is not highlighted
    md = await hover(client, uri, 9, 3)  # the word "radius" of the track
    assert md is not None and "**`radius`** track · 2 states of `ball`" in md
    assert "| 2 | 2 | 3 | C0 | 2 | 1 | 1 |" in md
    md = await hover(client, uri, 3, 10)  # inside the scene's ambient state "at 0: (0.1, …)"
    assert md is not None and "**`ambient`** track · 2 states of the scene" in md
    assert "| **1** | 0 | 0 | C0 | (0.1, 0.1, 0.1) | 1 | 1 |" in md


async def test_symbols_folding_and_semantic_tokens_of_tracks(client, uri):
    doc = types.TextDocumentIdentifier(uri)
    syms = await client.text_document_document_symbol_async(types.DocumentSymbolParams(doc))
    by_name = {s.name: s for s in syms}
    ball = by_name["ball"]
    tracks = [k for k in ball.children if k.kind == types.SymbolKind.Property]
    assert [(k.name, k.detail) for k in tracks] == [("radius", "parameter track, 2 states"),
                                                    ("up", "parameter track, 1 state")]
    radius = tracks[0]
    assert radius.selection_range == types.Range(types.Position(9, 2), types.Position(9, 8))
    assert radius.range.start.line == 9 and radius.range.end.line == 12
    assert [s.name for s in radius.children] == ["at 0", "at 2 .. 3"]
    scene = by_name["scene"]
    assert [(k.name, [s.name for s in k.children]) for k in scene.children] == [("ambient", ["at 0", "at 4"])]

    folds = await client.text_document_folding_range_async(types.FoldingRangeParams(doc))
    spans = {(f.start_line, f.end_line) for f in folds}
    assert (9, 11) in spans and (2, 4) in spans  # the radius and ambient blocks

    toks = await client.text_document_semantic_tokens_full_async(types.SemanticTokensParams(doc))
    line = col = 0
    kinds = {}
    data = toks.data
    for k in range(0, len(data), 5):
        line += data[k]
        col = data[k + 1] if data[k] else col + data[k + 1]
        kinds[line, col] = TOKEN_TYPES[data[k + 3]]
    assert kinds[9, 2] == "property"  # radius {
    assert kinds[13, 2] == "property"  # up {: not a keyword of its own elsewhere
    assert kinds[2, 2] == "property"  # ambient {
