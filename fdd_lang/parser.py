"""Parsing one statement with Lark LALR and error recovery.

The pipeline per file: lexer.scan_line per line (cached by line text; a line that is a whole
well-formed classic statement is read by fdd_lang.fastpath instead) -> statements.split -> per
statement: cache lookup by (start column, text) -> on a miss, Lark -> lowering (fdd_lang.lower)
-> semantic checks.

Lark runs in two ways over its one compiled table. First a plain pass (`_parse_plain`: Lark's LALR
table and tree-less callbacks in one loop, no recovery, no per-token calls into Lark); only a
statement that this pass rejects goes through Lark's interactive parser, token by token, with the
recovery below. Both build the same nodes: they run the same reductions and callbacks.

Lark itself is imported only to build the table (once, then it is read from the user's cache
folder) and for the recovery of a statement the plain pass rejects: a file without syntax errors is
parsed without loading Lark, which is a third of `fddc check`'s start-up.

Recovery inside a statement: when exactly one terminal could follow, a synthetic one is inserted
(if the real token is then accepted); otherwise the parser skips to a synchronising token (a
keyword, a brace, or `)` in classic states) and pops its stack until that token fits. At the end
of a statement it closes open braces. After the first syntax error of a statement, lowering
reports nothing from the damaged part on, so one mistake gives one diagnostic.
"""

from __future__ import annotations

import atexit
import gc
import importlib.util
import marshal
import os
import re
import sys
from array import array
from functools import partial
from typing import TYPE_CHECKING, Any, NamedTuple

from fdd_lang import kinds
from fdd_lang import syntax as S
from fdd_lang.expr import hint
from fdd_lang.keywords import CLASSIC_KEYWORDS, EXTENDED_KEYWORDS, STATEMENT_WORDS
from fdd_lang.lexer import (
    COMMENT,
    HEADER_PREFIX,
    WORD,
    LineScan,
    LineTok,
)
from fdd_lang.native import cparse as _cparse
from fdd_lang.syntax import RSpan

if TYPE_CHECKING:
    from lark import Lark

    from fdd_lang.statements import Stmt



# --------------------------------------------------------------------------- token classification

_CLASSIC_TYPES: dict[str, str] = {}
_EXTENDED_TYPES: dict[str, str] = {}
_PUNCT_TYPES = {
    "(": "LPAR",
    ")": "RPAR",
    "{": "LBRACE",
    "}": "RBRACE",
    ",": "COMMA",
    ":": "COLON",
    "=": "EQUAL",
    "+": "PLUS",
    "-": "MINUS",
    "*": "STAR",
    "/": "SLASH",
    "^": "CARET",
    "~": "TILDE",
}
_INTERP_RE = re.compile(r"C[0-9]+\Z")

_VALUE_TYPES = frozenset({"NAME", "NUMBER", "STRING", "DOTTED", "HEADER"})
_CLOSERS = ("RBRACE", "RPAR")
_CLASSIC_SYNC = frozenset({"RPAR", "LPAR", "T", "P", "L", "D", "VA", "VB"})
_EXTENDED_SYNC: set[str] = set()


def _refresh_types() -> None:
    """Word -> terminal maps from the reserved words (which follow the kind table)."""
    _CLASSIC_TYPES.clear()
    _CLASSIC_TYPES.update({w: w.upper() for w in CLASSIC_KEYWORDS | STATEMENT_WORDS})
    _EXTENDED_TYPES.clear()
    _EXTENDED_TYPES.update({w: w.upper() for w in EXTENDED_KEYWORDS | STATEMENT_WORDS})
    _EXTENDED_SYNC.clear()
    _EXTENDED_SYNC.update(_EXTENDED_TYPES.values())
    _EXTENDED_SYNC.update(("LBRACE", "RBRACE"))


_refresh_types()
kinds.on_change(_refresh_types)

_DISPLAY = {
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": "a string",
    "DOTTED": "a generator name",
    "HEADER": "a header",
    "INTERP": "C0 or C1",
    "$END": "end of statement",
}
_DISPLAY.update({v: f"'{k}'" for k, v in _PUNCT_TYPES.items()})
_DISPLAY["DOTDOT"] = "'..'"
_OPERATORS = frozenset({"PLUS", "MINUS", "STAR", "SLASH", "CARET"})
_OPTIONAL = _OPERATORS | {"DOTDOT"}  # never the token someone forgot
_MAX_POPS = 200  # recovery looks this far down the parser stack (bounds the work on pathological input)
_PUNCT_NAMES = frozenset(_PUNCT_TYPES.values()) | {"DOTDOT", "INTERP", "$END"}

Diag = tuple[str, str, RSpan]  # (code, message, relative span)


def describe(terminal: str) -> str:
    d = _DISPLAY.get(terminal)
    if d is not None:
        return d
    return f"'{'NEW' if terminal == 'NEW' else terminal.lower()}'"


def expected_text(accepts: set[str]) -> str:
    """A readable 'expected ...' list: closers first, then keywords, values, and operators folded."""
    names = sorted(
        accepts - _OPERATORS - {"$END"},
        key=lambda t: (t not in _CLOSERS, t in _VALUE_TYPES, t in _PUNCT_TYPES.values(), t),
    )
    parts = [describe(t) for t in names[:8]]
    if len(names) > 8:
        parts.append("...")
    if accepts & _OPERATORS:
        parts.append("an operator")
    if not parts:
        return "end of statement"
    if len(parts) == 1:
        return parts[0]
    return "one of " + ", ".join(parts)


