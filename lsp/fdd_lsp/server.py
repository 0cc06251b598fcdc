"""The server object and its entry point; every feature registers itself from `features/`."""

from __future__ import annotations

import argparse
import asyncio
import importlib
import logging
import sys
import threading
import traceback
from typing import BinaryIO

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.server import StdoutWriter, run_async

from fdd_lsp.analysis import Analysis, DocumentStore
from fdd_lsp.diagnostics import to_lsp
from fdd_lsp.features import FEATURES
from fdd_lsp.scheduler import Scheduler
from fdd_lsp.settings import Settings
from fdd_lsp.textdoc import FddProtocol
from fdd_lsp.transport import PipeReader

__version__ = "0.1.0"
log = logging.getLogger("fdd_lsp")


class FddServer(LanguageServer):
    """pygls's server plus the per-document analyses, the scheduler and the settings the features share."""

    def __init__(self) -> None:
        super().__init__(
            "fdd-lsp", __version__, text_document_sync_kind=types.TextDocumentSyncKind.Incremental,
            protocol_cls=FddProtocol,
        )
        self.documents = DocumentStore()
        self.scheduler = Scheduler(self)
        self.settings = Settings()
        #: the version whose diagnostics were published last, per document
        self.published: dict[str, int | None] = {}

    def publish(self, a: Analysis) -> None:
        """Push the diagnostics of analysis `a` (always the newest version of its document)."""
        diags = to_lsp(a, self.workspace.position_codec, self.documents.open_texts)
        self.published[a.uri] = a.version
        self.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=a.uri, version=a.version, diagnostics=diags)
        )

    def log_error(self, what: str, exc: BaseException) -> None:
        text = "".join(traceback.format_exception(exc))
        log.error("%s: %s", what, text)
        self.window_log_message(types.LogMessageParams(types.MessageType.Error, f"fdd-lsp: {what}: {text}"))

    def start_io(self, stdin: BinaryIO | None = None, stdout: BinaryIO | None = None) -> None:
        """pygls's stdio server, reading stdin in the event loop (fdd_lsp.transport)."""
        self._stop_event = threading.Event()
        self.protocol.set_writer(StdoutWriter(stdout or sys.stdout.buffer))
        try:
            asyncio.run(run_async(stop_event=self._stop_event, reader=PipeReader(stdin or sys.stdin.buffer),
                                  protocol=self.protocol, logger=log, error_handler=self.report_server_error))
        except BrokenPipeError:
            log.error("the connection to the client is lost: shutting down")
        except (KeyboardInterrupt, SystemExit):
            pass
        finally:
            self.shutdown()

    def report_server_error(self, error: Exception, source) -> None:
        """Every failure of a handler is logged to the client (window/logMessage); a request also
        gets its error response from pygls. The server keeps serving either way."""
        try:
            self.log_error(f"{source.__name__}", error)
        except Exception:  # noqa: BLE001 - the log channel itself is broken: stderr still works
            log.exception("could not log an error to the client")


def build_server() -> FddServer:
    """A server with every feature module of `FEATURES` registered (each has `register(server)`)."""
    server = FddServer()
    for name in FEATURES:
        importlib.import_module(f"fdd_lsp.features.{name}").register(server)
    return server


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="fdd-lsp", description="The FDD language server.")
    ap.add_argument("--stdio", action="store_true", help="talk over stdin/stdout (the default)")
    ap.add_argument("--log-level", default="WARNING", help="Python logging level for stderr")
    args = ap.parse_args(argv)
    logging.basicConfig(level=args.log_level.upper(), stream=sys.stderr)
    build_server().start_io()
    return 0
