"""Time-variate parameters (thesis §2.1, figure 2.2): a parameter track's value at an array of times.

A parameter track follows the AT tracks' state rule (fdd_engine.time.track): the last state whose
start is at or before t decides; inside [ta, tb] its value holds, after tb the value is interpolated
towards the next state with the first state's manner (C0 linear, C1 cubic Hermite) through the
same time warp va/vb (`interpolate.time_warp`) and the same Hermite basis (`interpolate.hermite`)
as transforms. Unlike an object's existence, a parameter has a value for all time: before the
first state the first value holds, after the last state the last.

The C1 end slopes are (2.12)-(2.16) for a value that is constant inside each state
(`fdd_lang.tracks.param_slopes`, which the checks read too). `effective_objects` turns an object
and its tracks into the `ir.Object` of each frame, so every consumer of `ObjectState.obj`
(renderers, Mitsuba, `fddc eval --json`) sees the values at t.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from fdd_engine.time.interpolate import hermite, time_warp
from fdd_engine.time.track import EvalError
from fdd_lang import ir, kinds
from fdd_lang.tracks import param_slopes, sorted_states

Array = NDArray[np.float64]

__all__ = ["UP", "ambient_values", "effective_objects", "param_values", "parameters_at", "track_of"]

#: The object parameter that sets the up-vector of look-at and derivative states (§2.2.5).
UP = "up"


def track_of(tracks: tuple[ir.ParamTrack, ...], param: str) -> ir.ParamTrack | None:
    """The track of `param`; None when there is none or it has no states (the plain value holds)."""
    for tr in tracks:
        if tr.param == param and tr.states:
            return tr
    return None


def param_values(track: ir.ParamTrack, t: Array) -> Array:
    """The track's value at each time of t (k,): shape (k,) for a number, (k, 3) for a vector."""
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    states = sorted_states(track)
    if not states:
        raise EvalError(f"the '{track.param}' track has no states")
    try:
        vals = np.array([np.atleast_1d(np.asarray(s.value, dtype=np.float64)) for s in states])
    except ValueError:
        raise EvalError(f"the '{track.param}' track mixes numbers and vectors") from None
    scalar = not isinstance(states[0].value, tuple)
    ta = np.array([s.ta for s in states])
    tb = np.array([s.tb for s in states])
    n = len(states)
    idx = np.searchsorted(ta, t, side="right") - 1
    held = np.maximum(idx, 0)  # before the first state: the first value holds
    out = vals[held].copy()
    between = (idx >= 0) & (idx < n - 1) & (t > tb[held])
    for i in sorted(set(idx[between].tolist())):  # not np.unique: it imports numpy.ma (~12 ms)
        m = between & (idx == i)
        out[m] = _between(states, vals, i, t[m])
    return out[:, 0] if scalar else out


def _between(states: list[ir.ParamState], vals: Array, i: int, t: Array) -> Array:
    """Interpolation from state i (at its end) to state i + 1 (at its start) at times t in the gap."""
    sa, sb = states[i], states[i + 1]
    v0, v1 = vals[i], vals[i + 1]
    gap = sb.ta - sa.tb
    s = time_warp(np.clip((t - sa.tb) / gap, 0.0, 1.0), sa.vb, sb.va)
    if sa.interpolation == "C0":
        return v0 + s[:, None] * (v1 - v0)
    if sa.interpolation != "C1":
        raise EvalError(f"unknown interpolation manner {sa.interpolation!r}")
    d0, d1 = param_slopes(states, vals, i)
    h00, h10, h01, h11 = hermite(s)
    return h00[:, None] * v0 + h10[:, None] * d0 + h01[:, None] * v1 + h11[:, None] * d1


def _py(v: Array) -> float | ir.Vec3:
    if v.ndim == 0:
        return float(v)
    return (float(v[0]), float(v[1]), float(v[2]))