def _tok_text(t: Token) -> str:
    if t.type == "STRING":
        return '"' + str(t) + '"'
    return str(t)


# --------------------------------------------------------------------------- grammar tokens


class Token(str):
    """A grammar token: its text, terminal name (`type`) and position relative to the statement.

    What Lark's parser reads of a token (`type`; the positions, and `start_pos`/`end_pos`, when it
    borrows them for the end of a statement), so that Lark's interactive parser takes it, while the
    plain pass makes and reads these without importing Lark."""

    __slots__ = ("type", "line", "column", "end_line", "end_column")
    start_pos = None  # offsets into a whole text, which a statement's tokens do not have
    end_pos = None

    def __new__(cls, type: str, value: str, line: int, column: int, end_line: int, end_column: int) -> Token:
        return _new_token(type, value, line, column, end_line, end_column)

    @property
    def value(self) -> str:
        return str(self)

    def __repr__(self) -> str:
        return f"Token({self.type!r}, {str(self)!r})"


_str_new = str.__new__


def _new_token(ttype: str, text: str, line: int, col: int, end_line: int, end_col: int) -> Token:
    """A Token without a call through `Token.__new__` (the hot path: every token of a file)."""
    t = _str_new(Token, text)
    t.type = ttype
    t.line = line
    t.column = col
    t.end_line = end_line
    t.end_column = end_col
    return t


_MISS = object()  # the plain pass's answer to a statement its table rejects
_cparse.configure(Token, HEADER_PREFIX, _MISS)


# --------------------------------------------------------------------------- results


class ParsedStatement(NamedTuple):
    node: S.Statement | None
    diags: tuple[Diag, ...]
    end_error: str | None  # what was expected when the statement ended too early (placed by the caller)
    damage: tuple[int, int] | None  # where the first syntax error's damage starts (relative line, col)


# --------------------------------------------------------------------------- token conversion


def convert(rel_tokens: list[tuple[int, LineTok]], classic: bool) -> tuple[list[Token], list[Diag], set[int]]:
    """Raw line tokens -> grammar tokens; lexical errors (E102, E104) reported here.

    Words become keywords of the statement's dialect, `C<digits>` INTERP, other words NAME; in a
    classic statement a sign touching the number after it is part of that number. The work is done
    in C (fdd_lang/native/_cparse.c: this runs for every token of a file); the recovery path and
    the plain pass read the same tokens."""
    return _cparse.convert(rel_tokens, classic, _CLASSIC_TYPES if classic else _EXTENDED_TYPES, _PUNCT_TYPES)


# --------------------------------------------------------------------------- tree building


def _sp(t: Any) -> RSpan:
    if isinstance(t, Token):
        return (t.line, t.column, t.end_line, t.end_column)
    return t.span


def _j(a: Any, b: Any) -> RSpan:
    if isinstance(a, Token):
        l0, c0 = a.line, a.column
    else:
        l0, c0 = a.span[:2]
    if isinstance(b, Token):
        return (l0, c0, b.end_line, b.end_column)
    sb = b.span
    return (l0, c0, sb[2], sb[3])


def _num(t: Token) -> S.Num:
    """The `num` node of a number token (classic callbacks, which take numbers bare)."""
    return _Build.num([t])


class _Parent(NamedTuple):
    name: str
    name_span: RSpan
    span: RSpan


class _Body(NamedTuple):
    blocks: tuple
    span: RSpan


class _Degree(NamedTuple):
    value: S.Expr
    span: RSpan


class _Times(NamedTuple):
    values: tuple
    span: RSpan


def _curve_decl(kind: str, c: list) -> S.CurveDecl:
    """`curve NAME SHAPE ...` and `chain NAME SHAPE ...`: the grammar gives `degree` only to curves and
    `times` only to chains, so one pass over the children serves both."""
    kw, name, shape = c[0], c[1], c[2]
    degree = parent = times = times_span = None
    points: list[S.CurvePoint] = []
    blocks: list[S.Block] = []
    for x in c[3:]:
        if isinstance(x, _Degree):
            degree = x.value
        elif isinstance(x, _Parent):
            parent = (x.name, x.name_span)
        elif isinstance(x, S.CurvePoint):
            points.append(x)
        elif isinstance(x, S.Block):
            blocks.append(x)
        elif isinstance(x, _Times):
            times, times_span = x.values, x.span
    return S.CurveDecl(kind, str(name), _sp(name), str(shape), _sp(shape), degree, parent, tuple(points),
                       tuple(blocks), times, times_span, _j(kw, c[-1]))



