"""The fast path for the common case: a well-formed classic `NEW` statement alone on its line.

Large generated scenes are thousands of such lines. For each distinct line this module checks,
with one cheap scan, that it is a complete classic statement the general pipeline would accept
without a single diagnostic (known generator and displacements, right parameter counts, C0/C1,
no reserved word as a name); it then keeps a compact tuple form of the line, and lowering builds
the IR objects straight from it — no token objects, no syntax tree. Any line that is not such a
statement (or that is followed by a continuation line) takes the general path: tokens, Lark or
the token-level fast parser, lowering. tests/test_parser_fastpath.py checks that both paths give
identical IR, spans and diagnostics.
"""

from __future__ import annotations

import re
from typing import Any

from fdd_lang import ir
from fdd_lang.keywords import CLASSIC_RESERVED
from fdd_lang.registry import CLASSIC_DISPLACEMENTS, PRIMITIVES
from fdd_lang.span import Pos, Span

_N = r"[-+]?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?(?=[\s()]|$)"
_W = r"(?=[\s()]|$)"
_NAME = r"[A-Za-z_][A-Za-z0-9_]*" + _W
_GEN = r'"[^"\n]*"|[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)+' + _W
_HEAD = re.compile(rf"\s*(?P<new>NEW)\s+(?P<gen>{_GEN})(?P<params>(?:\s+{_N}|\s*\([^()]*\))*)\s*t{_W}")
_PARAM = re.compile(rf"\s+({_N})|\s*\(([^()]*)\)")
_STATE = re.compile(rf"\s*\(\s*({_N})\s+({_N})\s+(C[0-9]+){_W}([^()]*)\)")
_ITEM = re.compile(
    rf"\s+(?:(p)\s+(?:({_N})\s+({_N})\s+({_N})|({_NAME}))"
    rf"|(l)\s+({_NAME})(?:\s+(target|derivative){_W})?"
    rf"|(d)\s+({_GEN})((?:\s+{_N})*)"
    rf"|(va|vb)\s+({_N}))"
)
_SPACE = re.compile(r"\s*\Z")
_INTERP = re.compile(r"C[0-9]+\Z")

# A fast line: (gen, gen_col, gen_end, kind, params, states, start_col, end_col)
# state: (col, end, ta, tb, interp, pos, look, dis, va, vb)
#   pos: (point, col, end) | (name, ncol, nend, col, end);  look: (name, ncol, nend, manner, col, end)
#   dis: ((gen, kind, params, col, end), ...)
FastLine = tuple


def _bad_name(name: str) -> bool:
    return name in CLASSIC_RESERVED or _INTERP.match(name) is not None


def scan_fast(line: str) -> FastLine | None:
    """The compact form of a well-formed standalone classic statement, or None (then: the general path)."""
    if not line.isascii() or "#" in line or "*" in line or "~" in line:
        return None
    m = _HEAD.match(line)
    if m is None:
        return None
    g = m.group("gen")
    gen = g[1:-1] if g[0] == '"' else g
    if gen.startswith("FDDScript.") and g[0] != '"':
        return None
    spec = PRIMITIVES.get(gen)
    if spec is None:
        return None
    params: list = []
    ptext = m.group("params")
    pos = 0
    for pm in _PARAM.finditer(ptext):
        if pm.start() != pos:
            return None
        pos = pm.end()
        if pm.group(1) is not None:
            params.append(float(pm.group(1)))
        else:
            inner = pm.group(2).split()
            for x in inner:
                if _NUM_ONLY.match(x) is None:
                    return None
            params.append(tuple(float(x) for x in inner))
    if pos != len(ptext):
        return None
    if spec.kind == "parabola":
        if not params or isinstance(params[0], tuple):
            return None
        tips = params[0]
        if tips != int(tips) or tips < 2 or len(params) != int(tips) + 1:
            return None
        if any(not isinstance(q, tuple) or len(q) != 3 for q in params[1:]):
            return None
    elif len(params) != len(spec.params) or any(isinstance(q, tuple) for q in params):
        return None
    states = []
    end = m.end()
    pos = end
    for sm in _STATE.finditer(line, end):
        if sm.start() != pos:
            return None
        pos = sm.end()
        interp = sm.group(3)
        if interp != "C0" and interp != "C1":
            return None
        st = _state(sm, interp)
        if st is None:
            return None
        states.append(st)
        end = pos
    if _SPACE.match(line, pos) is None:
        return None
    return (gen, m.start("gen"), m.end("gen"), spec.kind, tuple(params), tuple(states), m.start("new"), end)


_NUM_ONLY = re.compile(r"[-+]?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?\Z")


