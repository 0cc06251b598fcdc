"""`fddc check`, `fddc compile`, `fddc fmt`: the language front end on the command line.

Human output follows compilers (`file:line:col: error E201: message`, 1-based line and column in
code points, then the source line and carets); `--json` gives the DESIGN.md shape with 0-based
positions. Exit 0 without errors (warnings allowed), 1 with errors, 2 for usage or I/O errors.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from collections.abc import Iterable
from typing import TextIO

from fdd_lang import compile_file
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.parser import gc_paused
from fdd_lang.sources import SourceError, read_source


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("check", help="parse and check scene files")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--json", action="store_true", help="print diagnostics as JSON")
    add_allow_root(p)
    p.set_defaults(func=run_check)

    p = sub.add_parser("compile", help="print or write the typed IR of a scene as JSON")
    p.add_argument("file", metavar="FILE")
    p.add_argument("-o", "--output", metavar="OUT.json", help="write the IR here (atomically)")
    add_allow_root(p)
    p.set_defaults(func=run_compile)

    p = sub.add_parser("fmt", help="rewrite scene files in the canonical layout")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file would change")
    p.set_defaults(func=run_fmt)


#: What argparse should take as a value, not an option: anything starting with "-" and a digit or a
#: point, so `--time -5`, `--frames -2:2:5` and `--size -5x5` reach our own checks without `=`.
_NEGATIVE = re.compile(r"^-[\d.]")


def add_allow_root(p: argparse.ArgumentParser) -> None:
    """`--allow-root DIR`: a folder outside the scene's own that includes and pictures may use. Also
    lets negative values follow an option (no command has an option that looks like a number)."""
    p._negative_number_matcher = _NEGATIVE  # argparse's own hook (3.11+): values such as -2:2:5
    p.add_argument("--allow-root", action="append", default=[], metavar="DIR", dest="allow_roots",
                   help="also let includes and pictures come from DIR (repeatable; by default only "
                        "the scene file's folder and below)")


def allowed_roots(args: argparse.Namespace) -> tuple[str, ...]:
    """The --allow-root folders, each an existing directory (else a usage error, exit 2)."""
    from fdd_engine.cli import UsageError

    roots = tuple(getattr(args, "allow_roots", ()) or ())
    for r in roots:
        if not os.path.isdir(r):
            raise UsageError(f"--allow-root {r}: not a folder")
    return roots


# --------------------------------------------------------------------------- output


class _Sources:
    """Source lines for the excerpts under each diagnostic, read once per file."""

    def __init__(self) -> None:
        self._lines: dict[str, list[str] | None] = {}

    def line(self, file: str, n: int) -> str | None:
        if file not in self._lines:
            try:
                text = read_source(file)
                self._lines[file] = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
            except OSError:
                self._lines[file] = None
        lines = self._lines[file]
        if lines is None or not 0 <= n < len(lines):
            return None
        return lines[n]


def format_diagnostic(d: Diagnostic, source_line: str | None) -> str:
    s = d.span
    head = f"{s.file}:{s.start.line + 1}:{s.start.character + 1}: {d.severity.value} {d.code}: {d.message}"
    if source_line is None:
        return head
    line = source_line.rstrip("\n")
    if len(line) > 300:
        return head
    start = min(s.start.character, len(line))
    end = s.end.character if s.end.line == s.start.line else len(line)
    end = max(start + 1, min(end, max(len(line), start + 1)))
    pad = "".join(ch if ch == "\t" else " " for ch in line[:start])
    printable = "".join(ch if ch.isprintable() or ch == "\t" else "?" for ch in line)
    return f"{head}\n    {printable}\n    {pad}{'^' * (end - start)}"


#: Most diagnostics printed per file in the human format; the rest are counted in one line (10,000
#: nested braces once printed 10,000 of them). `--json` gives them all.
MAX_SHOWN = 100


def print_human(diags: Iterable[Diagnostic], out: TextIO) -> None:
    src = _Sources()
    shown: dict[str, int] = {}
    hidden: dict[str, int] = {}
    for d in diags:
        f = d.span.file
        if shown.get(f, 0) >= MAX_SHOWN:
            hidden[f] = hidden.get(f, 0) + 1
            continue
        shown[f] = shown.get(f, 0) + 1
        print(format_diagnostic(d, src.line(f, d.span.start.line)), file=out)
    for f, n in hidden.items():
        print(f"{f}: ... and {n} more diagnostic{'s' if n != 1 else ''} not shown "
              f"(the first {MAX_SHOWN} are above; --json lists all)", file=out)


def _summary(diags: list[Diagnostic]) -> str:
    e = sum(1 for d in diags if d.severity is Severity.ERROR)
    w = sum(1 for d in diags if d.severity is Severity.WARNING)
    return f"{e} error{'s' if e != 1 else ''}, {w} warning{'s' if w != 1 else ''}"


def _io_error(path: str, exc: OSError) -> str:
    if isinstance(exc, SourceError):  # its own path, and line:column for an undecodable byte
        return f"fddc: cannot read {exc}"
    reason = exc.strerror or str(exc)
    return f"fddc: cannot read {path}: {reason}"


# --------------------------------------------------------------------------- commands


def _quiet_pipe() -> None:
    """The reader went away (`fddc compile x | head`): stop writing, without a traceback."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass


def run_check(args: argparse.Namespace) -> int:
    # Compiling makes acyclic trees only: with the collector on, its first pass after the compile
    # would walk the whole scene (about 0.3 s for 10,000 objects) and find nothing to free.
    with gc_paused():
        return _check(args)


#: The last scene `fddc check` compiled, kept until the next check or the process's end: `fddc` leaves
#: through os._exit (cli.run), so its last scene is never freed object by object (~40 ms of a 1 s
#: check at 10,000 objects). One scene at most: each file's replaces the one before.
_LAST: list[object] = []


def _check(args: argparse.Namespace) -> int:
    all_diags: list[Diagnostic] = []
    io_failed = False
    roots = allowed_roots(args)
    _LAST.clear()
    for path in args.files:
        try:
            result = compile_file(path, allow_roots=roots)
        except OSError as exc:
            print(_io_error(path, exc), file=sys.stderr)
            io_failed = True
            continue
        all_diags.extend(result.diagnostics)
        _LAST[:] = [result.scene]
    try:
        if args.json:
            json.dump({"diagnostics": [d.to_json() for d in all_diags]}, sys.stdout, indent=2)
            sys.stdout.write("\n")
        else:
            print_human(all_diags, sys.stdout)
            if all_diags:
                print(_summary(all_diags), file=sys.stdout)
        sys.stdout.flush()
    except BrokenPipeError:
        _quiet_pipe()
    if io_failed:
        return 2
    return 1 if any(d.severity is Severity.ERROR for d in all_diags) else 0


def run_compile(args: argparse.Namespace) -> int:
    if args.output and os.path.exists(args.output) and os.path.samefile(args.output, args.file):
        print(f"fddc: -o {args.output} is the scene file itself; write the IR elsewhere", file=sys.stderr)
        return 2
    if args.output and os.path.isdir(args.output):
        print(f"fddc: -o {args.output} is a folder; give a file name such as scene.json", file=sys.stderr)
        return 2
    try:
        result = compile_file(args.file, allow_roots=allowed_roots(args))
    except OSError as exc:
        print(_io_error(args.file, exc), file=sys.stderr)
        return 2
    print_human(result.diagnostics, sys.stderr)
    if not result.ok or result.scene is None:
        print(_summary(list(result.diagnostics)), file=sys.stderr)
        return 1
    text = result.scene.dumps() + "\n"
    if args.output:
        from fdd_engine.atomic import write_text  # tempfile and shutil: not for every `fddc check`

        try:
            os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
            write_text(args.output, text)
        except OSError as exc:
            print(f"fddc: cannot write {args.output}: {exc.strerror or exc}", file=sys.stderr)
            return 2
    else:
        try:
            sys.stdout.write(text)
            sys.stdout.flush()
        except BrokenPipeError:
            _quiet_pipe()
    return 0


def run_fmt(args: argparse.Namespace) -> int:
    from fdd_engine.atomic import rewrite_text
    from fdd_lang.fmt import format_text

    status = 0
    io_failed = False
    for path in args.files:  # every file, even after a bad one (the exit status reports the worst)
        try:
            text = read_source(path)
        except OSError as exc:
            print(_io_error(path, exc), file=sys.stderr)
            io_failed = True
            continue
        formatted, diags = format_text(text, path)
        if formatted is None:
            print_human(diags, sys.stderr)
            print(f"fddc: {path}: not formatted (fix the syntax errors first)", file=sys.stderr)
            status = 1
            continue
        if formatted == text:
            continue
        if args.check:
            print(f"would reformat {path}")
            status = 1
            continue
        try:
            rewrite_text(path, formatted)
        except OSError as exc:
            print(f"fddc: cannot write {path}: {exc.strerror or exc}", file=sys.stderr)
            io_failed = True
    return 2 if io_failed else status