class _Build:
    """Callbacks run by the LALR parser on each reduction: they build syntax nodes directly.

    Lark calls a transformer's method by rule name; a rule without one gets Lark's `Tree` (no FDD
    rule does once pass-through `?rules` are folded)."""

    start = _cparse.Builder("first", tuple, "start")  # the statement

    # classic
    def header(self, c):
        t = c[0]
        return S.Header(str(t)[len(HEADER_PREFIX) :], _sp(t))

    def generator(self, c):
        return c[0]

    def new_stmt(self, c):
        gen = c[1]
        params = []
        k = 2
        while not (isinstance(c[k], Token) and c[k].type == "T"):
            params.append(c[k])
            k += 1
        t = c[k]
        states = tuple(c[k + 1 :])
        return S.ClassicNew(str(gen), _sp(gen), tuple(params), states, _j(c[0], c[-1] if states else t))

    def cparam_num(self, c):
        n = _num(c[0])
        return S.ClassicParam((n,), False, n.span)

    def cparam_group(self, c):
        return S.ClassicParam(tuple(_num(t) for t in c[1:-1]), True, _j(c[0], c[-1]))

    def cstate(self, c):
        it = c[3]
        items = (S.InterpItem(str(it), _sp(it)),) + tuple(c[4:-1])
        return S.State(_num(c[1]), _num(c[2]), items, _j(c[0], c[-1]))

    def c_point(self, c):
        nums = tuple(_num(t) for t in c[1:4])
        return S.PosItem(S.Vector(nums, _j(c[1], c[3])), _j(c[0], c[3]))

    def pos_ref(self, c):
        return S.RefPosItem(str(c[1]), _sp(c[1]), _j(c[0], c[1]))

    def look(self, c):
        manner = str(c[2]) if len(c) > 2 else "target"
        return S.LookItem(str(c[1]), _sp(c[1]), manner, _j(c[0], c[-1]))

    def manner(self, c):
        return c[0]

    def c_dis(self, c):
        gen = c[1]
        args = tuple(_num(t) for t in c[2:])
        return S.DisItem(str(gen), _sp(gen), args, _j(c[0], c[-1]), True)

    def velocity(self, c):
        v = c[1]
        if isinstance(v, Token):
            v = _num(v)
        return S.VelocityItem(str(c[0]), v, _j(c[0], v))

    # extended statements
    def let_stmt(self, c):
        return S.Let(str(c[1]), _sp(c[1]), c[3], _j(c[0], c[3]))

    def include_stmt(self, c):
        return S.Include(str(c[1]), _sp(c[1]), _j(c[0], c[1]))

    def cut_stmt(self, c):
        return S.CutDecl(c[1], str(c[2]), _sp(c[2]), _j(c[0], c[2]))

    def scene_stmt(self, c):
        return S.SceneBlock(tuple(c[2:-1]), _j(c[0], c[-1]))

    def setting_expr(self, c):
        return S.Setting(str(c[0]), _sp(c[0]), (c[1],), _j(c[0], c[1]))

    def setting_word(self, c):
        return S.Setting(str(c[0]), _sp(c[0]), (S.Var(str(c[1]), _sp(c[1])),), _j(c[0], c[1]))

    def setting_size(self, c):
        return S.Setting("size", _sp(c[0]), (c[1], c[2]), _j(c[0], c[2]))

    def setting_string(self, c):
        return S.Setting(str(c[0]), _sp(c[0]), (S.Var(str(c[1]), _sp(c[1])),), _j(c[0], c[1]))

    object_kind = _cparse.Builder("first", tuple, "object_kind")  # the keyword's token

    def object_stmt(self, c):
        kind, name = c[0], c[1]
        params: list[S.Param] = []
        parent = None
        blocks: tuple = ()
        for x in c[2:]:
            if isinstance(x, S.Param):
                params.append(x)
            elif isinstance(x, _Parent):
                parent = (x.name, x.name_span)
            elif isinstance(x, _Body):
                blocks = x.blocks
        return S.ObjectDecl(
            str(kind), _sp(kind), str(name), _sp(name), tuple(params), parent, blocks, _j(kind, c[-1])
        )

    # `KEY EXPR`: Param(key, its span, (value,), span)
    oparam_expr = _cparse.Builder("param", S.Param, "oparam_expr")

    def oparam_size(self, c):
        return S.Param("size", _sp(c[0]), (c[1], c[2]), _j(c[0], c[2]))

    def oparam_rotate(self, c):
        return S.Param("rotate", _sp(c[0]), (c[1], c[2]), _j(c[0], c[2]))

    def parent(self, c):
        return _Parent(str(c[1]), _sp(c[1]), _j(c[0], c[1]))

    body = _cparse.Builder("inner", _Body, "body")  # `{ blocks }`: _Body(blocks, span)
    # `track { states }`, `surface { states }`: Block(kind, states, span, the defaults of the rest)
    track_block = _cparse.Builder("block", S.Block, "track_block",
                                  ("track", *S.Block._field_defaults.values()))
    surface_block = _cparse.Builder("block", S.Block, "surface_block",
                                    ("surface", *S.Block._field_defaults.values()))

    def param_block(self, c):
        return S.Block("param", tuple(c[2:-1]), _j(c[0], c[-1]), str(c[0]), _sp(c[0]))

    setting_track = param_block

    def param_value(self, c):
        return S.ValueItem(c[0], _sp(c[0]))

    # `AT ta [.. tb] : items`: State(ta, tb or None, items, span)
    at_state = surf_state = param_state = _cparse.Builder("state", S.State, "at_state")
    pos_expr = _cparse.Builder("item", S.PosItem, "pos_expr")  # `p EXPR`

    def dis_ref(self, c):
        name = c[-1]
        return S.DisItem(str(name), _sp(name), None, _j(c[0], name))

    # `[d] NAME ( [args] )`: DisItem(name, its span, args, span, False)
    dis_call = _cparse.Builder("dis_call", S.DisItem, "dis_call")

    def interp(self, c):
        return S.InterpItem(str(c[0]), _sp(c[0]))

    def surf_flag(self, c):
        t = c[0]
        return S.SurfItem(str(t), _sp(t), None, _sp(t), _sp(t))

    def surf_expr(self, c):
        return S.SurfItem(str(c[0]), _sp(c[0]), c[1], _sp(c[1]), _j(c[0], c[1]))

    def surf_word(self, c):
        return S.SurfItem(str(c[0]), _sp(c[0]), str(c[1]), _sp(c[1]), _j(c[0], c[1]))

    def curve_stmt(self, c):
        return _curve_decl("curve", c)

    def chain_stmt(self, c):
        return _curve_decl("chain", c)

    def degree(self, c):
        return _Degree(c[1], _j(c[0], c[1]))

    def times(self, c):
        values = tuple(x for x in c[2:-1] if not isinstance(x, Token))
        return _Times(values, _j(c[0], c[-1]))

    def curve_point(self, c):
        tangent = c[2] if len(c) > 2 else None
        return S.CurvePoint(c[0], tangent, _j(c[0], c[-1]))

    def disp_stmt(self, c):
        return S.DisDecl(str(c[1]), _sp(c[1]), tuple(c[3:]), _j(c[0], c[-1]))

    # expressions
    def binop(self, c):
        return S.BinOp(str(c[1]), c[0], c[2], _j(c[0], c[2]))

    def unop(self, c):
        return S.UnOp(str(c[0]), c[1], _j(c[0], c[1]))

    num = _cparse.Builder("num", S.Num, "num")  # Num(float(NUMBER), span)
    var = _cparse.Builder("var", S.Var, "var")  # Var(NAME, span)

    def call(self, c):
        args = c[2] if len(c) == 4 else ()
        return S.Call(str(c[0]), _sp(c[0]), tuple(args), _j(c[0], c[-1]))

    def paren(self, c):
        return c[1]

    vector = _cparse.Builder("vector", S.Vector, "vector")  # `( a , b , c )`: Vector((a, b, c), span)
    args = _cparse.Builder("args", tuple, "args")  # `expr (COMMA expr)*`: the values, a tuple


