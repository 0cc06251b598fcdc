"""The server object and its entry point; every feature registers itself from `features/`."""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from pygls.lsp.server import LanguageServer

from fdd_lsp.analysis import DocumentStore
from fdd_lsp.features import FEATURES

__version__ = "0.1.0"


class FddServer(LanguageServer):
    """pygls's server plus the per-document analyses the features share."""

    def __init__(self) -> None:
        super().__init__("fdd-lsp", __version__)
        self.documents = DocumentStore()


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
