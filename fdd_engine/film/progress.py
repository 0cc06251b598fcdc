"""A one-line progress bar with rate and ETA for long film renders.

It draws only when its stream is a terminal: in logs, pipes and CI the render stays silent, so
captured output holds nothing but real messages.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["Progress", "format_duration"]


def format_duration(seconds: float) -> str:
    """H:MM:SS (or M:SS under an hour)."""
    s = max(0, int(round(seconds)))
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


class Progress:
    """Counts finished frames out of `total`; `enabled` None means "only on a TTY"."""

    def __init__(self, total: int, *, label: str = "frames", stream: TextIO | None = None,
                 enabled: bool | None = None, width: int = 30, skipped: int = 0,
                 clock: Callable[[], float] = time.monotonic, min_interval: float = 0.1) -> None:
        self.total = total
        self.done = 0
        self.label = label
        self.skipped = skipped
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.width = width
        self._clock = clock
        self._start = clock()
        self._last_draw = -float("inf")
        self._min_interval = min_interval

    def line(self) -> str:
        """The bar as text: `[#####.....] 12/100 frames  3.2/s  ETA 0:27`."""
        frac = self.done / self.total if self.total else 1.0
        filled = int(round(frac * self.width))
        bar = "#" * filled + "." * (self.width - filled)
        elapsed = self._clock() - self._start
        parts = [f"[{bar}] {self.done}/{self.total} {self.label}"]
        if self.skipped:
            parts.append(f"({self.skipped} kept)")
        if self.done and elapsed > 0:
            rate = self.done / elapsed
            parts.append(f"{rate:.1f}/s")
            remaining = (self.total - self.done) / rate
            parts.append(f"ETA {format_duration(remaining)}" if self.done < self.total
                         else f"in {format_duration(elapsed)}")
        else:
            parts.append("ETA --:--")
        return "  ".join(parts)

    def update(self, n: int = 1) -> None:
        self.done = min(self.total, self.done + n)
        now = self._clock()
        if self.enabled and (now - self._last_draw >= self._min_interval or self.done == self.total):
            self._last_draw = now
            self._draw()

    def _draw(self) -> None:
        self.stream.write("\r" + self.line() + "\x1b[K")
        self.stream.flush()

    def close(self) -> None:
        """End the line (the final state stays visible)."""
        if self.enabled:
            self._draw()
            self.stream.write("\n")
            self.stream.flush()

    def __enter__(self) -> Progress:
        if self.enabled:
            self._draw()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
