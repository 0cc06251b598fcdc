"""Checks of parameter tracks (`radius { at 0: 1 at 5: 2 }`, `up { ... }`, `scene { ambient { ... } }`).

Called from fdd_lang.checks with the checker (per object, cached with the object's other checks;
the scene's tracks on every run), whose time and velocity rules it reuses (E301-E303,
E305, E405, W503 come from the same code as for AT tracks). Its own codes:

    E207  the kind (or the scene) has no such parameter
    E208  the parameter exists but cannot vary (a whole number or a point list: `Param.varies`)
    E209  a state's value has the wrong type (a vector for a radius, a number for a colour)
    E404/E405  a state's value fails the parameter's validator from the kind table
    E307  the value between two states fails the validator (a C1 radius that dips below 0)

Between states the check is exact for numbers and colours, whose validators are componentwise: the
value is checked at each component's extrema of the Hermite cubic (fdd_lang.tracks; C0 is linear,
so its ends are its extrema). A direction (`up`) is not componentwise - its length can vanish where
no component has an extremum, as from (1, 0, 0) to (-1, 0, 0) - so it is also checked at
`DIRECTION_SAMPLES` evenly spaced points of each gap. The time warp va/vb only reparametrises the
gap (monotonically, inside the range E305 enforces), so it changes when, not which, values are taken.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

from fdd_lang import ir, kinds
from fdd_lang.diagnostics import Related
from fdd_lang.expr import hint
from fdd_lang.span import Span
from fdd_lang.tracks import cubic_extrema, hermite, param_slopes, sorted_states

__all__ = ["DIRECTION_SAMPLES", "check_object_param_tracks", "check_scene_param_tracks"]

#: Points per gap at which a direction-valued track is checked between its states.
DIRECTION_SAMPLES = 64


class Checker(Protocol):
    """What these checks use of fdd_lang.checks' checker (named here so the two import one way)."""

    def err(self, code: str, message: str, where: tuple[Span, ...], related: Related = ()) -> None: ...

    def check_times(self, obj: ir.Object, states: Sequence[Any], what: str) -> None: ...

    def check_velocity(self, obj: ir.Object, st: Any) -> None: ...


def _num(x: float) -> str:
    return f"{x:g}"


def _show(v: Any) -> str:
    return "(" + ", ".join(_num(c) for c in v) + ")" if isinstance(v, tuple) else _num(v)


def check_object_param_tracks(c: Checker, obj: ir.Object, velocities: tuple[float, float]) -> None:
    """Every parameter track of `obj`; `velocities` is the range of va/vb the checker accepts
    (checks.VELOCITY_RANGE). It reads only `obj`, so the checker caches its results per object."""
    kind = kinds.by_name(obj.geometry.kind)
    for tr in obj.param_tracks:
        p = kinds.track_param(kind, tr.param)
        where = (tr.name_span, tr.span, obj.span)
        if p is None:
            names = [q.name for q in kind.params if q.varies] + list(kinds.OBJECT_PARAMS)
            c.err("E207", f"a {kind.name} has no parameter '{tr.param}'{hint(tr.param, names)} "
                  f"(its time-variate parameters: {', '.join(names)})", where)
        elif not p.varies:
            c.err("E208", f"the {kind.name} {p.what} is a {p.type} parameter and cannot vary over "
                  "time (tracks drive numbers and vectors)", where)
        else:
            _check_track(c, obj, tr, p, f"{p.what} of '{obj.name}'", velocities)


def check_scene_param_tracks(c: Checker, settings: ir.Settings, velocities: tuple[float, float]) -> None:
    """The scene settings' parameter tracks (`scene { ambient { ... } }`)."""
    if not settings.param_tracks:
        return
    owner = ir.Object("scene", ir.Key(), span=settings.span, name_span=settings.span)
    for tr in settings.param_tracks:
        sp = kinds.SCENE_PARAMS.get(tr.param)
        if sp is None:
            c.err("E207", f"the scene has no time-variate setting '{tr.param}' (it has: "
                  f"{', '.join(kinds.SCENE_PARAMS)})", (tr.name_span, tr.span, settings.span))
        else:
            _check_track(c, owner, tr, sp, f"scene {sp.what}", velocities)


