"""Source positions shared by the parser, the IR and diagnostics.

Lines and columns are 0-based and counted in Unicode code points (the CLI's convention); the
language server converts columns to UTF-16 itself.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import MISSING, dataclass, fields, is_dataclass
from types import UnionType
from typing import Any, Literal, TypeVar, Union, get_args, get_origin, get_type_hints

from fdd_lang.native import cparse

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
    cls.__fast_init__ = True  # type: ignore[attr-defined]  # (fast_new may make it)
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

    def __eq__(self, other: object) -> bool:
        """By place, whichever class holds it (an AnchoredSpan equals the plain Span of its place)."""
        if not isinstance(other, Span):
            return NotImplemented
        return self.file == other.file and self.start == other.start and self.end == other.end

    def __hash__(self) -> int:
        return hash((self.file, self.start, self.end))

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


class Anchor:
    """The first line of one lowered statement, which the spans of its IR count their lines from.

    Lowering gives every statement one anchor; when an edit only moves a statement (lines inserted
    or deleted above it), the incremental compiler reuses the statement's objects as they are and
    sets its anchor's `line`: one assignment per moved statement instead of a new copy of every
    span in it. The objects of the previous version share the anchor, so they read the new lines
    from then on (the previous version is superseded; nothing compares the two).
    """

    __slots__ = ("line",)

    def __init__(self, line: int) -> None:
        self.line = line

    def __repr__(self) -> str:
        return f"Anchor({self.line})"


class AnchoredSpan(Span):
    """A span whose lines count from its statement's `Anchor`; `start` and `end` are resolved on
    each read, so a moved statement's spans move with its anchor. Equal to (and hashed like) the
    plain Span of the same place; pickles as that plain Span (a copy is the span itself). Never
    shifted by `shifted`: it moves with its anchor."""

    __slots__ = ("anchor", "r")  # r: (l0, c0, l1, c1), the syntax tree's own RSpan tuple, shared

    def __init__(self, file: str, anchor: Anchor, l0: int, c0: int, l1: int, c1: int) -> None:
        _set_file(self, file)
        _set_anchor(self, anchor)
        _set_r(self, (l0, c0, l1, c1))

    @property  # type: ignore[override]
    def start(self) -> Pos:
        r = self.r
        return Pos(self.anchor.line + r[0], r[1])

    @property  # type: ignore[override]
    def end(self) -> Pos:
        r = self.r
        return Pos(self.anchor.line + r[2], r[3])

    def plain(self) -> Span:
        """The same place as a plain (absolute) Span, which no later move changes."""
        return Span(self.file, self.start, self.end)

    def __reduce__(self) -> tuple:
        return (Span, (self.file, self.start, self.end))

    def __copy__(self) -> AnchoredSpan:
        return self

    def __deepcopy__(self, memo: dict) -> AnchoredSpan:
        return self

    def __repr__(self) -> str:
        return f"Span(file={self.file!r}, start={self.start!r}, end={self.end!r})"


_set_file = Span.__dict__["file"].__set__
_set_anchor = AnchoredSpan.__dict__["anchor"].__set__
_set_r = AnchoredSpan.__dict__["r"].__set__


def fast_new(cls: type[T]) -> Callable[..., T]:
    """A constructor of a `fast_init` class taking every field, positionally, and storing them
    straight into the slots (C, `cparse.Maker`: a tenth of the time of a call through `__init__`):
    for the few classes lowering makes for every state of a scene."""
    if not getattr(cls, "__fast_init__", False):
        raise TypeError(f"{cls.__name__}: fast_new is for fast_init classes (their __init__ only stores)")
    return cparse.Maker(cls, tuple(f.name for f in fields(cls) if f.init))


#: `AnchoredSpan(file, anchor, *r)` without the call through `__init__`: lowering makes about 14
#: spans an object, and this keeps the syntax tree's `r` tuple instead of four new slots.
anchored: Callable[[str, Anchor, tuple[int, int, int, int]], AnchoredSpan] = cparse.Maker(
    AnchoredSpan, ("file", "anchor", "r")
)


def shift_span(s: Span, lines: int) -> Span:
    """`s` moved down by `lines`; NO_SPAN (no place at all) stays where it is, and so does an
    AnchoredSpan (it moves with its anchor)."""
    if lines == 0 or s.__class__ is not Span or (not s.file and s == NO_SPAN):
        return s
    st, en = s.start, s.end
    return Span(s.file, Pos(st.line + lines, st.character), Pos(en.line + lines, en.character))



# --------------------------------------------------------------------------- moving a lowered value

_Shift = Callable[[Any, int], Any]
_SCALARS = (int, float, str, bool, type(None), complex, bytes)
_SHIFTS: dict[type, _Shift | None] = {t: None for t in _SCALARS}
_SHIFTS[AnchoredSpan] = None  # moves with its anchor


def shifted(value: Any, lines: int) -> Any:
    """`value` (an IR node, or a tuple of them) with every span in it moved down by `lines`.

    What the incremental compiler does to the objects of a statement that only moved (lines were
    inserted or deleted above it) instead of lowering it again. Parts that cannot hold a span
    (by their type hints) are shared, not copied. Works for any frozen dataclass (slotted or not)
    whose fields hold scalars, spans, dataclasses and tuples of those; anything else (a list, a
    dict, another object) raises TypeError rather than be left unmoved.
    """
    if lines == 0:
        return value
    f = _SHIFTS.get(value.__class__, MISSING)
    if f is MISSING:
        f = _shift_for(value.__class__)
    return value if f is None else f(value, lines)


def _shift_for(cls: type) -> _Shift | None:
    if cls is Span:
        f: _Shift | None = shift_span
    elif cls is tuple:
        f = _shift_tuple
    elif is_dataclass(cls):
        f = _dataclass_shift(cls)
    elif issubclass(cls, _SCALARS):  # an enum of strings (Severity), a literal's subclass
        f = None
    else:
        raise TypeError(f"cannot move a {cls.__name__} (not a span, dataclass, tuple or scalar)")
    _SHIFTS[cls] = f
    return f


def _shift_tuple(t: tuple, lines: int) -> tuple:
    if not t or t[0].__class__ in _SCALARS:  # IR tuples are homogeneous: numbers, points, names
        return t
    return tuple([shifted(x, lines) for x in t])


def _holds_span(tp: Any, seen: set[type]) -> bool:
    """Whether a value of type hint `tp` may contain a Span (True when the hint says too little)."""
    if tp is Span or tp is Any:
        return True
    if tp in _SCALARS or tp is type(None):
        return False
    origin = get_origin(tp)
    if origin is Literal:
        return False
    if origin is Union or origin is UnionType or origin is tuple:
        return any(_holds_span(a, seen) for a in get_args(tp) if a is not Ellipsis)
    if isinstance(tp, type):
        if issubclass(tp, _SCALARS):
            return False
        if is_dataclass(tp):
            if tp in seen:
                return True
            seen.add(tp)
            hints = get_type_hints(tp)
            return any(_holds_span(hints[f.name], seen) for f in fields(tp))
    return True


def _dataclass_shift(cls: type) -> _Shift | None:
    """A shift function written for `cls`: its span fields moved, the rest copied (None: no spans).

    A Span field is moved inline; any other field whose hint may hold a span goes through `shifted`.
    """
    hints = get_type_hints(cls)
    flds = [f.name for f in fields(cls)]
    moving = [n for n in flds if _holds_span(hints[n], {cls})]
    if not moving:
        return None
    slotted = "__slots__" in cls.__dict__
    env: dict[str, Any] = {"new": object.__new__, "cls": cls, "shifted": shifted, "Span": Span, "Pos": Pos,
                           "NO_SPAN": NO_SPAN}
    body = ["def shift(o, n):", "    c = new(cls)"]
    if not slotted:
        body.append("    d = c.__dict__")
    for name in flds:
        hint = hints[name]
        if name not in moving:
            value = f"o.{name}"
        elif hint is Span:
            body += [f"    v = o.{name}",
                     "    if v.__class__ is Span and (v.file or v != NO_SPAN):",
                     "        a = v.start; b = v.end",
                     "        v = Span(v.file, Pos(a.line + n, a.character), Pos(b.line + n, b.character))"]
            value = "v"
        else:
            value = f"shifted(o.{name}, n)"
        if slotted:
            env[f"_s_{name}"] = cls.__dict__[name].__set__
            body.append(f"    _s_{name}(c, {value})")
        else:
            body.append(f"    d[{name!r}] = {value}")
    body.append("    return c")
    exec("\n".join(body) + "\n", env)  # noqa: S102
    return env["shift"]