_BUILD = _Build()
_GRAMMAR = os.path.join(os.path.dirname(__file__), "grammars", "fdd.lark")
_LARK: Lark | None = None
_LARK_GENERATION = -1
_OBJECT_KIND_RULE = re.compile(r"^object_kind:.*$", re.M)
_OPARAM_RULE = re.compile(r"^(oparam: \()[A-Z_ |]+(\) expr\s+-> oparam_expr)$", re.M)
_PARAM_BLOCK_RULE = re.compile(
    r"^(\s+\| \()[A-Z_ |]+( \| NAME\) LBRACE param_state\* RBRACE\s+-> param_block)$", re.M)
_DECLARE = re.compile(r"^%declare (.*)$", re.M)


def fill_grammar(text: str) -> str:
    """The grammar with its object rules as the kind table says (fdd_lang.kinds).

    `object_kind` lists the object keywords and `oparam`'s first alternative the one-value
    parameter words; terminals they need and the file does not declare are declared. For the
    built-in kinds this gives the file unchanged (tests/test_kinds.py checks it).
    """
    table = kinds.KINDS.values()
    words = [w for w in kinds.param_words() if all(len(k.words().get(w, ())) <= 1 for k in table)]
    objects = kinds.object_keywords()

    def alternatives(rule: str, names: list[str]) -> str:  # the rule's own order while the set is right
        old = rule.split(":", 1)[1].strip().split(" | ")
        return rule if set(old) == set(names) else rule.split(":", 1)[0] + ": " + " | ".join(names)

    def word_list(names: list[str]) -> Any:  # the words between the rule's two fixed parts
        def sub(m: re.Match) -> str:
            old = m.group(0)[len(m.group(1)) : -len(m.group(2))].split(" | ")
            return m.group(0) if set(old) == set(names) else m.group(1) + " | ".join(names) + m.group(2)

        return sub

    upper = [w.upper() for w in objects]
    text = _OBJECT_KIND_RULE.sub(lambda m: alternatives(m.group(0), upper), text, count=1)
    text = _OPARAM_RULE.sub(word_list([*(w.upper() for w in words), "AT"]), text, count=1)
    # the parameter words a track block may be named by (`radius { ... }`); other names are NAME
    text, found = _PARAM_BLOCK_RULE.subn(word_list([w.upper() for w in words]), text, count=1)
    if not found:
        raise ValueError("fdd.lark: the param_block alternative of `block` is not in the form expected")
    declared = {t for line in _DECLARE.findall(text) for t in line.split()}
    missing = [w.upper() for w in (*objects, *words) if w.upper() not in declared]
    if missing:
        text += "\n%declare " + " ".join(missing) + "\n"
    return text


def _grammar_text() -> str:
    with open(_GRAMMAR, encoding="utf-8") as f:
        return fill_grammar(f.read())


