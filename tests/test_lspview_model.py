"""The custom requests end to end over stdio: fdd/scene, fdd/frames and fdd/edit (an AddAT edit
applied by the client and re-evaluated puts the object where it was at t)."""

from __future__ import annotations

import base64

import numpy as np
import pytest
import pytest_lsp
from lsprotocol import types
from lspview_client import CONFIG, EXAMPLES, change, open_doc, request
from pygls.exceptions import JsonRpcException
from pytest_lsp import LanguageClient

from fdd_engine.render.wireframe import render_wireframe
from fdd_engine.time import evaluate_frame, evaluate_objects
from fdd_lang.compiler import compile_text

pytestmark = pytest.mark.asyncio


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(types.InitializeParams(capabilities=types.ClientCapabilities()))
    yield
    await lsp_client.shutdown_session()


def _apply(text: str, te: dict) -> str:
    lines = text.split("\n")
    starts = np.cumsum([0] + [len(x) + 1 for x in lines[:-1]])
    r = te["range"]
    a = starts[r["start"]["line"]] + r["start"]["character"]
    b = starts[r["end"]["line"]] + r["end"]["character"]
    return text[:a] + te["newText"] + text[b:]


async def test_scene_model(client: LanguageClient):
    uri = open_doc(client, EXAMPLES / "bouncing_ball.fdd")
    s = await request(client, "fdd/scene", {"textDocument": {"uri": uri}})
    assert s["version"] == 1 and s["duration"] == 3.0 and s["fps"] == 25.0 and s["size"] == [320, 240]
    assert (s["errors"], s["cameras"], s["defaultCamera"]) == (0, ["cam"], False)
    names = [o["name"] for o in s["objects"]]
    assert names == ["hops", "ball", "floor", "lamp", "cam"]
    ball = s["objects"][1]
    assert ball["kind"] == "sphere" and ball["dialect"] == "extended" and ball["id"] == 1
    st = ball["track"][0]
    assert (st["ta"], st["tb"], st["position"], st["interpolation"]) == (0, 3, {"ref": "hops"}, "C1")
    assert st["range"]["start"] == {"line": 17, "character": 4}
    assert ball["nameRange"] == {"start": {"line": 15, "character": 7}, "end": {"line": 15, "character": 11}}
    assert ball["surface"][0]["kind"] == "color"
    assert s["cuts"] == [{"time": 0.0, "camera": "cam", "range": s["cuts"][0]["range"]}]
    assert {t["name"] for t in s["tree"]} == set(names)
    demo = open_doc(client, EXAMPLES / "thesis_demo.fdd")
    s = await request(client, "fdd/scene", {"textDocument": {"uri": demo}})
    assert s["defaultCamera"] is True and s["objects"][0]["dialect"] == "classic"
    assert s["objects"][0]["track"][1]["displacements"] == [{"kind": "salto", "params": [1, 0, 0, 1]}]


