"""Reading the client's messages from stdin inside the event loop.

pygls's stdio reader hands every read to a thread: the header line, the blank line and the body,
three round trips through the thread pool per message, about 1.2 ms from the client's write to
the handler on the development machine (a third of what a keystroke costs at 2,000 lines).
`PipeReader` reads through asyncio's pipe transport instead, in the loop, where stdin is a pipe
(as every editor starts a server). Anything else it reads as pygls does: a regular file cannot be
watched so, and a terminal or a socket is often the same open file as stdout, which the transport
would make non-blocking too (a large response could then fail half-written).
"""

from __future__ import annotations

import asyncio
import os
import stat
from typing import BinaryIO

from pygls.server import StdinAsyncReader


class PipeReader:
    """pygls's `AsyncReader` (readline, readexactly; b"" at the end of the input) over a pipe."""

    LIMIT = 1 << 20  # the longest header line accepted (asyncio's default is 64 KiB)

    def __init__(self, stdin: BinaryIO) -> None:
        self.stdin = stdin
        self._stream: asyncio.StreamReader | StdinAsyncReader | None = None

    async def _open(self) -> asyncio.StreamReader | StdinAsyncReader:
        if self._stream is None:
            if not stat.S_ISFIFO(os.fstat(self.stdin.fileno()).st_mode):
                self._stream = StdinAsyncReader(self.stdin)
                return self._stream
            stream = asyncio.StreamReader(limit=self.LIMIT)
            loop = asyncio.get_running_loop()
            await loop.connect_read_pipe(lambda: asyncio.StreamReaderProtocol(stream), self.stdin)
            self._stream = stream
        return self._stream

    async def readline(self) -> bytes:
        stream = await self._open()
        try:
            return await stream.readline()
        except ValueError:  # a header line over LIMIT: not a language client; end the session
            return b""

    async def readexactly(self, n: int) -> bytes:
        stream = await self._open()
        try:
            return await stream.readexactly(n)
        except asyncio.IncompleteReadError as e:  # a pipe ended inside a body: short, as pygls reads it
            return e.partial
