"""The server reads stdin in its event loop (fdd_lsp.transport): whole messages from a pipe as
they come, the end of the input as pygls's reader reports it, and a regular file or a terminal as
pygls reads it (a terminal is stdout's open file too: it must stay blocking)."""

from __future__ import annotations

import asyncio
import os
import tempfile

from fdd_lsp.transport import PipeReader

MESSAGE = b'Content-Length: 17\r\n\r\n{"jsonrpc":"2.0"}'


async def _read_all(reader: PipeReader) -> list[bytes]:
    """What pygls's message loop asks of a reader: header lines up to a blank one, then the body."""
    out = []
    while True:
        header = await reader.readline()
        if not header:
            return out
        out.append(header)
        if header == b"\r\n":
            out.append(await reader.readexactly(17))


def test_messages_from_a_pipe_arrive_whole_and_the_end_reads_empty() -> None:
    r, w = os.pipe()

    async def go() -> list[bytes]:
        with os.fdopen(r, "rb", buffering=0) as stdin:
            reader = PipeReader(stdin)
            loop = asyncio.get_running_loop()
            # written in pieces that split the header and the body, the second message later
            loop.call_later(0.01, os.write, w, MESSAGE[:9])
            loop.call_later(0.02, os.write, w, MESSAGE[9:30])
            loop.call_later(0.03, os.write, w, MESSAGE[30:] + MESSAGE)
            loop.call_later(0.05, os.close, w)
            got = await _read_all(reader)
            assert isinstance(reader._stream, asyncio.StreamReader)  # the loop's pipe transport
            return got

    got = asyncio.run(go())
    assert got == [b"Content-Length: 17\r\n", b"\r\n", b'{"jsonrpc":"2.0"}'] * 2


def test_input_that_ends_inside_a_body_gives_what_came() -> None:
    r, w = os.pipe()
    os.write(w, MESSAGE[:30])
    os.close(w)

    async def go() -> bytes:
        with os.fdopen(r, "rb", buffering=0) as stdin:
            reader = PipeReader(stdin)
            assert await reader.readline() == b"Content-Length: 17\r\n"
            assert await reader.readline() == b"\r\n"
            return await reader.readexactly(17)

    assert asyncio.run(go()) == MESSAGE[22:30]


def test_a_regular_file_is_read_as_pygls_reads_it() -> None:
    with tempfile.TemporaryFile() as f:
        f.write(MESSAGE * 2)
        f.seek(0)

        async def go() -> list[bytes]:
            reader = PipeReader(f)
            got = await _read_all(reader)
            assert not isinstance(reader._stream, asyncio.StreamReader)
            return got

        assert asyncio.run(go()) == [b"Content-Length: 17\r\n", b"\r\n", b'{"jsonrpc":"2.0"}'] * 2


def test_a_terminal_stays_blocking_and_is_read_as_pygls_reads_it() -> None:
    controller, terminal = os.openpty()
    try:
        os.write(controller, MESSAGE.replace(b"\r\n", b"\n") + b"\n")

        async def go() -> bytes:
            with os.fdopen(os.dup(terminal), "rb", buffering=0) as stdin:
                reader = PipeReader(stdin)
                line = await reader.readline()
                assert not isinstance(reader._stream, asyncio.StreamReader)
                assert os.get_blocking(terminal)  # stdout, were it this terminal, still blocks
                return line

        assert asyncio.run(go()).startswith(b"Content-Length: 17")
    finally:
        os.close(controller)
        os.close(terminal)