async def test_frames_active_named_and_free_cameras(client: LanguageClient):
    uri = open_doc(client, EXAMPLES / "bouncing_ball.fdd")
    base = {"textDocument": {"uri": uri}, "start": 0.0, "end": 3.0, "count": 31, "width": 320, "height": 240}
    r = await request(client, "fdd/frames", {**base, "camera": {"kind": "active"}})
    assert r["version"] == 1 and len(r["frames"]) == 31
    assert [o["name"] for o in r["objects"]] == ["hops", "ball", "floor", "lamp", "cam"]
    f0, f30 = r["frames"][0], r["frames"][30]
    assert f0["time"] == 0.0 and f30["time"] == 3.0 and f0["camera"] == "cam"
    ball0 = [ln for ln in f0["lines"] if ln["object"] == 1]
    ball30 = [ln for ln in f30["lines"] if ln["object"] == 1]
    assert ball0 and ball30
    pts0 = np.array(ball0[0]["points"]).reshape(-1, 2)
    pts30 = np.array(ball30[0]["points"]).reshape(-1, 2)
    assert np.all((pts0 >= -3) & (pts0 <= [323, 243]))
    assert pts30[:, 0].mean() > pts0[:, 0].mean() + 50  # the ball moved right across the view (x -4 -> 3.5)
    assert any(ln.get("role") == "grid" and ln["object"] == -1 for ln in f0["lines"])
    assert not any(ln["object"] == 4 for ln in f0["lines"])  # the active camera is not drawn
    # the segments lie on the lines the engine's wireframe renderer draws for the same frame
    scene = compile_text((EXAMPLES / "bouncing_ball.fdd").read_text(), "<x>").scene
    img = render_wireframe(evaluate_frame(scene, 0.0), 320, 240)
    mid = (pts0[0::2] + pts0[1::2]) / 2
    inside = (mid[:, 0] >= 0) & (mid[:, 0] < 320) & (mid[:, 1] >= 0) & (mid[:, 1] < 240)
    lit = img[mid[inside, 1].astype(int), mid[inside, 0].astype(int)].max(axis=1) > 0.05
    assert lit.mean() > 0.9
    named = await request(client, "fdd/frames", {**base, "count": 1,
                                                  "camera": {"kind": "named", "name": "cam"}})
    assert named["frames"][0]["lines"] == f0["lines"]
    free = await request(client, "fdd/frames", {
        **base, "count": 2, "options": {"grid": False, "traces": True},
        "camera": {"kind": "free", "matrix": [[0, -1, 0, 0], [1, 0, 0, -12], [0, 0, 1, 1], [0, 0, 0, 1]],
                   "distance": 1.0, "magnification": 1.0}})
    fr = free["frames"][0]
    assert fr["camera"] is None and any(ln.get("role") == "trace" for ln in fr["lines"])
    assert any(ln["object"] == 4 for ln in fr["lines"])  # a free view shows the scene's camera
    enc = await request(client, "fdd/frames", {**base, "count": 1, "camera": {"kind": "active"},
                                               "encoding": "f32"})
    got = np.frombuffer(base64.b64decode(enc["frames"][0]["lines"][1]["data"]), dtype="<f4")
    assert np.allclose(got, f0["lines"][1]["points"], atol=0.051)
    with pytest.raises(JsonRpcException, match="no camera named 'lamp'"):
        await request(client, "fdd/frames", {**base, "camera": {"kind": "named", "name": "lamp"}})
    with pytest.raises(JsonRpcException, match="count must be"):
        await request(client, "fdd/frames", {**base, "count": 0, "camera": {"kind": "active"}})


async def test_add_state_edit_applied_and_reevaluated(client: LanguageClient):
    path = EXAMPLES / "thesis_demo.fdd"
    text = path.read_text()
    uri = open_doc(client, path, text)
    r = await request(client, "fdd/edit", {"textDocument": {"uri": uri}, "version": 1,
                                           "op": "addState", "object": "sphere_1", "time": 2.0})
    assert r["version"] == 1
    (edits,) = r["edit"]["changes"].values()
    new = _apply(text, edits[0])
    change(client, uri, new, 2)
    s = await request(client, "fdd/scene", {"textDocument": {"uri": uri}})
    assert s["version"] == 2 and s["errors"] == 0
    assert [(x["ta"], x["tb"]) for x in s["objects"][0]["track"]] == [(0, 0), (2, 2), (5, 7), (10, 10)]

    def at2(t: str) -> np.ndarray:
        scene = compile_text(t, str(path)).scene
        return evaluate_objects(scene, ["sphere_1"], np.array([2.0])).world[0, 0, :3, 3]

    assert np.allclose(at2(new), at2(text), atol=1e-5)
    # a gesture on an old version, or an invalid one, writes nothing
    with pytest.raises(JsonRpcException, match="version 2"):
        await request(client, "fdd/edit", {"textDocument": {"uri": uri}, "version": 1,
                                           "op": "removeCut", "time": 0})
    with pytest.raises(JsonRpcException, match="E302"):
        await request(client, "fdd/edit", {"textDocument": {"uri": uri}, "version": 2, "op": "moveState",
                                           "object": "sphere_1", "track": "at", "index": 1, "delta": 3.5})
    with pytest.raises(JsonRpcException, match="no object named 'ghost'"):
        await request(client, "fdd/edit", {"textDocument": {"uri": uri}, "version": 2,
                                           "op": "addState", "object": "ghost", "time": 1})
