"""IR JSON from outside (`fddc render scene.json`): every field's JSON type checked before decoding.

`ir.Scene.loads` trusts its input, which is right for what `fddc compile` wrote but not for a file
anyone may hand us: `null`, `[]`, a radius that is a string or an unknown object type would surface
later as AttributeError or TypeError deep in the engine. `load_ir` walks the JSON against the IR
dataclasses' own annotations (so it follows the IR as it changes) and raises IRInputError naming
the JSON path of the first bad value (`objects[2].geometry.radius: expected a number, got "big"`).
"""

from __future__ import annotations

import json
import types
import typing
from dataclasses import fields, is_dataclass
from typing import Any, Literal

from fdd_lang import ir
from fdd_lang.span import Span

__all__ = ["IRInputError", "load_ir"]


class IRInputError(ValueError):
    """The text is not a valid compiled scene; the message says where and why."""


_HINTS: dict[type, dict[str, Any]] = {}


def _hints(cls: type) -> dict[str, Any]:
    h = _HINTS.get(cls)
    if h is None:
        h = typing.get_type_hints(cls, globalns=vars(ir), include_extras=False)
        _HINTS[cls] = h
    return h


def _show(v: Any) -> str:
    if isinstance(v, dict | list):
        return "an object" if isinstance(v, dict) else "a list"
    text = json.dumps(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _fail(path: str, expected: str, v: Any) -> IRInputError:
    return IRInputError(f"{path or 'the top level'}: expected {expected}, got {_show(v)}")


def _check(v: Any, hint: Any, path: str) -> None:
    origin = typing.get_origin(hint)
    if hint is Any:
        return
    if hint is type(None):
        if v is not None:
            raise _fail(path, "null", v)
        return
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(hint)
        if v is None and type(None) in options:
            return
        classes = [o for o in options if isinstance(o, type) and is_dataclass(o)]
        if classes and len(classes) == len([o for o in options if o is not type(None)]):
            names = {c.__name__: c for c in classes}
            kind = v.get("type") if isinstance(v, dict) else None
            if kind not in names:
                raise _fail(path, f"an object with \"type\" one of {', '.join(names)}", v)
            _check(v, names[kind], path)
            return
        errors = []
        for o in options:
            try:
                _check(v, o, path)
                return
            except IRInputError as exc:
                errors.append(str(exc))
        raise errors[0] if len(errors) == 1 else _fail(path, " or ".join(_name(o) for o in options), v)
    if origin is Literal:
        if v not in typing.get_args(hint):
            raise _fail(path, " or ".join(json.dumps(a) for a in typing.get_args(hint)), v)
        return
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(v, list):
            raise _fail(path, "a list", v)
        if len(args) == 2 and args[1] is Ellipsis:
            for i, x in enumerate(v):
                _check(x, args[0], f"{path}[{i}]")
            return
        if len(v) != len(args):
            raise _fail(path, f"a list of {len(args)}", v)
        for i, (x, a) in enumerate(zip(v, args, strict=True)):
            _check(x, a, f"{path}[{i}]")
        return
    if hint is float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise _fail(path, "a number", v)
        return
    if hint is int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise _fail(path, "a whole number", v)
        return
    if hint is bool or hint is str:
        if not isinstance(v, hint):
            raise _fail(path, "true or false" if hint is bool else "a string", v)
        return
    if hint is Span:
        if not isinstance(v, dict):
            raise _fail(path, "a source range", v)
        try:
            Span.from_json(v)
        except (KeyError, TypeError, ValueError, AttributeError):
            raise _fail(path, "a source range {file, start, end}", v) from None
        return
    if isinstance(hint, type) and is_dataclass(hint):
        if not isinstance(v, dict):
            raise _fail(path, f"a {hint.__name__} object", v)
        if v.get("type") != hint.__name__:
            raise _fail(f"{path}.type" if path else "type", json.dumps(hint.__name__), v.get("type"))
        hints = _hints(hint)
        names = {f.name for f in fields(hint) if not f.name.startswith("_")}
        for key in v:
            if key != "type" and key not in names:
                raise IRInputError(f"{path + '.' if path else ''}{key}: not a field of {hint.__name__}")
        for f in fields(hint):
            if f.name in v:
                _check(v[f.name], hints[f.name], f"{path}.{f.name}" if path else f.name)
        return
    raise TypeError(f"ir_input: no JSON check for the annotation {hint!r}")  # a new IR field type


def _name(hint: Any) -> str:
    return {float: "a number", int: "a whole number", str: "a string", bool: "true or false",
            type(None): "null"}.get(hint, getattr(hint, "__name__", str(hint)))


def load_ir(text: str) -> ir.Scene:
    """The Scene in IR JSON `text`, every field's type checked; IRInputError otherwise."""
    try:
        data = json.loads(text)
    except RecursionError:
        raise IRInputError("the JSON is nested too deeply") from None
    except json.JSONDecodeError as exc:
        raise IRInputError(f"line {exc.lineno}, column {exc.colno}: not JSON ({exc.msg})") from None
    if not isinstance(data, dict):
        raise _fail("", "a JSON object (the IR that `fddc compile` writes)", data)
    if data.get("version") != ir.IR_VERSION:
        raise IRInputError(f"unsupported IR version {_show(data.get('version'))} "
                           f"(this build reads {ir.IR_VERSION})")
    try:
        _check(data, ir.Scene, "")
    except RecursionError:
        raise IRInputError("the JSON is nested too deeply") from None
    try:
        return ir.Scene.from_json(data)
    except TypeError as exc:  # a required field missing: the dataclass says which
        raise IRInputError(f"a required field is missing: {exc}") from None
