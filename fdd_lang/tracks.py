"""What a track means between two states, written once for the checks and the engine.

The engine (fdd_engine.time) evaluates tracks with numpy; the checks (fdd_lang.param_checks) must
know the values a parameter track takes between its states to find a radius that dips below 0 there.
Both read the pieces here, which work on plain floats and on numpy arrays alike:

    hermite(s)                  the four Hermite polynomials of (2.22)
    F                           the scale f of the directed-distance derivatives (2.14)-(2.15)
    param_slopes(states, i)     the C1 end slopes (per gap, i.e. Hermite tangents) from state i to i + 1
    cubic_extrema(v0, d0, v1, d1)   where in (0, 1) that Hermite cubic has its extrema
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from fdd_lang import ir

__all__ = ["F", "cubic_extrema", "hermite", "param_slopes", "sorted_states"]

#: Scale of the directed-distance derivative of zero-length states (2.14)-(2.15).
F = 1.0 / 5.0


def hermite(s: Any) -> tuple[Any, Any, Any, Any]:
    """The four Hermite polynomials of (2.22) at s (a float or an array): weights of f(0), f'(0),
    f(1), f'(1)."""
    s2 = s * s
    h01 = s2 * (3.0 - 2.0 * s)
    h11 = s2 * s - s2
    return 1.0 - h01, h11 - s2 + s, h01, h11


def sorted_states(track: ir.ParamTrack) -> list[ir.ParamState]:
    """A track's states in time order (equal keys keep text order, as AT tracks do)."""
    return sorted(track.states, key=lambda s: (s.ta, s.tb))


def param_slopes(states: Sequence[ir.ParamState], values: Sequence[Any], i: int) -> tuple[Any, Any]:
    """The Hermite tangents (slope times the gap) leaving state i and arriving at state i + 1 of a
    parameter track, whose value is constant inside each state: (2.12)/(2.13) give 0 for a state with
    a length; a zero-length state takes f times the directed distance to its neighbour, (2.14) for
    the leaving end and (2.15) for the arriving end (towards the state after it, rescaled to this
    gap); an arrival with neither leaves as it came (2.16). `values` are floats or arrays."""
    sa, sb = states[i], states[i + 1]
    v0, v1 = values[i], values[i + 1]
    gap = sb.ta - sa.tb
    d0 = (v0 - v0) if sa.tb != sa.ta else F * (v1 - v0)
    if sb.tb != sb.ta:
        d1 = v1 - v1
    elif i + 2 < len(states):
        gap2 = states[i + 2].ta - sb.tb
        d1 = F * (values[i + 2] - v1) * (gap / gap2) if gap2 > 0 else v1 - v1
    else:
        d1 = d0
    return d0, d1


def cubic_extrema(v0: float, d0: float, v1: float, d1: float) -> list[float]:
    """The s in (0, 1) where the Hermite cubic with these end values and tangents has a zero slope."""
    # p(s) = a s^3 + b s^2 + d0 s + v0 (the Hermite basis expanded); p'(s) = 3a s^2 + 2b s + d0
    a = 2.0 * v0 + d0 - 2.0 * v1 + d1
    b = -3.0 * v0 - 2.0 * d0 + 3.0 * v1 - d1
    qa, qb, qc = 3.0 * a, 2.0 * b, d0
    if abs(qa) < 1e-15:
        roots = [-qc / qb] if abs(qb) > 1e-15 else []
    else:
        disc = qb * qb - 4.0 * qa * qc
        if disc < 0:
            return []
        r = math.sqrt(disc)
        roots = [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)]
    return [s for s in roots if 0.0 < s < 1.0]