def lark_parser() -> Lark:
    """The compiled LALR parser, built once per process and kind table, cached on disk between processes.

    The cache is Lark's own (`cache=`: the file holds a hash of grammar, options and versions, and a
    stale or damaged one is rebuilt), kept in the user's cache folder rather than the shared temporary
    one. A folder that cannot be created or written (a read-only home) only costs the 0.1 s rebuild."""
    global _LARK, _LARK_GENERATION
    if _LARK is None or _LARK_GENERATION != kinds.generation:
        from lark import Lark

        _LARK = Lark(_grammar_text(), parser="lalr", lexer="basic", transformer=_BUILD, cache=_cache_file())
        _LARK_GENERATION = kinds.generation
    return _LARK


def _cache_folder() -> str:
    """$XDG_CACHE_HOME/fdd, else ~/.cache/fdd (created if it can be; writes into it may still fail)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(base, "fdd")
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError:
        pass  # writing the caches then fails, quietly, and they are rebuilt in each process
    return folder


def _cache_file() -> str:
    import lark

    py = "".join(map(str, sys.version_info[:2]))
    return os.path.join(_cache_folder(), f"grammar-py{py}-lark{lark.__version__}.lark-cache")


# --------------------------------------------------------------------------- the plain LALR pass

# Lark's own table and callbacks, recoded once into arrays for the C loop (`_cparse.Table`): per
# state and symbol (terminal or nonterminal) the next state (a shift or goto) or the rule to reduce
# by; per rule its size, left-hand side and what its reduction does.
#
# A reduction does what Lark's tree builder does for an LALR parser without placeholders (lark's
# parse_tree_builder: ChildFilterLALR_NoPlaceholders, ExpandSingleChild, the transformer's method),
# without the layers of wrapper objects: a rule whose name starts with `_` (`_dis_name`, and the
# `__x_star_n` rules Lark makes for `x*`) yields the plain list of its children, which the rule
# using it splices in where Lark would splice the children of a Tree; then the rule's callback
# (the `_Build` method Lark's parser calls too) builds the node.
#
# A `?rule` with one symbol on its right (`?sum: product`, the expression ladder) passes its child
# through unchanged and only moves the top state (no callback, no list).
_Table = Any  # _cparse.Table
_TABLE: _Table | None = None
_TABLE_GENERATION = -1  # the kind table's generation _TABLE was made for
_TABLE_FORMAT = 1  # of the stored table (`_describe`)


def _spec(cb: Any, size: int, transformer: Any) -> tuple | None:
    """What Lark's callback for one rule does, as plain data (it is stored with the table): None for
    a `?rule` of one symbol, which passes its child through; else (builder, expand1, to_include) with
    builder ("m", method name) for the transformer's method, ("d", rule) for its `__default__`,
    ("t", rule) for Lark's Tree, or None for an inlined rule."""
    from lark.parse_tree_builder import ChildFilterLALR_NoPlaceholders, ExpandSingleChild

    to_include = None
    if isinstance(cb, ChildFilterLALR_NoPlaceholders):
        to_include, cb = tuple((i, bool(x)) for i, x in cb.to_include), cb.node_builder
    expand1 = isinstance(cb, ExpandSingleChild)
    if expand1:
        cb = cb.node_builder
    builder: tuple | None
    if isinstance(cb, partial):
        name = str(cb.args[0])  # str: Lark's names may be its Tokens, which marshal does not store
        if name.startswith("_"):
            builder = None  # an inlined rule: its children, to be spliced into the rule that uses it
        else:  # no method for the rule: Lark's create_callback took `__default__` if there is one
            builder = ("d" if getattr(transformer, "__default__", None) else "t", name)
    elif callable(cb) and getattr(transformer, getattr(cb, "__name__", ""), None) == cb:
        builder = ("m", str(cb.__name__))
    else:
        raise TypeError(f"unexpected Lark callback {cb!r}")
    if to_include is None and expand1 and size == 1:
        return None
    return (builder, expand1, to_include)


def _tree(name: str, children: list) -> Any:
    from lark import Tree

    return Tree(name, children)


# how the C loop reduces by a rule (`fdd_lang/native/_cparse.c`, enum of the same order)
_PASS, _LIST, _BUILD_NODE, _GROW, _SELECT, _FILTER, _NATIVE = range(7)


def _rule(spec: tuple | None, size: int, lhs: int, transformer: Any) -> tuple:
    """One rule's reduction (see `_spec`) for `_cparse.Table`: (size, lhs symbol, mode, callback or
    None, expand1, children to splice right to left, (index, splice) per kept child)."""
    if spec is None:
        return (size, lhs, _PASS, None, False, (), ())
    builder, expand1, to_include = spec
    build: Any
    if builder is None:
        build = None
    elif builder[0] == "m":
        build = getattr(transformer, builder[1])
    elif builder[0] == "d":
        default, name = transformer.__default__, builder[1]
        build = lambda c: default(name, c, None)  # noqa: E731
    elif builder[0] == "t":
        build = partial(_tree, builder[1])
    else:
        raise ValueError(f"unknown callback builder {builder!r}")
    if to_include is None and not expand1 and isinstance(build, _cparse.Builder):
        return (size, lhs, _NATIVE, build, False, (), ())  # built in C from the children on the stack
    if to_include is None:
        return (size, lhs, _LIST if build is None else _BUILD_NODE, build, expand1, (), ())
    to_include = tuple((int(i), bool(x)) for i, x in to_include)
    if to_include == ((0, True), (1, False)) and build is None:  # `x*` growing on the left
        return (size, lhs, _GROW, None, False, (), ())
    if [i for i, _ in to_include] == list(range(size)):  # every child kept: splice in place
        expanded = tuple(i for i, x in to_include if x)[::-1]  # right to left: earlier indices stay put
        return (size, lhs, _SELECT, build, expand1, expanded, ())
    return (size, lhs, _FILTER, build, expand1, (), to_include)  # some children dropped (none today)


