"""Never block, never die: cancellation, failures answered and logged, garbage input, a burst of
1,000 rapid edits, and the UTF-8/UTF-32 negotiation (the real `fdd-lsp` over stdio)."""

from __future__ import annotations

import asyncio
import random
from pathlib import Path

import pytest
import pytest_lsp
from lsp_session import CONFIG, FddClient, start
from lsprotocol import types
from pygls.exceptions import JsonRpcException

from fdd_lang.compiler import compile_text


@pytest_lsp.fixture(config=CONFIG)
async def client(lsp_client: FddClient):
    await start(lsp_client)
    yield
    await lsp_client.shutdown_session()


def _scene(n: int) -> str:
    """n classic lines and an extended object: a few hundred ms to compile at n = 10,000."""
    lines = [f'NEW "FDDObj.ReadSphere" 0.5 t( 0 1 C1 p {i} 0 1 ) ( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 1 )'
             for i in range(n)]
    return "\n".join(lines) + "\nlight lamp at (0, 0, 9)\n"


#: Lines of the cancelled request's document: its re-analysis must outlast the trip of the cancel
#: notification, which waits for the GIL while the analysis thread runs (at 3,000 lines a fresh-clone
#: run answered the request first once the analysis got faster).
CANCEL_LINES = 12_000


@pytest.mark.asyncio
async def test_cancelled_request_and_the_analysis_goes_on(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "big.fdd").as_uri()
    n = CANCEL_LINES
    client.open(uri, _scene(n))
    await client.diagnostics_for(uri, 1, timeout=120)
    # every statement changes, so nothing is reused and the next request waits for this version's
    # whole analysis (an inserted comment line is now re-analysed from caches too fast to cancel)
    v = client.replace_all(uri, _scene(n).replace(" 0.5 ", " 0.75 "))
    fut = client.protocol.send_request(
        types.TEXT_DOCUMENT_DOCUMENT_SYMBOL,
        types.DocumentSymbolParams(types.TextDocumentIdentifier(uri)),
        msg_id="sym-1",
    )
    client.protocol.notify(types.CANCEL_REQUEST, types.CancelParams(id="sym-1"))
    with pytest.raises(JsonRpcException) as err:
        await asyncio.wrap_future(fut)
    assert err.value.code == types.LSPErrorCodes.RequestCancelled or "cancel" in str(err.value).lower()
    # the analysis others wait for was not cancelled with it
    assert await client.diagnostics_for(uri, v, timeout=120) == []
    syms = await client.text_document_document_symbol_async(
        types.DocumentSymbolParams(types.TextDocumentIdentifier(uri))
    )
    assert len(syms) == n + 1


@pytest.mark.asyncio
async def test_a_failing_request_is_answered_logged_and_survived(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "never-opened.fdd").as_uri()
    n = len(client.log_messages)
    with pytest.raises(JsonRpcException, match="not open"):
        await client.text_document_definition_async(
            types.DefinitionParams(types.TextDocumentIdentifier(uri), types.Position(0, 0))
        )
    for _ in range(100):  # the log message follows the error response
        if any("not open" in m.message for m in client.log_messages[n:]):
            break
        await asyncio.sleep(0.05)
    assert any("not open" in m.message for m in client.log_messages[n:])
    ok = (tmp_path / "ok.fdd").as_uri()
    client.open(ok, "sphere a radius 1\n")
    assert [d.code for d in await client.diagnostics_for(ok, 1)] == ["W501"]


GARBAGE = [
    "\x00\x01\x02 NEW NEW NEW ((((((((",
    "(" * 5000 + ")" * 10,
    "sphere " + "a" * 20000,
    'NEW "FDDObj.ReadSphere" t( ' * 300,
    "let x = " + "-" * 3000 + "1",
    "(* never closed\n" * 10,
    "\ufeff\u2028\u2029\r\r\n\x85 sphere a\u00a0radius 1 \U0001f600",
    "} } } ) ) ~ sphere after the end",
    "scene { duration -1 fps 0 size 0 0 } cut x y z",
]


