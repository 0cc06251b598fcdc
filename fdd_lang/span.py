"""Source positions shared by the parser, the IR and diagnostics.

Lines and columns are 0-based and counted in Unicode code points (the CLI's convention); the
language server converts columns to UTF-16 itself.
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, fields
from typing import TypeVar

T = TypeVar("T", bound=type)


def fast_init(cls: T) -> T:
    """Give a frozen slotted dataclass an `__init__` that stores its fields through the slots.

    The generated one calls `object.__setattr__` once per field, which makes the spans of a large
    scene (eight or more per classic line) the largest cost of lowering it; storing through each
    slot's descriptor takes about half the time. Same signature, same defaults. (Only for slotted
    classes: writing into an instance's `__dict__` would make every later attribute read slower.)
    """
    flds = [f for f in fields(cls) if f.init]
    env: dict = {}
    args = []
    for f in flds:
        if f.default_factory is not MISSING:  # pragma: no cover - none in the IR
            raise TypeError(f"{cls.__name__}.{f.name}: default factories are not supported")
        if f.default is MISSING:
            args.append(f.name)
        else:
            env[f"_d_{f.name}"] = f.default
            args.append(f"{f.name}=_d_{f.name}")
    if "__slots__" not in cls.__dict__:
        raise TypeError(f"{cls.__name__}: fast_init is for slotted dataclasses")
    for f in flds:
        env[f"_s_{f.name}"] = cls.__dict__[f.name].__set__
    body = "".join(f"    _s_{f.name}(self, {f.name})\n" for f in flds)
    exec(f"def __init__(self, {', '.join(args)}):\n{body or '    pass'}\n", env)  # noqa: S102
    init = env["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    cls.__init__ = init  # type: ignore[misc]
    return cls


@fast_init
@dataclass(frozen=True, slots=True, order=True)
class Pos:
    line: int
    character: int


@fast_init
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