def effective_objects(obj: ir.Object, t: Array) -> list[ir.Object]:
    """The object at each time of t: its geometry with every tracked parameter at its value there.
    An object without geometry tracks is itself at every time (so caches keyed by geometry hold)."""
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    kind = kinds.by_name(obj.geometry.kind)
    tracked = [(_field(obj, kind, tr.param), param_values(tr, t)) for tr in obj.param_tracks
               if tr.param != UP and tr.states]
    if not tracked:
        return [obj] * t.shape[0]
    names = [name for name, _ in tracked]
    # one Python value per time and parameter (a float, or a tuple for a vector), converted at once
    columns = [[tuple(row) for row in v.tolist()] if v.ndim == 2 else v.tolist() for _, v in tracked]
    made: dict[tuple, ir.Object] = {}  # times that share the values share the object (held states)
    # the constructors with every other field as it is (dataclasses.replace costs 5x more per frame)
    g_cls, g_fields = type(obj.geometry), _init_fields(obj.geometry)
    o_fields = _init_fields(obj)
    out = []
    for tk, values in zip(t.tolist(), zip(*columns, strict=True), strict=True):
        o = made.get(values)
        if o is None:
            g = g_cls(**{**g_fields, **dict(zip(names, values, strict=True))})
            if kind.check is not None:
                _refuse_invalid(obj, kind, g, tk)
            o = made[values] = ir.Object(**{**o_fields, "geometry": g})
        out.append(o)
    return out


def _refuse_invalid(obj: ir.Object, kind: kinds.Kind, g: ir.Geometry, t: float) -> None:
    """The kind's check across parameters (a torus's tube below its radius) at a time the tracks
    reach: the checker validates each track's values alone, so two tracks (or one against a plain
    value) can still meet an invalid pair in between. Refused with the track's place and the time."""
    assert kind.check is not None
    problems = kind.check(g, obj.name)
    if problems:
        code, message = problems[0]
        tr = next(tr for tr in obj.param_tracks if tr.param != UP and tr.states)
        at = tr.span.start
        raise EvalError(f"line {at.line + 1}, column {at.character + 1}: {code} {message} at t = {t:g} "
                        f"(the parameter tracks of '{obj.name}' reach it)")


def _init_fields(v: object) -> dict[str, object]:
    return {f.name: getattr(v, f.name) for f in dataclasses.fields(v) if f.init}  # type: ignore[arg-type]


def _field(obj: ir.Object, kind: kinds.Kind, word: str) -> str:
    """The geometry field a track drives; EvalError for one the checks reject (E207, E208)."""
    p = kinds.track_param(kind, word)
    if p is None or not p.varies or p.name in kinds.OBJECT_PARAMS:
        raise EvalError(f"object {obj.name!r}: a {kind.name} has no time-variate parameter '{word}'")
    return p.name


def ambient_values(scene: ir.Scene, t: Array, default: ir.Vec3) -> list[ir.Vec3]:
    """The scene's ambient light at each time of t: its track, else its setting, else `default`."""
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    tr = track_of(scene.settings.param_tracks, "ambient")
    if tr is None:
        a = scene.settings.ambient
        one = (float(a[0]), float(a[1]), float(a[2])) if a is not None else default
        return [one] * t.shape[0]
    v = param_values(tr, t)
    if v.ndim != 2:
        raise EvalError("the ambient track needs colours (r, g, b)")
    return [_py(row) for row in v]


def parameters_at(obj: ir.Object, t: float) -> dict[str, float | ir.Vec3]:
    """Every time-variate parameter of the object at t (its kind's and a tracked `up`), by name:
    what `fddc eval --json` reports."""
    tt = np.array([float(t)])
    g = effective_objects(obj, tt)[0].geometry
    kind = kinds.by_name(g.kind)
    out: dict[str, float | ir.Vec3] = {p.name: getattr(g, p.name) for p in kind.params if p.varies}
    up = track_of(obj.param_tracks, UP)
    if up is not None:
        out[UP] = _py(param_values(up, tt)[0])
    return out