def _check_track(c: Checker, obj: ir.Object, tr: ir.ParamTrack, p: kinds.Param, what: str,
                 velocities: tuple[float, float]) -> None:
    c.check_times(obj, tr.states, f"{tr.param} state")
    vector = p.type != "number"
    typed: list[ir.ParamState] = []
    lo, hi = velocities
    for st in tr.states:
        if not (lo <= st.va <= hi and lo <= st.vb <= hi):  # NaN fails every comparison
            c.check_velocity(obj, st)
        where = (st.span, tr.span, obj.span)
        v = st.value
        if isinstance(v, tuple) != vector or (vector and len(v) != 3):
            want = "a vector (x, y, z)" if vector else "a number"
            got = "a vector" if isinstance(v, tuple) else "a number"
            c.err("E209", f"{what} takes {want}, got {got}", where)
            continue
        typed.append(st)
        bad = p.validator(v) if p.validator is not None else None
        if bad is not None:
            c.err(bad[0], f"{what} {bad[1]} (at t = {_num(st.ta)})", where)
    if p.validator is None or len(typed) < 2:
        return
    states = sorted_states(ir.ParamTrack(tr.param, tuple(typed)))
    for i in range(len(states) - 1):
        bad_at = _between(states, i, p, vector)
        if bad_at is not None:
            s_value, problem = bad_at
            sa, sb = states[i], states[i + 1]
            fix = "add a state or use C0" if sa.interpolation == "C1" else "add a state between them"
            c.err("E307", f"{what} {problem} between the states at {_num(sa.tb)} and {_num(sb.ta)} "
                  f"({sa.interpolation} interpolation reaches {_show(s_value)}; {fix})",
                  (sb.span, tr.span, obj.span), ((sa.span, "the state the interpolation leaves"),))


def _between(states: list[ir.ParamState], i: int, p: kinds.Param, vector: bool) -> tuple[Any, str] | None:
    """(a value the gap after state i takes, what is wrong with it) or None when every value is valid."""
    sa, sb = states[i], states[i + 1]
    if sb.ta <= sa.tb:
        return None  # touching states: no time lies between them
    validate = p.validator
    assert validate is not None
    if sa.interpolation == "C0":  # linear: the ends are the extrema; only a direction can vanish
        if not vector or p.type == "color":
            return None
        samples = [k / DIRECTION_SAMPLES for k in range(1, DIRECTION_SAMPLES)]
        d0 = d1 = None
    else:
        vals: list[Any] = [s.value for s in states]
        comps = 3 if vector else 1

        def comp(v: Any, k: int) -> float:
            return v[k] if vector else v

        slopes = [param_slopes(states, [comp(v, k) for v in vals], i) for k in range(comps)]
        samples = sorted({s for k in range(comps)
                          for s in cubic_extrema(comp(sa.value, k), slopes[k][0], comp(sb.value, k),
                                                 slopes[k][1])})
        if vector and p.type != "color":
            samples += [k / DIRECTION_SAMPLES for k in range(1, DIRECTION_SAMPLES)]
        d0 = tuple(sl[0] for sl in slopes)
        d1 = tuple(sl[1] for sl in slopes)
    direction = vector and p.type != "color"
    scale = max(_length(sa.value), _length(sb.value)) if direction else 0.0
    for s in samples:
        v = _value(sa.value, sb.value, d0, d1, s, sa.interpolation, vector)
        bad = validate(v)
        if bad is not None:
            return v, bad[1]
        if direction and _length(v) <= _VANISHING * scale:
            return v, "passes through (0, 0, 0), where it has no direction"
    return None


#: A direction shorter than this fraction of its end values' length counts as vanished.
_VANISHING = 1e-9


def _length(v: Any) -> float:
    return float(sum(c * c for c in v)) ** 0.5


def _value(v0: Any, v1: Any, d0: tuple | None, d1: tuple | None, s: float, manner: str,
           vector: bool) -> Any:
    """The value at gap fraction s: linear for C0, the Hermite cubic (fdd_lang.tracks.hermite) for C1."""
    a0, a1 = (v0, v1) if vector else ((v0,), (v1,))
    if manner == "C0" or d0 is None or d1 is None:
        out = tuple(x + s * (y - x) for x, y in zip(a0, a1, strict=True))
    else:
        h00, h10, h01, h11 = hermite(s)
        out = tuple(h00 * x + h10 * dx + h01 * y + h11 * dy
                    for x, dx, y, dy in zip(a0, d0, a1, d1, strict=True))
    return out if vector else out[0]