def _table() -> _Table:
    """The plain pass's table for the current kind table: read from the user's cache folder when the
    stored one was made from the same grammar, Lark, Python and this module, else recoded from Lark's
    parser and stored (a damaged or stale file is rebuilt; an unwritable folder costs the rebuild)."""
    global _TABLE, _TABLE_GENERATION
    if _TABLE is None or _TABLE_GENERATION != kinds.generation:
        _TABLE, _TABLE_GENERATION = _load_table(_stored_description(), _BUILD), kinds.generation
    return _TABLE


def _table_key(grammar: str) -> bytes:
    """Everything the stored table depends on, compared whole (no hash: hashlib alone costs 7 ms)."""
    spec = importlib.util.find_spec("lark")  # locates Lark without importing it
    if spec is None or spec.origin is None:
        raise ImportError("lark is not installed")
    with open(spec.origin, "rb") as f:  # lark/__init__.py: its version, and where it lives
        lark_init = f.read()
    with open(__file__, "rb") as f:  # how the table is recoded and which callbacks exist
        own = f.read()
    head = f"fdd table {_TABLE_FORMAT}\0{sys.version}\0{spec.origin}\0".encode()
    return b"\0".join((head, lark_init, own, grammar.encode()))


def _tree_tag() -> str:
    """A short tag of where this module lives (FNV-1a of its path): two checkouts sharing one cache
    folder keep a table each, where one file would be rebuilt by each of them in turn."""
    h = 2166136261
    for b in __file__.encode():
        h = ((h ^ b) * 16777619) & 0xFFFFFFFF
    return f"{h:08x}"


def _stored_description() -> dict:
    grammar = _grammar_text()
    key = _table_key(grammar)
    py = "".join(map(str, sys.version_info[:2]))
    path = os.path.join(_cache_folder(), f"table-py{py}-{_tree_tag()}.marshal")
    try:
        with open(path, "rb") as f:
            stored = marshal.load(f)
        if stored[0] == key:
            return stored[1]
    except (OSError, EOFError, ValueError, TypeError, IndexError, KeyError):
        pass  # missing or damaged: rebuilt below
    data = _describe(lark_parser())
    tmp = f"{path}.{os.getpid()}.tmp"
    try:
        with open(tmp, "wb") as f:
            marshal.dump((key, data), f)
        os.replace(tmp, path)  # whole or not at all, for a process reading it at the same time
    except OSError:
        try:
            os.unlink(tmp)
        except OSError:
            pass
    return data


def recode(parser: Lark, start: str = "start") -> _Table:
    """The plain pass's form of a Lark LALR parser built with a transformer (see above)."""
    return _load_table(_describe(parser, start), parser.options.transformer)


def _describe(parser: Lark, start: str = "start") -> dict:
    """A Lark LALR parser's table and callbacks as plain data (marshal-able): per state, a terminal or
    nonterminal name -> the next state (>= 0) or -1 - the index of the rule to reduce by."""
    from lark.parsers.lalr_analysis import Shift

    inner = parser.parser.parser.parser  # ParsingFrontend -> LALR_Parser -> _Parser
    table, callbacks = inner.parse_table, inner.callbacks
    transformer = parser.options.transformer
    index: dict[Any, int] = {}
    rules: list[tuple] = []
    for rule, cb in callbacks.items():
        size = len(rule.expansion)
        index[rule] = len(rules)
        rules.append((size, str(rule.origin.name), _spec(cb, size, transformer)))
    states: list[dict[str, int]] = [{} for _ in range(max(table.states) + 1)]
    for state, acts in table.states.items():
        states[state] = {
            str(name): arg if action is Shift else -1 - index[arg] for name, (action, arg) in acts.items()
        }
    return {"rules": rules, "states": states, "start": table.start_states[start],
            "end": table.end_states[start]}


def _load_table(data: dict, transformer: Any) -> _Table:
    """The C loop's table from `_describe`'s data: symbols numbered, actions one array."""
    rules, states = data["rules"], data["states"]
    symbols: dict[str, int] = {"$END": 0}
    for _, lhs, _ in rules:
        symbols.setdefault(lhs, len(symbols))
    for acts in states:
        for name in acts:
            symbols.setdefault(name, len(symbols))
    nsyms = len(symbols)
    actions = array("i", bytes(4 * len(states) * nsyms))
    for k, acts in enumerate(states):
        row = k * nsyms
        for name, a in acts.items():
            actions[row + symbols[name]] = a + 1 if a >= 0 else a  # 0 is "no action"
    recoded = [_rule(spec, size, symbols[lhs], transformer) for size, lhs, spec in rules]
    return _cparse.Table(len(states), nsyms, actions.tobytes(), recoded, symbols, data["start"], data["end"],
                         symbols["$END"])


