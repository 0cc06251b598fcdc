"""The front end's C module (fdd_lang/native/_cparse.c), loaded once and checked against its source.

It is built at install (`make setup`, `pip install -e .`) and is a hard dependency: missing, or older
than its source (a pull without `make setup`), it stops the import with what to run, rather than
running a lexer or parser that no longer matches the code. Nothing is compiled at run time.
"""

from __future__ import annotations

import os
from types import ModuleType


def _load(source: str | None = None) -> ModuleType:
    """The built module, refused when `source` (its C file, by default the one beside it) is newer."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        from fdd_lang.native import _cparse
    except ImportError as exc:
        raise ImportError(
            f"fdd_lang.native._cparse (the front end's C module) is not built: run `make setup` "
            f"(or `pip install -e .`) in {os.path.dirname(os.path.dirname(here))} ({exc})"
        ) from exc
    source = source or os.path.join(here, "_cparse.c")
    try:
        stale = os.stat(source).st_mtime_ns > os.stat(_cparse.__file__).st_mtime_ns
    except OSError:
        stale = False  # an installed package ships the module without its source
    if stale:
        raise ImportError(
            f"{_cparse.__file__} is older than {source}: run `make setup` (or `pip install -e .`) "
            "to rebuild the front end's C module"
        )
    return _cparse


cparse = _load()
