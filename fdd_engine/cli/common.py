"""What every `fddc` command that reads a scene shares: loading it, and the --size/--frames options.

One place for these so that `fddc render`, `eval`, `mitsuba` and films agree on what FILE may be, how
its errors look (the compiler format of `fddc check`) and which option values are refused (exit 2).
"""

from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path

from fdd_engine.cli import UsageError
from fdd_engine.cli.check import print_human
from fdd_lang import compile_file, ir

__all__ = ["MAX_SIDE", "finite_number", "load_scene", "parse_frames", "parse_size"]

#: Largest image side `--size` accepts.
MAX_SIDE = 16384

_SIZE = re.compile(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$")


def load_scene(path: str | os.PathLike[str]) -> ir.Scene | None:
    """The checked scene in `path`: FDD source, or the IR JSON of `fddc compile` (a `.json` file).

    Diagnostics (warnings too, as `fddc check` shows them) go to stderr; None when there are errors or
    the IR is invalid (the caller exits 1). A missing or unreadable file raises UsageError (exit 2)."""
    p = Path(path)
    if not p.is_file():
        raise UsageError(f"{p}: no such file")
    if p.suffix.lower() == ".json":
        try:
            return ir.Scene.loads(p.read_text(encoding="utf-8"))
        except OSError as exc:
            raise UsageError(f"{p}: cannot read: {exc.strerror or exc}") from None
        except (ValueError, KeyError, TypeError) as exc:  # JSONDecodeError and UnicodeDecodeError too
            print(f"{p}: not a valid compiled scene: {exc}", file=sys.stderr)
            return None
    try:
        result = compile_file(p)
    except OSError as exc:  # a decoding failure arrives as OSError with its own message
        raise UsageError(f"{p}: cannot read: {exc.strerror}" if exc.strerror else str(exc)) from None
    print_human(result.diagnostics, sys.stderr)
    return result.scene if result.ok else None


def parse_size(text: str) -> tuple[int, int]:
    """'WxH' -> (width, height), each in 1..MAX_SIDE."""
    m = _SIZE.match(text)
    if not m:
        raise UsageError(f"--size: expected WxH such as 640x480, got '{text}'")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise UsageError(f"--size: width and height must be in 1..{MAX_SIDE}, got {w}x{h}")
    return w, h


def finite_number(text: str, what: str) -> float:
    """`text` as a finite float; `what` (the option) names it in the error."""
    try:
        v = float(text)
    except ValueError:
        raise UsageError(f"{what} must be a number, got {text!r}") from None
    if not math.isfinite(v):
        raise UsageError(f"{what} must be a finite number, got {text!r}")
    return v


def parse_frames(text: str) -> tuple[float, float, int]:
    """'A:B:N' -> (A, B, N): N >= 1 frames from time A to B >= A (sampled as docs/engine.md says)."""
    parts = text.split(":")
    if len(parts) != 3:
        raise UsageError(f"--frames wants START:END:COUNT (for example 0:10:25), got {text!r}")
    a = finite_number(parts[0], "--frames START")
    b = finite_number(parts[1], "--frames END")
    try:
        n = int(parts[2])
    except ValueError:
        raise UsageError(f"--frames COUNT must be a whole number, got {parts[2]!r}") from None
    if n < 1:
        raise UsageError(f"--frames COUNT must be at least 1, got {n}")
    if b < a:
        raise UsageError(f"--frames END ({parts[1]}) is before START ({parts[0]})")
    return a, b, n
