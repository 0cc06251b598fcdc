"""Shared helpers of the tests/test_lspview_*.py end-to-end tests: the real `fdd-lsp` over stdio."""

from __future__ import annotations

import base64
import os
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
from lsprotocol import types
from pytest_lsp import ClientServerConfig

SERVER = [os.path.join(os.path.dirname(sys.executable), "fdd-lsp")]
CONFIG = ClientServerConfig(server_command=SERVER)
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
_DATA = re.compile(r"!\[([^\]]*)\]\(data:image/png;base64,([A-Za-z0-9+/=]+)\)")


def plain(x):
    """pygls's client hands custom results over as namedtuples: back to dicts and lists."""
    if hasattr(x, "_asdict"):
        return {k: plain(v) for k, v in x._asdict().items()}
    if isinstance(x, list | tuple):
        return [plain(v) for v in x]
    return x


def open_doc(client, path: Path, text: str | None = None, version: int = 1) -> str:
    uri = path.resolve().as_uri()
    client.text_document_did_open(types.DidOpenTextDocumentParams(
        types.TextDocumentItem(uri, "fdd", version, path.read_text() if text is None else text)))
    return uri


def change(client, uri: str, text: str, version: int) -> None:
    whole = types.TextDocumentContentChangeWholeDocument(text)
    client.text_document_did_change(types.DidChangeTextDocumentParams(
        types.VersionedTextDocumentIdentifier(version, uri), [whole]))


async def hover(client, uri: str, line: int, character: int) -> str | None:
    h = await client.text_document_hover_async(types.HoverParams(
        types.TextDocumentIdentifier(uri), types.Position(line, character)))
    return None if h is None else h.contents.value


async def hover_until_images(client, uri: str, line: int, character: int, count: int, tries: int = 40) -> str:
    """Hover until `count` pictures are in the answer (a cold hover may answer with text first)."""
    for _ in range(tries):
        md = await hover(client, uri, line, character)
        assert md is not None
        if len(images(md)) >= count:
            return md
    raise AssertionError(f"no {count} pictures after {tries} hovers:\n{md[:2000]}")


def images(markdown: str) -> list[tuple[str, bytes]]:
    return [(alt, base64.b64decode(b)) for alt, b in _DATA.findall(markdown)]


def decode_png(data: bytes) -> np.ndarray:
    """Decode with OpenImageIO (from a temporary file: its Python bindings read files only)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    with tempfile.NamedTemporaryFile(suffix=".png") as f:
        f.write(data)
        f.flush()
        inp = oiio.ImageInput.open(f.name)
        assert inp is not None, oiio.geterror()
        try:
            return inp.read_image("uint8")
        finally:
            inp.close()


async def request(client, method: str, params: dict):
    return plain(await client.protocol.send_request_async(method, params))
