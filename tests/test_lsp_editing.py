"""Editing help end to end: completion in each context, resolve, signature help, formatting,
semantic tokens, inlay hints, code lenses, code actions applied and re-checked (real `fdd-lsp`)."""

from __future__ import annotations

from pathlib import Path

import pytest
import pytest_lsp
from lsp_session import CONFIG, FddClient, start
from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidRequest

from fdd_lang.fmt import format_text

SCENE = """let r = 0.5
displacement spin = wheel((0, 0, 1), 1)
sphere ball radius r {
  track {
    at 0 .. 2: p (0, 0, r)
  }
}
key k1 at (0, 0, 1)
camera cam at (0, -5, 1)
light lamp at (0, 0, 5)
"""


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: FddClient):
    await start(lsp_client)
    yield
    await lsp_client.shutdown_session()


def _p(line: int, ch: int) -> types.Position:
    return types.Position(line, ch)


async def _labels(client: FddClient, uri: str, text: str, line: int, ch: int) -> list[str]:
    v = client.replace_all(uri, text)
    await client.diagnostics_for(uri, v)
    got = await client.text_document_completion_async(
        types.CompletionParams(types.TextDocumentIdentifier(uri), _p(line, ch))
    )
    return [i.label for i in got.items]


@pytest.mark.asyncio
async def test_completion_contexts(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "c.fdd").as_uri()
    client.open(uri, SCENE)
    await client.diagnostics_for(uri, 1)
    # a new statement: statement keywords (object kinds as snippets)
    labels = await _labels(client, uri, SCENE + "\n", 10, 0)
    assert {"sphere", "NEW", "let", "cut", "include"} <= set(labels)
    # a cut's camera: cameras only
    labels = await _labels(client, uri, SCENE + "cut 0 ", 10, 6)
    assert labels == ["cam"]
    # p NAME inside ball's own state: objects (not ball itself) and constants
    text = SCENE.replace("p (0, 0, r)", "p ")
    labels = await _labels(client, uri, text, 4, 17)
    assert "k1" in labels and "r" in labels and "ball" not in labels
    # after d: the displacement functions and the named one
    text = SCENE.replace("p (0, 0, r)", "d ")
    labels = await _labels(client, uri, text, 4, 17)
    assert {"wheel", "salto", "translation", "rotate", "spin"} <= set(labels)
    # a texture
    text = SCENE + "plane floor { surface { at 0: texture "
    labels = await _labels(client, uri, text, 10, len("plane floor { surface { at 0: texture "))
    assert "chessboard" in labels and "waves" in labels
    # classic generators after NEW, with a snippet
    v = client.replace_all(uri, SCENE + "NEW ")
    await client.diagnostics_for(uri, v)
    got = await client.text_document_completion_async(
        types.CompletionParams(types.TextDocumentIdentifier(uri), _p(10, 4))
    )
    sphere = next(i for i in got.items if i.label == "FDDObj.ReadSphere")
    assert sphere.insert_text_format == types.InsertTextFormat.Snippet and "${1:radius}" in sphere.insert_text
    resolved = await client.completion_item_resolve_async(sphere)
    assert "radius" in resolved.documentation.value
    # a new name is being declared: nothing to offer
    assert await _labels(client, uri, SCENE + "sphere ", 10, 7) == []


@pytest.mark.asyncio
async def test_signature_help(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "s.fdd").as_uri()
    text = 'sphere a { track { at 0: d wheel((0, 0, 1), 2) } }\nNEW "FDDObj.ReadCylinder" 1 2 t\n'
    client.open(uri, text)
    await client.diagnostics_for(uri, 1)
    doc = types.TextDocumentIdentifier(uri)
    sh = await client.text_document_signature_help_async(types.SignatureHelpParams(doc, _p(0, 44)))
    assert sh.signatures[0].label == "wheel(axis, frequency)" and sh.active_parameter == 1
    sh = await client.text_document_signature_help_async(types.SignatureHelpParams(doc, _p(1, 28)))
    assert sh.signatures[0].parameters[sh.active_parameter].label == "height"


