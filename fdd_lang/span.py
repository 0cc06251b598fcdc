"""Source positions shared by the parser, the IR and diagnostics.

Lines and columns are 0-based and counted in Unicode code points (the CLI's convention); the
language server converts columns to UTF-16 itself.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True, order=True)
class Pos:
    line: int
    character: int


@dataclass(frozen=True, slots=True)
class Span:
    """A half-open range [start, end) in one file."""

    file: str
    start: Pos
    end: Pos

    @staticmethod
    def of(file: str, line: int, col: int, end_line: int, end_col: int) -> Span:
        return Span(file, Pos(line, col), Pos(end_line, end_col))

    def shifted(self, lines: int) -> Span:
        """The same range moved down by `lines` (used when a cached statement moves in the file)."""
        if lines == 0:
            return self
        return Span(self.file, Pos(self.start.line + lines, self.start.character),
                    Pos(self.end.line + lines, self.end.character))

    def to_json(self) -> dict:
        return {"file": self.file,
                "start": {"line": self.start.line, "character": self.start.character},
                "end": {"line": self.end.line, "character": self.end.character}}

    @staticmethod
    def from_json(d: dict) -> Span:
        return Span(d["file"], Pos(d["start"]["line"], d["start"]["character"]),
                    Pos(d["end"]["line"], d["end"]["character"]))


NO_SPAN = Span("", Pos(0, 0), Pos(0, 0))
