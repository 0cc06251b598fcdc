"""`fddc`: the command-line front end. Each subcommand lives in its own module with `register()`.

Exit codes (DESIGN.md): 0 success, 1 errors in the input (or a failed cross-check), 2 usage or I/O
error. No input makes `fddc` print a traceback; set FDD_DEBUG=1 to see one for an internal error.

Start-up: only the module of the subcommand being run is imported (`fddc check` never loads the render kernel,
Mitsuba, Dask or OpenImageIO); the other subcommands appear in `fddc --help` through the one-line
help of `_COMMANDS`, which tests/test_cli_startup.py keeps equal to what the modules register.
"""

from __future__ import annotations

import argparse
import atexit
import importlib
import os
import sys
import threading
from typing import NoReturn

# numpy's OpenBLAS starts a thread per core when numpy is imported, and those threads spin: ~0.1 of
# the ~0.35 CPU-s of `fddc`'s start-up on a 2-core machine. fddc's matrices are 4x4 (and stacks of
# them, which numpy loops over itself), so one BLAS thread loses nothing; a user's setting stands.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Subcommand -> (its module in fdd_engine.cli, its one-line help). A module that registers several
# subcommands (check: check, compile, fmt) lists them consecutively, in the order it registers them.
_COMMANDS: dict[str, tuple[str, str]] = {
    "check": ("check", "parse and check scene files"),
    "compile": ("check", "print or write the typed IR of a scene as JSON"),
    "fmt": ("check", "rewrite scene files in the canonical layout"),
    "eval": ("eval", "world transform of every object at a time or over frames"),
    "render": ("render", "render one image of a scene"),
    "film": ("film", "pack, unpack and inspect .fddfilm films"),
    "mitsuba": ("mitsuba", "export a frame or a film as Mitsuba 3 scenes"),
    "crosscheck": ("crosscheck", "compare the in-engine render of a frame with Mitsuba 3"),
}


class UsageError(Exception):
    """Bad command-line use or unreadable input: exit 2 with the message."""


def _chosen(argv: list[str]) -> str | None:
    """The subcommand argparse will pick: the first argument that is not an option (the top level
    has no option taking a value)."""
    for a in argv:
        if not a.startswith("-"):
            return a
    return None


def build_parser(argv: list[str] | None = None, *, full: bool = False) -> argparse.ArgumentParser:
    """The `fddc` parser. The module of the subcommand named in `argv` registers its real parsers; the
    others get a one-line stand-in (a name and a help line) unless `full` registers every module."""
    chosen = _COMMANDS.get(_chosen(sys.argv[1:] if argv is None else argv) or "", ("", ""))[0]
    parser = argparse.ArgumentParser(prog="fddc", description="Four Dimensional Dreams scene compiler")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    registered: set[str] = set()
    for name, (module, help_line) in _COMMANDS.items():
        if full or module == chosen:
            if module not in registered:
                importlib.import_module(f"fdd_engine.cli.{module}").register(sub)
                registered.add(module)
        else:
            p = sub.add_parser(name, help=help_line, add_help=False)
            p.add_argument("rest", nargs=argparse.REMAINDER)
            p.set_defaults(func=None)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    if args.func is None:  # argparse chose a stand-in after all: parse again with every module
        args = build_parser(argv, full=True).parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UsageError as exc:
        print(f"fddc: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `fddc ... | head`: the reader left; not an error of ours
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keep interpreter shutdown from flushing again
        except OSError:
            pass
        return 0
    except KeyboardInterrupt:
        print("fddc: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the promise is: never a traceback for the user
        if os.environ.get("FDD_DEBUG"):
            raise
        print(f"fddc: internal error: {type(exc).__name__}: {exc} (set FDD_DEBUG=1 for details)",
              file=sys.stderr)
        return 2


def run() -> NoReturn:
    """The `fddc` program (console script and `python -m fdd_engine.cli`): main(), then out without
    the interpreter's teardown, which frees every object one by one (a 10,000-object scene's IR and
    caches, numpy, OpenImageIO: 30-50 ms, 5 % of a 640x480 render). What teardown is for is done
    first: the output streams flushed and the atexit handlers run (temporary folders, pools,
    logging). Where another non-daemon thread still runs, or a stream cannot be flushed, the exit
    is the ordinary one."""
    code = main()
    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon]
    if others or not _flushed():
        sys.exit(code)
    atexit._run_exitfuncs()
    if not _flushed():  # what the handlers printed
        sys.exit(code)
    os._exit(code)


def _flushed() -> bool:
    """stdout and stderr flushed (False: one of them could not be)."""
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
    except (OSError, ValueError):
        return False
    return True


if __name__ == "__main__":
    run()
