"""The hover pictures' sizes follow the `fdd.hover.*` settings (workspace/configuration), end to end."""

from __future__ import annotations

import numpy as np
import pytest
import pytest_lsp
from fdd_lsp import canvas, timeline
from lsp_session import CONFIG, FddClient, start
from lsprotocol import types
from lspview_client import EXAMPLES, decode_png, hover_until_images, images, open_doc

pytestmark = pytest.mark.asyncio


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: FddClient):
    await start(lsp_client)  # a client that answers workspace/configuration
    yield
    await lsp_client.shutdown_session()


async def _sizes(client: FddClient, uri: str) -> dict[str, tuple[int, ...]]:
    md = await hover_until_images(client, uri, 1, 10, 2)  # on sphere_1's "FDDObj.ReadSphere"
    return {alt: decode_png(b).shape for alt, b in images(md)}


async def test_hover_picture_sizes_come_from_the_settings(client: FddClient):
    uri = open_doc(client, EXAMPLES / "thesis_demo.fdd")
    default = {"timeline of sphere_1": (72, 480, 3), "path of sphere_1": (200, 320, 3)}
    assert await _sizes(client, uri) == default
    client.set_configuration({"hover": {"timelineSize": [600, 90], "pathSize": [160, 100]}}, section="fdd")
    client.workspace_did_change_configuration(types.DidChangeConfigurationParams(settings=None))
    want = {"timeline of sphere_1": (90, 600, 3), "path of sphere_1": (100, 160, 3)}
    for _ in range(50):  # the server fetches the settings after the notification
        got = await _sizes(client, uri)
        if got == want:
            break
    assert got == want
    md = await hover_until_images(client, uri, 1, 54, 3)  # state 2, [5, 7]: highlighted in the strip
    strip = decode_png(dict(images(md))["timeline of sphere_1"])
    assert strip.shape == (90, 600, 3)
    lay = timeline.Layout(600, 90, 10.0)
    top, bottom = lay.row("at")
    y = (top + bottom) // 2 - 2
    hot = np.round(np.asarray(canvas.HIGHLIGHT) * 255).astype(np.uint8)
    assert (strip[y, int(lay.x(6.0))] == hot).all()
