"""`fddc`: the command-line front end. Each subcommand lives in its own module with `register()`.

Exit codes (DESIGN.md): 0 success, 1 errors in the input (or a failed cross-check), 2 usage or I/O
error. No input makes `fddc` print a traceback; set FDD_DEBUG=1 to see one for an internal error.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

# Subcommand modules; each defines register(subparsers) and sets `func` on its parser.
_COMMANDS = ("check", "eval", "render", "film", "mitsuba", "crosscheck")


class UsageError(Exception):
    """Bad command-line use or unreadable input: exit 2 with the message."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fddc", description="Four Dimensional Dreams scene compiler")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in _COMMANDS:
        try:
            module = importlib.import_module(f"fdd_engine.cli.{name}")
        except ModuleNotFoundError as exc:  # a command whose module is not built yet
            if exc.name != f"fdd_engine.cli.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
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


if __name__ == "__main__":
    sys.exit(main())