@pytest.mark.asyncio
async def test_formatting(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "f.fdd").as_uri()
    text = "sphere   ball radius 1 {track{at 0: p (0,0,1)}}\n# keep me\nlight   lamp at (0,0,5)\n"
    client.open(uri, text)
    await client.diagnostics_for(uri, 1)
    doc = types.TextDocumentIdentifier(uri)
    opts = types.FormattingOptions(tab_size=2, insert_spaces=True)
    edits = await client.text_document_formatting_async(types.DocumentFormattingParams(doc, opts))
    assert edits
    # applied by the client, the text is the formatter's, and it still means the same
    for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
        lines = text.split("\n")
        a = sum(len(x) + 1 for x in lines[: e.range.start.line]) + e.range.start.character
        b = sum(len(x) + 1 for x in lines[: e.range.end.line]) + e.range.end.character
        text = text[:a] + e.new_text + text[b:]
    assert text == format_text(text)[0]
    v = client.replace_all(uri, text)
    assert await client.diagnostics_for(uri, v) == []
    # range formatting touches only the range
    v = client.replace_all(uri, text + "key   k1\n")
    await client.diagnostics_for(uri, v)
    rng = types.Range(_p(0, 0), _p(1, 0))
    params = types.DocumentRangeFormattingParams(doc, rng, opts)
    edits = await client.text_document_range_formatting_async(params)
    assert list(edits) == []
    # a syntax error: a clear error, no edits
    v = client.replace_all(uri, "sphere ball radius {\n")
    await client.diagnostics_for(uri, v)
    with pytest.raises(JsonRpcInvalidRequest, match="cannot format"):
        await client.text_document_formatting_async(types.DocumentFormattingParams(doc, opts))


@pytest.mark.asyncio
async def test_semantic_tokens_full_and_delta(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "t.fdd").as_uri()
    client.open(uri, SCENE)
    await client.diagnostics_for(uri, 1)
    doc = types.TextDocumentIdentifier(uri)
    full = await client.text_document_semantic_tokens_full_async(types.SemanticTokensParams(doc))
    legend = ["keyword", "number", "string", "comment", "variable", "function", "type", "enumMember",
              "property", "operator"]
    data = list(full.data)
    first = [(data[i], data[i + 1], data[i + 2], legend[data[i + 3]], data[i + 4]) for i in range(0, 20, 5)]
    # let, then r: a declaration (1), read-only (2)
    assert first[:2] == [(0, 0, 3, "keyword", 0), (0, 4, 1, "variable", 1 | 2)]
    v = client.edit(uri, (2, 7), (2, 11), "balloon")
    await client.diagnostics_for(uri, v)
    d = await client.text_document_semantic_tokens_full_delta_async(
        types.SemanticTokensDeltaParams(doc, full.result_id)
    )
    assert isinstance(d, types.SemanticTokensDelta) and len(d.edits) == 1
    e = d.edits[0]
    patched = data[: e.start] + list(e.data or []) + data[e.start + e.delete_count :]
    again = await client.text_document_semantic_tokens_full_async(types.SemanticTokensParams(doc))
    assert patched == list(again.data)


@pytest.mark.asyncio
async def test_inlay_hints(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "i.fdd").as_uri()
    text = 'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 1 2 3 )\nlight lamp at (0, 0, 5)\n'
    client.open(uri, text)
    assert await client.diagnostics_for(uri, 1) == []
    hints = await client.text_document_inlay_hint_async(
        types.InlayHintParams(types.TextDocumentIdentifier(uri), types.Range(_p(0, 0), _p(2, 0)))
    )
    got = [(h.position.line, h.position.character, h.label) for h in hints]
    assert (0, 24, "radius:") in got and (0, 29, "ta:") in got and (0, 31, "tb:") in got
    assert (0, 45, "→ (1, 2, 3)") in got and (1, 23, "→ (0, 0, 5)") in got
    # switched off by the settings
    client.set_configuration({"inlayHints": {"positions": False}}, section="fdd")
    client.workspace_did_change_configuration(types.DidChangeConfigurationParams(settings=None))
    for _ in range(50):
        hints = await client.text_document_inlay_hint_async(
            types.InlayHintParams(types.TextDocumentIdentifier(uri), types.Range(_p(0, 0), _p(2, 0)))
        )
        if not any(h.label.startswith("→") for h in hints):
            break
    assert hints and not any(h.label.startswith("→") for h in hints)