def _parse_plain(tokens: list[Token], table: _Table | None = None) -> Any:
    """Lark's LALR parse of a statement without recovery (the same reductions and callbacks as Lark's
    parser, in C); `_MISS` at the first token the table rejects. `table`: another grammar's (tests),
    else the FDD grammar's."""
    return (table or _table()).parse(tokens)


# --------------------------------------------------------------------------- recovery


def _value_start(v: Any) -> tuple[int, int] | None:
    if isinstance(v, Token):
        return (v.line, v.column) if v.line is not None else None
    span = getattr(v, "span", None)
    if isinstance(span, tuple) and len(span) == 4:
        return (span[0], span[1])
    if isinstance(v, tuple | list) and v:
        return _value_start(v[0])
    return None


def _synthetic(ttype: str, before: Token | None, last: Token | None) -> Token:
    """A token the user left out, placed (zero-width) just before `before` or after `last`."""
    if before is not None:
        return Token(ttype, "", before.line, before.column, before.line, before.column)
    if last is not None:
        return Token(ttype, "", last.end_line, last.end_column, last.end_line, last.end_column)
    return Token(ttype, "", 0, 0, 0, 0)


def _try_feed(ip: Any, pops: int, tok: Token) -> Any | None:
    from lark.exceptions import UnexpectedInput

    trial = ip.copy(deepcopy_values=False)
    st = trial.parser_state
    if pops:
        if pops >= len(st.state_stack):
            return None
        del st.state_stack[-pops:]
        del st.value_stack[-pops:]
    try:
        trial.feed_token(tok)
    except UnexpectedInput:
        return None
    return trial


def parse_tokens(
    tokens: list[Token], classic: bool, lex_diags: list[Diag] | None = None, tainted: set[int] | None = None
) -> ParsedStatement:
    """Parse one statement's grammar tokens with recovery; never raises."""
    from lark.exceptions import UnexpectedInput

    diags: list[Diag] = list(lex_diags or ())
    tainted = tainted or set()
    sync = _CLASSIC_SYNC if classic else _EXTENDED_SYNC
    damage: tuple[int, int] | None = None
    skipped_to_end = False
    ip = lark_parser().parse_interactive("")
    n = len(tokens)
    i = 0
    while i < n:
        tok = tokens[i]
        try:
            ip.feed_token(tok)
            i += 1
            continue
        except UnexpectedInput:
            pass
        report = i not in tainted
        accepts = ip.accepts()
        here = (tok.line, tok.column, tok.end_line, tok.end_column)
        if damage is None:
            damage = (tok.line, tok.column)
        core = accepts - _OPTIONAL
        if len(core) == 1:
            (only,) = core
            if only not in _VALUE_TYPES and only != "$END":
                trial = _try_feed(ip, 0, _synthetic(only, tok, None))
                if trial is not None:
                    trial2 = _try_feed(trial, 0, tok)
                    if trial2 is not None:
                        if report:
                            diags.append(
                                ("E101", f"expected {describe(only)} before '{_tok_text(tok)}'", here)
                            )
                        ip = trial2
                        i += 1
                        continue
        if report:
            if "NAME" in accepts and tok.type not in _VALUE_TYPES and str(tok).isidentifier():
                msg = f"'{tok}' is a reserved word and cannot be used as a name here"
            else:
                near = ""
                if tok.type == "NAME":
                    words = [t.lower() for t in accepts if t not in _VALUE_TYPES and t not in _PUNCT_NAMES]
                    near = hint(str(tok), words)
                msg = f"unexpected '{_tok_text(tok)}'{near}: expected {expected_text(accepts)}"
            diags.append(("E101", msg, here))
        # panic: skip to a synchronising token that fits after popping the stack
        j = i
        recovered = None
        while j < n and recovered is None:
            cand = tokens[j]
            if cand.type in sync:
                depth = len(ip.parser_state.state_stack)
                for pops in range(min(depth, _MAX_POPS)):
                    trial = _try_feed(ip, pops, cand)
                    if trial is not None:
                        if pops:
                            vs = ip.parser_state.value_stack[-pops:]
                            for v in vs:
                                s = _value_start(v)
                                if s is not None and s < damage:
                                    damage = s
                        recovered = trial
                        break
            if recovered is None:
                j += 1
        if recovered is None:
            i = n  # nothing fits: finish at the end of the statement
            skipped_to_end = True
            break
        ip = recovered
        i = j + 1
    # end of the statement
    end_error = None
    last = tokens[-1] if tokens else None
    try:
        node = ip.feed_eof(last)
    except UnexpectedInput:
        node = None
    if node is None:
        node, end_error, end_damage = _finish(ip, last)
        if skipped_to_end:
            end_error = None  # the error that made us skip here is the one to fix
        if end_damage is not None and (damage is None or end_damage < damage):
            damage = end_damage
        if end_damage is None and damage is None and last is not None:
            damage = (last.end_line, last.end_column)
    return ParsedStatement(node, tuple(diags), end_error, damage)


