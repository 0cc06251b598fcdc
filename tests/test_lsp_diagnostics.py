"""Diagnostics end to end: the real `fdd-lsp` over stdio (pytest-lsp)."""

from __future__ import annotations

from pathlib import Path

import pytest
import pytest_lsp
from lsp_session import CONFIG, FddClient, start
from lsprotocol import types


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: FddClient):
    await start(lsp_client)
    yield
    await lsp_client.shutdown_session()


GOOD = """scene { duration 4 }
sphere ball radius 1 {
  track {
    at 0: p (0, 0, 1)
    at 2 .. 3: p (1, 0, 1)
  }
}
light lamp at (0, -5, 5)
"""


def _uri(tmp_path: Path, name: str) -> str:
    return (tmp_path / name).as_uri()


@pytest.mark.asyncio
async def test_open_change_clear(client: FddClient, tmp_path: Path):
    uri = _uri(tmp_path, "a.fdd")
    client.open(uri, GOOD)
    assert await client.diagnostics_for(uri, 1) == []
    # an overlapping state (E302) with the earlier state as related information
    v = client.edit(uri, (4, 7), (4, 8), "0")  # `at 2 .. 3` -> `at 0 .. 3`
    diags = await client.diagnostics_for(uri, v)
    assert [d.code for d in diags] == ["E302"]
    d = diags[0]
    assert d.range == types.Range(types.Position(4, 4), types.Position(4, 26))
    assert d.severity == types.DiagnosticSeverity.Error and d.source == "fdd"
    assert d.code_description is not None and d.code_description.href.endswith("#e302--states-overlap")
    assert d.related_information is not None
    rel = d.related_information[0]
    assert rel.location.uri == uri and rel.location.range.start == types.Position(3, 4)
    # fixed again: the diagnostics are cleared for that version
    v = client.edit(uri, (4, 7), (4, 8), "2")
    assert await client.diagnostics_for(uri, v) == []


@pytest.mark.asyncio
async def test_utf16_ranges_after_a_non_bmp_line(client: FddClient, tmp_path: Path):
    uri = _uri(tmp_path, "b.fdd")
    text = '# 🎈🎈 balloons\nsphere b radius 1 { surface { at 0: texture marbel } } # 🎈\nlet x = 😀 + 1\n'
    client.open(uri, text)
    diags = {d.code: d for d in await client.diagnostics_for(uri, 1)}
    assert diags["E203"].range.start == types.Position(1, 44)  # no astral character before it
    # `😀` is one code point, two UTF-16 units: the range is [8, 10)
    assert diags["E102"].range == types.Range(types.Position(2, 8), types.Position(2, 10))


@pytest.mark.asyncio
async def test_syntax_error_and_semantic_codes(client: FddClient, tmp_path: Path):
    uri = _uri(tmp_path, "c.fdd")
    client.open(uri, "sphere a radius 1 in b\nsphere b radius 1 in a\ncut 0 a\n")
    codes = sorted(d.code for d in await client.diagnostics_for(uri, 1))
    assert "E213" in codes and "E212" in codes
    e213 = next(d for d in await client.diagnostics_for(uri, 1) if d.code == "E213")
    assert e213.related_information  # the other end of the cycle


@pytest.mark.asyncio
async def test_include_recheck_open_and_on_disk(client: FddClient, tmp_path: Path):
    inc = tmp_path / "parts.fdd"
    inc.write_text("key k1 at (0, 0, 1)\n", encoding="utf-8")
    main = _uri(tmp_path, "main.fdd")
    text = 'include "parts.fdd"\nsphere s radius 1 { track { at 0: p k1 } }\nlight lamp at (0, 0, 5)\n'
    client.open(main, text)
    assert await client.diagnostics_for(main, 1) == []
    # the included file, opened and edited in the editor: `k1` disappears, main gets E210
    inc_uri = inc.as_uri()
    client.open(inc_uri, inc.read_text(encoding="utf-8"))
    await client.diagnostics_for(inc_uri, 1)
    client.edit(inc_uri, (0, 4), (0, 6), "k2")
    codes = lambda ds: sorted(d.code for d in ds)  # noqa: E731
    p = await client.wait_until(main, lambda ds: codes(ds) == ["E210", "W504"])  # W504: the unused k2
    assert p.version == 1
    # closed without saving, then changed on disk: the disk counts again
    client.text_document_did_close(types.DidCloseTextDocumentParams(types.TextDocumentIdentifier(inc_uri)))
    await client.wait_until(main, lambda ds: ds == [])
    inc.write_text("key k1 at (0, 0, 1)\nsphere bad radius -1\n", encoding="utf-8")
    client.workspace_did_change_watched_files(
        types.DidChangeWatchedFilesParams([types.FileEvent(inc_uri, types.FileChangeType.Changed)])
    )
    p = await client.wait_until(main, lambda ds: codes(ds) == ["E404"])
    d = p.diagnostics[0]
    assert d.range.start == types.Position(0, 8)  # the include's path
    assert d.related_information and d.related_information[0].location.uri == inc_uri


@pytest.mark.asyncio
async def test_pull_diagnostics(client: FddClient, tmp_path: Path):
    uri = _uri(tmp_path, "d.fdd")
    client.open(uri, "sphere a radius 1 { track { at 0: p nowhere } }\n")
    rep = await client.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(types.TextDocumentIdentifier(uri))
    )
    assert sorted(d.code for d in rep.items) == ["E210", "W501"]
    again = await client.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(types.TextDocumentIdentifier(uri), previous_result_id=rep.result_id)
    )
    assert again.kind == "unchanged" and again.result_id == rep.result_id


@pytest.mark.asyncio
async def test_an_edit_after_a_line_with_u2028_and_a_form_feed(client: FddClient, tmp_path: Path):
    """LSP lines end only at \\n, \\r\\n or \\r: an edit after a comment holding U+2028 and a form
    feed lands on the line the client means (fdd_lsp.textdoc; str.splitlines counts two more)."""
    uri = _uri(tmp_path, "u2028.fdd")
    client.open(uri, "# a\u2028b\x0cc\nsphere s radius 1\nlight lamp at (0, 0, 5)\n")
    assert await client.diagnostics_for(uri, 1) == []
    v = client.edit(uri, (1, 16), (1, 17), "-1")
    diags = await client.diagnostics_for(uri, v)
    assert [(d.code, d.range.start.line) for d in diags] == [("E404", 1)]
    v = client.edit(uri, (1, 16), (1, 18), "2")
    assert await client.diagnostics_for(uri, v) == []