@pytest.mark.asyncio
async def test_code_lenses(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "l.fdd").as_uri()
    client.open(uri, SCENE)
    await client.diagnostics_for(uri, 1)
    doc = types.TextDocumentIdentifier(uri)
    lenses = await client.text_document_code_lens_async(types.CodeLensParams(doc))
    ball = [x for x in lenses if x.command.arguments[1] == "ball"]
    assert [x.command.command for x in ball] == ["fdd.preview", "fdd.renderFrame", "fdd.crosscheck"]
    assert ball[1].command.title == "Render frame at 0" and ball[0].range.start == _p(2, 0)
    assert list(ball[0].command.arguments) == [uri, "ball", 0.0]


def _apply(text: str, edits: list[types.TextEdit]) -> str:
    lines = text.split("\n")
    offs = [0]
    for ln in lines:
        offs.append(offs[-1] + len(ln) + 1)
    for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
        a = offs[e.range.start.line] + e.range.start.character
        b = offs[e.range.end.line] + e.range.end.character
        text = text[:a] + e.new_text + text[b:]
    return text


async def _act(client: FddClient, uri: str, text: str, line: int, title_start: str) -> tuple[str, int]:
    acts = await client.text_document_code_action_async(
        types.CodeActionParams(
            types.TextDocumentIdentifier(uri),
            types.Range(_p(line, 0), _p(line, 0)),
            types.CodeActionContext([]),
        )
    )
    act = next(a for a in acts if a.title.startswith(title_start))
    new = _apply(text, act.edit.changes[uri])
    return new, client.replace_all(uri, new)


@pytest.mark.asyncio
async def test_code_actions_applied_and_rechecked(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "a.fdd").as_uri()
    text = SCENE.replace("light lamp at (0, 0, 5)\n", "").replace("at 0 .. 2: p (0, 0, r)", "at 0 .. 2: p kl")
    text += "sphere s2 radius 1 in k1 {\n  track {\n"
    text += "    at 0 .. 2: p (0, 0, 1)\n    at 1 .. 3: p (1, 0, 1)\n  }\n}\n"
    client.open(uri, text)
    codes = sorted(d.code for d in await client.diagnostics_for(uri, 1))
    assert codes == ["E210", "E302", "W501"]
    text, v = await _act(client, uri, text, 4, "Did you mean 'k1'")
    assert sorted(d.code for d in await client.diagnostics_for(uri, v)) == ["E302", "W501"]
    text, v = await _act(client, uri, text, 12, "Move the state")
    assert [d.code for d in await client.diagnostics_for(uri, v)] == ["W501"]
    text, v = await _act(client, uri, text, 2, "Add a light")  # W501 is on the first object
    assert await client.diagnostics_for(uri, v) == []
    # classic -> extended -> classic: the same scene each time
    text += 'NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 1 2 3 ) ( 1 2 C1 d "FDDDis.NewWheel" 0 0 1 2 )\n'
    v = client.replace_all(uri, text)
    assert await client.diagnostics_for(uri, v) == []
    n = text.count("\n") - 1
    text2, v = await _act(client, uri, text, n, "Convert 'sphere_1' to the extended")
    assert await client.diagnostics_for(uri, v) == [] and "sphere sphere_1 radius 1 {" in text2
    text3, v = await _act(client, uri, text2, n, "Convert 'sphere_1' to a classic")
    assert await client.diagnostics_for(uri, v) == [] and text3 == text