def _finish(ip: Any, last: Token | None) -> tuple[Any, str | None, tuple[int, int] | None]:
    """Close what is open at a premature end: insert closers, else pop until the statement can end."""
    from lark.exceptions import UnexpectedInput

    accepts = ip.accepts()
    message = expected_text(accepts)
    damage: tuple[int, int] | None = None
    for _ in range(4 * _MAX_POPS):
        for closer in _CLOSERS:
            if closer in accepts:
                trial = _try_feed(ip, 0, _synthetic(closer, None, last))
                if trial is not None:
                    ip = trial
                    break
        else:
            if len(accepts) == 1 and next(iter(accepts)) not in _VALUE_TYPES | {"$END"}:
                trial = _try_feed(ip, 0, _synthetic(next(iter(accepts)), None, last))
                if trial is None:
                    break
                ip = trial
            else:
                st = ip.parser_state
                if len(st.state_stack) <= 1:
                    return None, message, damage
                v = st.value_stack[-1]
                s = _value_start(v)
                if s is not None and (damage is None or s < damage):
                    damage = s
                ip = ip.copy(deepcopy_values=False)
                ip.parser_state.state_stack.pop()
                ip.parser_state.value_stack.pop()
        try:
            node = ip.copy(deepcopy_values=False).feed_eof(last)
            return node, message, damage
        except UnexpectedInput:
            accepts = ip.accepts()
    return None, message, damage


# --------------------------------------------------------------------------- one statement


def parse_statement(rel_tokens: list[tuple[int, LineTok]], *, fast: bool = True) -> ParsedStatement:
    """Parse a statement given its (relative line, token) pairs; never raises.

    `fast=False` sends every statement through Lark's interactive parser token by token, the
    reference that the fast paths (the classic ones and the plain LALR pass) are tested against."""
    first = next((t for _, t in rel_tokens if t.kind is not COMMENT), None)
    classic = first is not None and first.kind is WORD and first.text == "NEW"
    tokens, lex_diags, tainted = convert(rel_tokens, classic)
    return _parse_converted(tokens, lex_diags, tainted, classic, fast)


def parse_statement_at(scans: list[LineScan], st: Stmt, *, fast: bool = True) -> ParsedStatement:
    """`parse_statement` of the statement `st` of a file's line scans, its tokens read from them in C
    (what `statements.statement_tokens` and `convert` do, without the pairs between them).

    With `fast`, conversion and the plain pass run in one C call (`Table.parse_at`), where a token
    becomes a `Token` only if a Python callback takes it (most are read by the C builders alone);
    a statement the table rejects comes back with all its tokens, for the recovery."""
    where = (scans, st.line, st.index, st.end_line, st.end_index,
             _CLASSIC_TYPES, _EXTENDED_TYPES, _PUNCT_TYPES)
    if fast:
        try:
            node, tokens, lex_diags, tainted, classic = _table().parse_at(*where)
        except Exception:  # noqa: BLE001 - reported by _parse_converted, from the tokens alone
            tokens, lex_diags, tainted, classic = _cparse.convert_range(*where)
            return _parse_converted(tokens, lex_diags, tainted, classic, True)
        if node is not _MISS:
            return ParsedStatement(node, tuple(lex_diags), None, None)
        return _parse_converted(tokens, lex_diags, tainted, classic, False)
    tokens, lex_diags, tainted, classic = _cparse.convert_range(*where)
    return _parse_converted(tokens, lex_diags, tainted, classic, fast)


def _parse_converted(
    tokens: list[Token], lex_diags: list[Diag], tainted: set[int], classic: bool, fast: bool
) -> ParsedStatement:
    if not tokens:
        return ParsedStatement(None, tuple(lex_diags), None, None)
    try:
        if fast:  # a well-formed statement needs no recovery: one plain pass, else the careful one
            node = _table().parse(tokens)
            if node is not _MISS:
                return ParsedStatement(node, tuple(lex_diags), None, None)
        return parse_tokens(tokens, classic, lex_diags, tainted)
    except Exception as exc:  # noqa: BLE001 - the parser never raises to its callers
        t = tokens[0]
        return ParsedStatement(
            None,
            tuple(lex_diags)
            + (
                (
                    "E101",
                    f"could not parse this statement ({type(exc).__name__})",
                    (t.line, t.column, t.end_line, t.end_column),
                ),
            ),
            None,
            (t.line, t.column),
        )


def gc_paused():
    """A context manager that turns the cycle collector off around a bulk parse (no cycles are made)."""
    return _GcPause()


class _GcPause:
    def __enter__(self) -> None:
        self.was = gc.isenabled()
        gc.disable()

    def __exit__(self, *exc: object) -> None:
        if self.was:
            gc.enable()


def freeze_until_exit() -> None:
    """Move every object alive out of the cycle collector's reach (gc.freeze), until the interpreter
    exits. Frozen objects are still freed by reference counting (the syntax trees and the IR hold no
    cycles); at exit they are handed back (atexit, registered once), so the interpreter's last
    collection frees extension objects in cycles (OpenImageIO's nanobind types report leaks when it
    cannot)."""
    global _UNFREEZE_AT_EXIT
    gc.freeze()
    if not _UNFREEZE_AT_EXIT:
        atexit.register(gc.unfreeze)
        _UNFREEZE_AT_EXIT = True


_UNFREEZE_AT_EXIT = False
