"""The syntax tree of one statement: what the parser (Lark or the classic fast path) hands to lowering.

Positions are `RSpan` tuples (line relative to the statement's first line, code-point columns of
the real line), so a cached statement can be reused wherever it moves in the file: lowering adds
the statement's line offset. The nodes are named tuples: cheap to build, compare and cache; the
IR, not this tree, is the public model.
"""

from __future__ import annotations

from typing import NamedTuple, Union

RSpan = tuple[int, int, int, int]  # (line, col, end_line, end_col), line relative to the statement


def join(a: RSpan, b: RSpan) -> RSpan:
    return (a[0], a[1], b[2], b[3])


# --------------------------------------------------------------------------- expressions


class Num(NamedTuple):
    value: float
    span: RSpan


class Var(NamedTuple):
    name: str
    span: RSpan


class Call(NamedTuple):
    name: str
    name_span: RSpan
    args: tuple[Expr, ...]
    span: RSpan


class Vector(NamedTuple):
    items: tuple[Expr, ...]
    span: RSpan


class BinOp(NamedTuple):
    op: str
    left: Expr
    right: Expr
    span: RSpan


class UnOp(NamedTuple):
    op: str
    operand: Expr
    span: RSpan


Expr = Union[Num, Var, Call, Vector, BinOp, UnOp]  # noqa: UP007 - a runtime alias of NamedTuples


# --------------------------------------------------------------------------- state items


class PosItem(NamedTuple):
    """`p (x, y, z)` / classic `p x y z`, or `p NAME` (a constant or an object, decided in lowering)."""

    value: Expr
    span: RSpan


class RefPosItem(NamedTuple):
    """Classic `p NAME`: always an object."""

    name: str
    name_span: RSpan
    span: RSpan


class LookItem(NamedTuple):
    name: str
    name_span: RSpan
    manner: str
    span: RSpan


class DisItem(NamedTuple):
    """A displacement: classic `d "FDDDis.NewWheel" 0 0 1 2`, `d wheel((0,0,1), 2)` or named, `d dance`."""

    generator: str
    gen_span: RSpan
    args: tuple[Expr, ...] | None  # None: a reference to a named displacement
    span: RSpan
    classic: bool = False


class InterpItem(NamedTuple):
    text: str
    span: RSpan


class VelocityItem(NamedTuple):
    which: str  # "va" | "vb"
    value: Expr
    span: RSpan


class SurfItem(NamedTuple):
    """`color`, `C0`, `diffuse EXPR`, `texture NAME`, `picture "file"` ...: key and (optional) value."""

    key: str
    key_span: RSpan
    value: Expr | str | None
    value_span: RSpan
    span: RSpan


Item = Union[PosItem, RefPosItem, LookItem, DisItem, InterpItem, VelocityItem]  # noqa: UP007


class ValueItem(NamedTuple):
    """The value of a parameter-track state (`at 2: 0.5`): the first item of its `State`."""

    value: Expr
    span: RSpan


class State(NamedTuple):
    """An AT or surface state; classic states carry their interpolation as an item."""

    ta: Expr
    tb: Expr | None
    items: tuple
    span: RSpan


class Block(NamedTuple):
    kind: str  # "track" | "surface" | "param"
    states: tuple[State, ...]
    span: RSpan
    param: str = ""  # a "param" block: the parameter it drives (`radius { ... }`)
    param_span: RSpan = (0, 0, 0, 0)


# --------------------------------------------------------------------------- statements


class Header(NamedTuple):
    title: str
    span: RSpan


class ClassicParam(NamedTuple):
    """A classic generator parameter: one number, or a parenthesised group of numbers."""

    values: tuple[Num, ...]
    group: bool
    span: RSpan


class ClassicNew(NamedTuple):
    generator: str
    gen_span: RSpan
    params: tuple[ClassicParam, ...]
    states: tuple[State, ...]
    span: RSpan


class Let(NamedTuple):
    name: str
    name_span: RSpan
    value: Expr
    span: RSpan


class Include(NamedTuple):
    path: str
    path_span: RSpan
    span: RSpan


class Setting(NamedTuple):
    key: str
    key_span: RSpan
    values: tuple  # Expr, or str for words/strings
    span: RSpan


class SceneBlock(NamedTuple):
    settings: tuple[Setting | Block, ...]  # a Block: a parameter track (`ambient { ... }`)
    span: RSpan


class Param(NamedTuple):
    key: str
    key_span: RSpan
    values: tuple[Expr, ...]
    span: RSpan


class ObjectDecl(NamedTuple):
    kind: str
    kind_span: RSpan
    name: str
    name_span: RSpan
    params: tuple[Param, ...]
    parent: tuple[str, RSpan] | None
    blocks: tuple[Block, ...]
    span: RSpan


class CurvePoint(NamedTuple):
    point: Expr
    tangent: Expr | None
    span: RSpan


class CurveDecl(NamedTuple):
    """`curve NAME hermite|bspline ...` and `chain NAME parabola ...`."""

    keyword: str  # "curve" | "chain"
    name: str
    name_span: RSpan
    shape: str
    shape_span: RSpan
    degree: Expr | None
    parent: tuple[str, RSpan] | None
    points: tuple[CurvePoint, ...]
    blocks: tuple[Block, ...]
    times: tuple[Expr, ...] | None
    times_span: RSpan | None
    span: RSpan


class DisDecl(NamedTuple):
    name: str
    name_span: RSpan
    terms: tuple[DisItem, ...]
    span: RSpan


class CutDecl(NamedTuple):
    time: Expr
    camera: str
    camera_span: RSpan
    span: RSpan


Statement = Union[  # noqa: UP007
    Header, ClassicNew, Let, Include, SceneBlock, ObjectDecl, CurveDecl, DisDecl, CutDecl
]
