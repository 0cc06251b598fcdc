"""Evaluating constant expressions: numbers and 3-vectors, folded at compile time (the IR holds none)."""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Mapping

from fdd_lang import syntax as S
from fdd_lang.syntax import RSpan

Value = float | tuple[float, float, float]

BUILTIN_CONSTANTS: dict[str, float] = {"pi": math.pi, "deg": math.pi / 180.0, "e": math.e}


def hint(word: str, candidates: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for a near miss among the candidates, else ''."""
    cands = list(candidates)
    if "." in word:  # FDDObj.ReadX: a shared prefix says nothing, compare what follows the last dot
        tails = {c.rsplit(".", 1)[-1]: c for c in cands}
        close = difflib.get_close_matches(word.rsplit(".", 1)[-1], list(tails), n=1, cutoff=0.75)
        close = [tails[c] for c in close]
    else:
        close = difflib.get_close_matches(word, cands, n=1, cutoff=0.75)
    return f" (did you mean '{close[0]}'?)" if close else ""


class EvalError(Exception):
    """A mistake in an expression: (code, message, span)."""

    def __init__(self, code: str, message: str, span: RSpan) -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.span = span


class Poisoned(Exception):
    """The expression uses a constant whose own definition failed (already reported)."""


def _norm(v: tuple[float, float, float]) -> float:
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def _normalize(v: tuple[float, float, float]) -> tuple[float, float, float]:
    n = _norm(v)
    if n == 0:
        raise ZeroDivisionError
    return (v[0] / n, v[1] / n, v[2] / n)


def _cross(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


# name -> (signature of "n"/"v" per argument, function); angles of trig functions are radians.
FUNCTIONS: dict[str, tuple[str, Callable]] = {
    "sin": ("n", math.sin),
    "cos": ("n", math.cos),
    "tan": ("n", math.tan),
    "asin": ("n", math.asin),
    "acos": ("n", math.acos),
    "atan": ("n", math.atan),
    "atan2": ("nn", math.atan2),
    "sqrt": ("n", math.sqrt),
    "abs": ("n", abs),
    "exp": ("n", math.exp),
    "log": ("n", math.log),
    "floor": ("n", math.floor),
    "ceil": ("n", math.ceil),
    "round": ("n", round),
    "min": ("nn", min),
    "max": ("nn", max),
    "norm": ("v", _norm),
    "normalize": ("v", _normalize),
    "cross": ("vv", _cross),
    "dot": ("vv", _dot),
}


def _kind(v: Value) -> str:
    return "a vector" if isinstance(v, tuple) else "a number"


class Evaluator:
    """Folds expressions against the constants defined so far (None marks a failed definition)."""

    def __init__(self, constants: Mapping[str, Value | None]) -> None:
        self.constants = constants

    def value(self, e: S.Expr) -> Value:
        t = type(e)
        if t is S.Num:
            return e.value  # type: ignore[union-attr]
        if t is S.Var:
            name = e.name  # type: ignore[union-attr]
            consts = self.constants
            if name in consts:
                v = consts[name]
                if v is None:
                    raise Poisoned
                return v
            if name in BUILTIN_CONSTANTS:
                return BUILTIN_CONSTANTS[name]
            raise EvalError("E206", f"undefined constant '{name}'{hint(name, consts)}", e.span)
        if t is S.Vector:
            items = e.items  # type: ignore[union-attr]
            return (self.number(items[0]), self.number(items[1]), self.number(items[2]))
        if t is S.UnOp:
            v = self.value(e.operand)  # type: ignore[union-attr]
            if e.op == "+":  # type: ignore[union-attr]
                return v
            return (-v[0], -v[1], -v[2]) if isinstance(v, tuple) else -v
        if t is S.BinOp:
            return self._binop(e)  # type: ignore[arg-type]
        if t is S.Call:
            return self._call(e)  # type: ignore[arg-type]
        raise EvalError("E205", "not an expression", e.span)  # pragma: no cover - grammar forbids

    def number(self, e: S.Expr) -> float:
        v = self.value(e)
        if isinstance(v, tuple):
            raise EvalError("E205", "expected a number, got a vector", e.span)
        return v

    def vector(self, e: S.Expr) -> tuple[float, float, float]:
        v = self.value(e)
        if not isinstance(v, tuple):
            raise EvalError("E205", "expected a vector (x, y, z), got a number", e.span)
        return v

    def _binop(self, e: S.BinOp) -> Value:
        a = self.value(e.left)
        b = self.value(e.right)
        op = e.op
        va, vb = isinstance(a, tuple), isinstance(b, tuple)
        try:
            if op == "+" or op == "-":
                if va != vb:
                    raise EvalError(
                        "E205",
                        f"cannot {'add' if op == '+' else 'subtract'} {_kind(a)} and {_kind(b)}",
                        e.span,
                    )
                sign = 1.0 if op == "+" else -1.0
                if va:
                    return (a[0] + sign * b[0], a[1] + sign * b[1], a[2] + sign * b[2])  # type: ignore[index]
                return a + sign * b  # type: ignore[operator]
            if op == "*":
                if va and vb:
                    raise EvalError("E205", "cannot multiply two vectors (use dot or cross)", e.span)
                if va:
                    return (a[0] * b, a[1] * b, a[2] * b)  # type: ignore[index,operator]
                if vb:
                    return (a * b[0], a * b[1], a * b[2])  # type: ignore[index,operator]
                return a * b  # type: ignore[operator]
            if op == "/":
                if vb:
                    raise EvalError("E205", "cannot divide by a vector", e.right.span)
                if va:
                    return (a[0] / b, a[1] / b, a[2] / b)  # type: ignore[index,operator]
                return a / b  # type: ignore[operator]
            # "^"
            if va or vb:
                raise EvalError("E205", "'^' takes numbers, not vectors", e.span)
            r = a**b  # type: ignore[operator]
            if isinstance(r, complex):
                raise EvalError("E205", "negative number to a fractional power", e.span)
            return float(r)
        except ZeroDivisionError:
            raise EvalError("E205", "division by zero", e.span) from None
        except OverflowError:
            return math.inf

    def _call(self, e: S.Call) -> Value:
        spec = FUNCTIONS.get(e.name)
        if spec is None:
            raise EvalError("E206", f"unknown function '{e.name}'{hint(e.name, FUNCTIONS)}", e.name_span)
        sig, fn = spec
        if len(e.args) != len(sig):
            raise EvalError(
                "E204",
                f"{e.name} takes {len(sig)} argument{'s' if len(sig) != 1 else ''}, got {len(e.args)}",
                e.span,
            )
        args = [self.vector(a) if s == "v" else self.number(a) for s, a in zip(sig, e.args, strict=True)]
        try:
            r = fn(*args)
        except (ValueError, ZeroDivisionError):
            raise EvalError("E205", f"{e.name}: argument out of its domain", e.span) from None
        except OverflowError:
            return math.inf
        return r if isinstance(r, tuple) else float(r)
