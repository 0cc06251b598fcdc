"""The parser's one fast path: a classic `NEW` statement alone on its line, read with regular expressions.

Large generated scenes are thousands of such lines. `classic_line(line)` reads one with a few
regular-expression matches instead of tokens and Lark, and gives the `syntax.ClassicNew` node
the Lark path gives for the same text (built with the same constructors); lowering then treats
it like any other classic statement. It accepts only what the grammar accepts without a syntax
error, and says None to anything else (a comment, a `~`, non-ASCII text, a reserved word as a
name, anything it does not recognise): those lines take the general path. Whether the generator,
the parameter counts or the interpolation are right is lowering's business, as on the Lark path.

It is called in one place, the line cache of fdd_lang.lexer; a fast line followed by a
continuation line is re-scanned as tokens there. tests/test_parser_fastpath.py generates
statements from the kind table and checks that both paths give the same nodes, IR, spans and
diagnostics.
"""

from __future__ import annotations

import re

from fdd_lang import syntax as S
from fdd_lang.keywords import CLASSIC_RESERVED, HEADER_PREFIX

_N = r"[-+]?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?(?=[\s()]|$)"
_W = r"(?=[\s()]|$)"
_NAME = r"[A-Za-z_][A-Za-z0-9_]*" + _W
_GEN = r'"[^"\n]*"|[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)+' + _W
_HEAD = re.compile(rf"\s*(NEW)\s+({_GEN})")
_PARAM = re.compile(rf"\s+({_N})|\s*(\()([^()]*)(\))")
_T = re.compile(rf"\s*(t){_W}")
_STATE = re.compile(rf"\s*(\()\s*({_N})\s+({_N})\s+(C[0-9]+){_W}([^()]*)(\))")
_ITEM = re.compile(
    rf"\s+(?:(p)\s+(?:({_N})\s+({_N})\s+({_N})|({_NAME}))"
    rf"|(l)\s+({_NAME})(?:\s+(target|derivative){_W})?"
    rf"|(d)\s+({_GEN})((?:\s+{_N})*)"
    rf"|(va|vb)\s+({_N}))"
)
_NUMBER = re.compile(rf"\s+({_N})")
_GROUP_NUMBER = re.compile(r"\s*(\S+)")
_NUM_ONLY = re.compile(r"[-+]?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?\Z")
_SPACE = re.compile(r"\s*\Z")
_INTERP = re.compile(r"C[0-9]+\Z")
_Num = S.Num


def _bad_name(name: str) -> bool:
    return name in CLASSIC_RESERVED or _INTERP.match(name) is not None


def _num(m: re.Match, g: int) -> S.Num:
    s, e = m.span(g)
    return _Num(float(m.group(g)), (0, s, 0, e))


def _generator(m: re.Match, g: int) -> tuple[str, tuple[int, int, int, int]] | None:
    text = m.group(g)
    s, e = m.span(g)
    if text[0] == '"':
        return text[1:-1], (0, s, 0, e)
    if text.startswith(HEADER_PREFIX):
        return None  # a header token, not a generator
    return text, (0, s, 0, e)


def classic_line(line: str, states_seen: dict | None = None) -> S.ClassicNew | None:
    """The syntax node of a line that is one well-formed classic statement, or None (the general path).

    `states_seen`, when given, maps (column, text) of the states read so far to their nodes: a
    state's node depends on nothing else (its spans are relative to the statement's line), and
    generated scenes repeat states a lot, so identical states share one immutable node and are
    read once. The caller keeps it for one scan of a file.
    """
    if not line.isascii() or "#" in line or "*" in line or "~" in line:
        return None
    m = _HEAD.match(line)
    if m is None:
        return None
    gen = _generator(m, 2)
    if gen is None:
        return None
    pos = m.end()
    params: list[S.ClassicParam] = []
    while True:
        pm = _PARAM.match(line, pos)
        if pm is None:
            break
        pos = pm.end()
        if pm.group(1) is not None:
            n = _num(pm, 1)
            params.append(S.ClassicParam((n,), False, n.span))
            continue
        nums = []
        for gm in _GROUP_NUMBER.finditer(line, pm.start(3), pm.end(3)):
            if _NUM_ONLY.match(gm.group(1)) is None:
                return None
            nums.append(_num(gm, 1))
        params.append(S.ClassicParam(tuple(nums), True, (0, pm.start(2), 0, pm.end(4))))
    tm = _T.match(line, pos)
    if tm is None:
        return None
    pos = end = tm.end()
    states: list[S.State] = []
    match = _STATE.match
    memo = states_seen if states_seen is not None else {}
    while True:
        sm = match(line, pos)
        if sm is None:
            break
        key = (sm.start(1), sm.group(0))
        st = memo.get(key)
        if st is None:
            st = _state(line, sm)
            if st is None:
                return None
            memo[key] = st
        states.append(st)
        pos = end = sm.end()
    if _SPACE.match(line, pos) is None:
        return None
    return S.ClassicNew(gen[0], gen[1], tuple(params), tuple(states), (0, m.start(1), 0, end))


def _state(line: str, sm: re.Match) -> S.State | None:
    Num = _Num
    s4, e4 = sm.span(4)
    items: list = [S.InterpItem(sm.group(4), (0, s4, 0, e4))]
    pos, stop = sm.span(5)
    for im in _ITEM.finditer(line, pos, stop):
        if im.start() != pos:
            return None
        pos = im.end()
        g = im.groups()
        if g[0]:  # p
            if g[1] is not None:
                s2, e2 = im.span(2)
                s3, e3 = im.span(3)
                s4, e4 = im.span(4)
                vsp = (0, s2, 0, e4)
                vec = S.Vector(
                    (Num(float(g[1]), (0, s2, 0, e2)), Num(float(g[2]), (0, s3, 0, e3)),
                     Num(float(g[3]), (0, s4, 0, e4))),
                    vsp,
                )
                items.append(S.PosItem(vec, (0, im.start(1), 0, e4)))
            else:
                if _bad_name(g[4]):
                    return None
                s5, e5 = im.span(5)
                items.append(S.RefPosItem(g[4], (0, s5, 0, e5), (0, im.start(1), 0, e5)))
        elif g[5]:  # l
            if _bad_name(g[6]):
                return None
            s7, e7 = im.span(7)
            items.append(S.LookItem(g[6], (0, s7, 0, e7), g[7] or "target", (0, im.start(6), 0, pos)))
        elif g[8]:  # d
            dgen = _generator(im, 10)
            if dgen is None:
                return None
            args = tuple(_num(nm, 1) for nm in _NUMBER.finditer(line, *im.span(11)))
            items.append(S.DisItem(dgen[0], dgen[1], args, (0, im.start(9), 0, pos), True))
        else:  # va / vb
            v = _num(im, 13)
            items.append(S.VelocityItem(g[11], v, (0, im.start(12), 0, v.span[3])))
    if _SPACE.match(line, pos, stop) is None:
        return None
    return S.State(_num(sm, 2), _num(sm, 3), tuple(items), (0, sm.start(1), 0, sm.end(6)))
