"""Navigation end to end: definition, references, highlights, rename across an include, symbols,
folding, selection ranges, document links (the real `fdd-lsp` over stdio)."""

from __future__ import annotations

from pathlib import Path

import pytest
import pytest_lsp
from lsp_session import CONFIG, FddClient, start
from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams

INCLUDED = """let r = 0.5
key k1 at (0, 0, 1)
displacement spin = wheel((0, 0, 1), 1)
"""
MAIN = """include "parts.fdd"
sphere ball radius r in k1 {
  track {
    at 0 .. 2: p (0, 0, r) d spin
  }
  surface {
    at 0: picture "wood.png"
  }
}
NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p k1 )
camera cam at (0, -5, 1) {
  track {
    at 0: l sphere_1 target
  }
}
light lamp at (0, 0, 5) in ball
cut 0 cam
"""


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: FddClient):
    await start(lsp_client)
    yield
    await lsp_client.shutdown_session()


@pytest.fixture
def scene(tmp_path: Path) -> tuple[str, str]:
    (tmp_path / "parts.fdd").write_text(INCLUDED, encoding="utf-8")
    (tmp_path / "wood.png").write_bytes(b"")  # exists; its content is not read by the checks
    return (tmp_path / "main.fdd").as_uri(), (tmp_path / "parts.fdd").as_uri()


def _pos(line: int, ch: int) -> types.Position:
    return types.Position(line, ch)


async def _open(client: FddClient, uri: str) -> None:
    client.open(uri, MAIN)
    assert await client.diagnostics_for(uri, 1) == []


@pytest.mark.asyncio
async def test_definition_across_include_and_auto_named(client: FddClient, scene):
    main, parts = scene
    await _open(client, main)
    doc = types.TextDocumentIdentifier(main)
    loc = await client.text_document_definition_async(types.DefinitionParams(doc, _pos(1, 25)))  # k1
    assert loc.uri == parts and loc.range == types.Range(_pos(1, 4), _pos(1, 6))
    loc = await client.text_document_definition_async(types.DefinitionParams(doc, _pos(1, 19)))  # r
    assert loc.uri == parts and loc.range.start == _pos(0, 4)
    loc = await client.text_document_definition_async(types.DefinitionParams(doc, _pos(3, 31)))  # spin
    assert loc.uri == parts and loc.range.start == _pos(2, 13)
    loc = await client.text_document_definition_async(types.DefinitionParams(doc, _pos(12, 12)))  # sphere_1
    assert loc.uri == main and loc.range == types.Range(_pos(9, 4), _pos(9, 23))  # its generator


@pytest.mark.asyncio
async def test_references_and_highlights(client: FddClient, scene):
    main, parts = scene
    await _open(client, main)
    doc = types.TextDocumentIdentifier(main)
    refs = await client.text_document_references_async(
        types.ReferenceParams(
            context=types.ReferenceContext(include_declaration=True), text_document=doc, position=_pos(1, 25)
        )
    )
    assert sorted((r.uri == parts, r.range.start.line) for r in refs) == [(False, 1), (False, 9), (True, 1)]
    hl = await client.text_document_document_highlight_async(types.DocumentHighlightParams(doc, _pos(3, 24)))
    assert sorted(h.range.start.line for h in hl) == [1, 3]  # r in `radius r` and `(0, 0, r)`


@pytest.mark.asyncio
async def test_rename_across_include(client: FddClient, scene):
    main, parts = scene
    await _open(client, main)
    doc = types.TextDocumentIdentifier(main)
    prep = await client.text_document_prepare_rename_async(types.PrepareRenameParams(doc, _pos(1, 25)))
    assert prep.placeholder == "k1"
    edit = await client.text_document_rename_async(types.RenameParams(doc, _pos(1, 25), "anchor"))
    assert sorted(edit.changes) == sorted([main, parts])
    assert [e.range.start for e in edit.changes[parts]] == [_pos(1, 4)]
    assert sorted(e.range.start.line for e in edit.changes[main]) == [1, 9]
    for bad in ("track", "ball", "2x"):
        with pytest.raises(JsonRpcInvalidParams):
            await client.text_document_rename_async(types.RenameParams(doc, _pos(1, 25), bad))
    with pytest.raises(JsonRpcInvalidParams, match="automatic name"):
        await client.text_document_prepare_rename_async(types.PrepareRenameParams(doc, _pos(12, 12)))


@pytest.mark.asyncio
async def test_symbols_folding_selection_links(client: FddClient, scene, tmp_path: Path):
    main, _ = scene
    await _open(client, main)
    doc = types.TextDocumentIdentifier(main)
    syms = await client.text_document_document_symbol_async(types.DocumentSymbolParams(doc))
    top = [s.name for s in syms]
    assert top == ["ball", "sphere_1", "cam", "cut 0 cam"]
    ball = syms[0]
    assert [c.name for c in ball.children] == ["lamp", "at 0 .. 2", "at 0"]  # the CS tree, then states
    assert "in k1" in ball.detail and syms[1].detail.startswith("FDDObj.ReadSphere")
    assert "positioned by k1" in syms[1].detail
    ws = await client.workspace_symbol_async(types.WorkspaceSymbolParams(query="sp"))
    assert sorted(w.name for w in ws) == ["sphere_1", "spin"]
    folds = await client.text_document_folding_range_async(types.FoldingRangeParams(doc))
    assert (1, 7) in [(f.start_line, f.end_line) for f in folds]
    sel = await client.text_document_selection_range_async(types.SelectionRangeParams(doc, [_pos(3, 18)]))
    chain = []
    node = sel[0]
    while node is not None:
        chain.append(node.range)
        node = node.parent
    assert chain[0] == types.Range(_pos(3, 18), _pos(3, 19))  # the `0`
    assert chain[1] == types.Range(_pos(3, 17), _pos(3, 26))  # (0, 0, r)
    assert chain[-1].start == _pos(0, 0)
    links = await client.text_document_document_link_async(types.DocumentLinkParams(doc))
    assert sorted(lk.target.rsplit("/", 1)[1] for lk in links) == ["parts.fdd", "wood.png"]