def _state(sm: re.Match, interp: str) -> tuple | None:
    items = sm.group(4)
    base = sm.start(4)
    position = look = None
    dis: list[tuple] = []
    va = vb = None
    pos = 0
    for im in _ITEM.finditer(items):
        if im.start() != pos:
            return None
        pos = im.end()
        g = im.groups()
        if g[0]:  # p
            if position is not None:
                return None
            if g[1] is not None:
                position = ((float(g[1]), float(g[2]), float(g[3])), base + im.start(1), base + im.end(4))
            else:
                name = g[4]
                if _bad_name(name):
                    return None
                ns, ne = im.span(5)
                position = (name, base + ns, base + ne, base + im.start(1), base + ne)
        elif g[5]:  # l
            if look is not None:
                return None
            name = g[6]
            if _bad_name(name):
                return None
            ns, ne = im.span(7)
            look = (name, base + ns, base + ne, g[7] or "target", base + im.start(6), base + pos)
        elif g[8]:  # d
            q = g[9]
            dgen = q[1:-1] if q[0] == '"' else q
            dspec = CLASSIC_DISPLACEMENTS.get(dgen)
            if dspec is None or (q[0] != '"' and dgen.startswith("FDDScript.")):
                return None
            vals = tuple(map(float, g[10].split()))
            if len(vals) != dspec.flat_count:
                return None
            dis.append((dgen, dspec.kind, vals, base + im.start(9), base + pos))
        else:  # va / vb
            v = float(g[12])
            if g[11] == "va":
                if va is not None:
                    return None
                va = v
            else:
                if vb is not None:
                    return None
                vb = v
    if _SPACE.match(items, pos) is None:
        return None
    return (
        sm.start() + sm.group(0).index("("),
        sm.end(),
        float(sm.group(1)),
        float(sm.group(2)),
        interp,
        position,
        look,
        tuple(dis),
        1.0 if va is None else va,
        1.0 if vb is None else vb,
    )


# --------------------------------------------------------------------------- building the IR fast

_new = object.__new__
_set_line = Pos.__dict__["line"].__set__
_set_char = Pos.__dict__["character"].__set__
_set_file = Span.__dict__["file"].__set__
_set_start = Span.__dict__["start"].__set__
_set_end = Span.__dict__["end"].__set__


def span(file: str, line: int, c0: int, c1: int) -> Span:
    """Span.of(file, line, c0, line, c1) without the dataclass __init__ (the hot loop of big scenes)."""
    a = _new(Pos)
    _set_line(a, line)
    _set_char(a, c0)
    b = _new(Pos)
    _set_line(b, line)
    _set_char(b, c1)
    s = _new(Span)
    _set_file(s, file)
    _set_start(s, a)
    _set_end(s, b)
    return s


def _make(cls: type, values: dict) -> Any:
    """A frozen IR dataclass built from all its field values, skipping the generated __init__."""
    o = _new(cls)
    o.__dict__.update(values)
    return o


def build_object(fl: FastLine, file: str, line: int, name: str) -> ir.Object:
    gen, gc, ge, kind, params, states, c0, c1 = fl
    if kind == "sphere":
        geometry: ir.Geometry = ir.Sphere(params[0])
    elif kind == "cylinder":
        geometry = ir.Cylinder(params[0], params[1])
    elif kind == "camera":
        geometry = ir.Camera(params[0], params[1])
    elif kind == "light":
        geometry = ir.Light()
    elif kind == "plane":
        geometry = ir.Plane()
    elif kind == "parabola":
        pts = params[1:]
        geometry = ir.ParabolaChain(pts, (1.0,) * (len(pts) - 1))
    else:
        geometry = ir.Key()
    track = []
    for col, end, ta, tb, interp, pos, look, dis, va, vb in states:
        position = None
        if pos is not None:
            if len(pos) == 3:
                position = _make(
                    ir.PointPosition, {"point": pos[0], "span": span(file, line, pos[1], pos[2])}
                )
            else:
                ref = _make(ir.Ref, {"name": pos[0], "span": span(file, line, pos[1], pos[2])})
                position = _make(ir.RefPosition, {"target": ref, "span": span(file, line, pos[3], pos[4])})
        look_at = None
        if look is not None:
            ref = _make(ir.Ref, {"name": look[0], "span": span(file, line, look[1], look[2])})
            look_at = _make(
                ir.LookAt, {"target": ref, "manner": look[3], "span": span(file, line, look[4], look[5])}
            )
        displacements = tuple(
            _make(
                ir.Displacement, {"kind": dk, "params": dp, "generator": dg, "span": span(file, line, dc, de)}
            )
            for dg, dk, dp, dc, de in dis
        )
        track.append(
            _make(
                ir.ATState,
                {
                    "ta": ta,
                    "tb": tb,
                    "interpolation": interp,
                    "position": position,
                    "look_at": look_at,
                    "displacements": displacements,
                    "va": va,
                    "vb": vb,
                    "span": span(file, line, col, end),
                },
            )
        )
    return _make(
        ir.Object,
        {
            "name": name,
            "geometry": geometry,
            "parent": None,
            "track": tuple(track),
            "surface": (),
            "generator": gen,
            "auto_named": True,
            "span": span(file, line, c0, c1),
            "name_span": span(file, line, gc, ge),
        },
    )