@pytest.mark.asyncio
async def test_garbage_input(client: FddClient, tmp_path: Path):
    rng = random.Random(11)
    alphabet = list("(){}:,.~*#\"=+-^/ \n\t0123456789abcdefgNEWtpld")
    alphabet += ["sphere", "at", "track", "C1", "\U0001f600"]
    texts = GARBAGE + ["".join(rng.choice(alphabet) for _ in range(rng.randint(1, 400))) for _ in range(25)]
    uri = (tmp_path / "g.fdd").as_uri()
    client.open(uri, "")
    await client.diagnostics_for(uri, 1)
    doc = types.TextDocumentIdentifier(uri)
    whole = types.Range(types.Position(0, 0), types.Position(10**4, 0))
    for text in texts:
        v = client.replace_all(uri, text)
        diags = await client.diagnostics_for(uri, v)
        for d in diags:
            assert d.code is not None and d.range.start <= d.range.end
        await client.text_document_document_symbol_async(types.DocumentSymbolParams(doc))
        await client.text_document_semantic_tokens_full_async(types.SemanticTokensParams(doc))
        await client.text_document_folding_range_async(types.FoldingRangeParams(doc))
        await client.text_document_inlay_hint_async(types.InlayHintParams(doc, whole))
        await client.text_document_code_action_async(
            types.CodeActionParams(doc, whole, types.CodeActionContext([]))
        )
        end = text.count("\n")
        await client.text_document_completion_async(types.CompletionParams(doc, types.Position(end, 0)))
        await client.text_document_signature_help_async(types.SignatureHelpParams(doc, types.Position(0, 3)))
    assert not [m for m in client.log_messages if m.type == types.MessageType.Error]


@pytest.mark.asyncio
async def test_burst_of_1000_edits(client: FddClient, tmp_path: Path):
    uri = (tmp_path / "burst.fdd").as_uri()
    text = "light lamp at (0, 0, 5)\nsphere ball radius 1 {\n  track {\n    at 0: p (0, 0, 1)\n  }\n}\n"
    client.open(uri, text)
    await client.diagnostics_for(uri, 1)
    lines = text.split("\n")
    rng = random.Random(5)
    for _ in range(1000):  # type into line 3 (sometimes garbage, sometimes a fix)
        li = 3
        col = rng.randint(0, len(lines[li]))
        ch = rng.choice(["x", "(", " ", "1", ")", "@"])
        if rng.random() < 0.3 and len(lines[li]) > 4:
            lines[li] = lines[li][:col] + lines[li][col + 1 :]
            client.edit(uri, (li, col), (li, min(col + 1, len(lines[li]) + 1)), "")
        else:
            lines[li] = lines[li][:col] + ch + lines[li][col:]
            client.edit(uri, (li, col), (li, col), ch)
    final = client.versions[uri]
    diags = await client.diagnostics_for(uri, final, timeout=120)
    expect = compile_text("\n".join(lines), str(Path(tmp_path / "burst.fdd"))).diagnostics
    assert sorted((d.code, d.range.start.line, d.range.start.character) for d in diags) == sorted(
        (d.code, d.span.start.line, d.span.start.character) for d in expect
    )
    versions = [p.version for p in client.published if p.uri == uri]
    assert versions == sorted(versions)  # never an older version after a newer one
    assert len(versions) < 1000  # superseded versions were coalesced


@pytest.mark.parametrize("encoding", ["utf-8", "utf-32"])
@pytest.mark.asyncio
async def test_position_encoding_negotiation(encoding: str, tmp_path: Path):
    from pytest_lsp import ClientServerConfig  # a fresh server per encoding

    cfg: ClientServerConfig = CONFIG
    client = await cfg.start()
    try:
        res = await start(client, [encoding])  # type: ignore[arg-type]
        assert res.capabilities.position_encoding == encoding
        uri = (tmp_path / "e.fdd").as_uri()
        client.open(uri, "let x = \U0001f600 + 1\n")  # type: ignore[attr-defined]
        diags = await client.diagnostics_for(uri, 1)  # type: ignore[attr-defined]
        e102 = next(d for d in diags if d.code == "E102")
        width = 4 if encoding == "utf-8" else 1
        assert e102.range == types.Range(types.Position(0, 8), types.Position(0, 8 + width))
    finally:
        await client.shutdown_session()  # type: ignore[attr-defined]
        await client.stop()
