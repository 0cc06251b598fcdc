"""Space curves that objects can follow: Hermite chains, clamped B-splines and parabola chains.

Every path is parametrised by u in [0, 1] (the time layer maps a state's interval [ta, tb] onto it
as u = (t - ta) / (tb - ta)); u outside [0, 1] is clamped so that an object rests at the ends.
Points come back in the curve's own CS. All evaluation is vectorised over u: one numpy pass per
call, no Python loop over samples. Formulas and the choices made where the thesis is loose are in
docs/space.md.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fdd_lang import ir

Array = NDArray[np.float64]

#: Gravity of the parabola chain (thesis 3.5), in the curve's CS, z up.
G = np.array([0.0, 0.0, -9.81])

__all__ = [
    "G",
    "BSplinePath",
    "HermitePath",
    "ParabolaPath",
    "Path",
    "bspline_basis",
    "bspline_basis_all",
    "hermite_basis",
    "hermite_basis_derivative",
    "path_for",
    "sample",
    "uniform_clamped_knots",
]


@runtime_checkable
class Path(Protocol):
    """What the time layer needs from a curve."""

    def point(self, u: ArrayLike) -> Array:
        """Positions (..., 3) at parameters u (...,), clamped to [0, 1]."""
        ...

    def derivative(self, u: ArrayLike) -> Array:
        """d point / du (..., 3); at a clamped parameter it is the end derivative."""
        ...


# --------------------------------------------------------------------------- helpers


def _points(points: object, what: str, minimum: int) -> Array:
    a = np.asarray(points, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{what} must be a sequence of 3-vectors, got shape {a.shape}")
    if a.shape[0] < minimum:
        raise ValueError(f"{what} needs at least {minimum} point(s), got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be finite numbers")
    return a


def _params(u: ArrayLike) -> tuple[Array, tuple[int, ...]]:
    a = np.asarray(u, dtype=np.float64)
    return np.clip(a.reshape(-1), 0.0, 1.0), a.shape


def _segments(u: Array, m: int) -> tuple[NDArray[np.intp], Array]:
    """Split clamped u uniformly over m segments: (segment index, local parameter in [0, 1])."""
    x = u * m
    seg = np.minimum(np.floor(x).astype(np.intp), m - 1)
    return seg, x - seg


# --------------------------------------------------------------------------- Hermite


def hermite_basis(s: ArrayLike) -> Array:
    """The Hermite polynomials of (2.22) at s: columns [h00, h10, h01, h11] weighting
    f(0), f'(0), f(1), f'(1)."""
    t = np.asarray(s, dtype=np.float64)
    t2 = t * t
    t3 = t2 * t
    return np.stack([2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2], axis=-1)


def hermite_basis_derivative(s: ArrayLike) -> Array:
    """d/ds of `hermite_basis`, same column order."""
    t = np.asarray(s, dtype=np.float64)
    t2 = t * t
    return np.stack([6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t], axis=-1)


class HermitePath:
    """C1 chain of cubic Hermite segments, one per consecutive pair of points.

    u is split uniformly over the segments: segment i covers [i/m, (i+1)/m] with local s = m u - i.
    Tangents are derivatives with respect to the local s (per-segment units), so d/du = m d/ds.
    """

    def __init__(self, points: ArrayLike, tangents: ArrayLike) -> None:
        self.points = _points(points, "Hermite curve points", 1)
        self.tangents = _points(tangents, "Hermite curve tangents", 1)
        if self.tangents.shape != self.points.shape:
            raise ValueError(
                f"Hermite curve needs one tangent per point: {len(self.points)} points, "
                f"{len(self.tangents)} tangents"
            )
        self.segments = max(len(self.points) - 1, 0)

    @classmethod
    def from_ir(cls, curve: ir.HermiteCurve) -> HermitePath:
        return cls(curve.points, curve.tangents)

    def _eval(self, u: ArrayLike, derivative: bool) -> Array:
        uc, shape = _params(u)
        if self.segments == 0:  # a single point: the object rests there
            out = np.zeros((uc.size, 3)) if derivative else np.repeat(self.points, uc.size, axis=0)
            return out.reshape(*shape, 3)
        seg, s = _segments(uc, self.segments)
        h = hermite_basis_derivative(s) * self.segments if derivative else hermite_basis(s)
        p, t = self.points, self.tangents
        out = h[:, 0:1] * p[seg] + h[:, 1:2] * t[seg] + h[:, 2:3] * p[seg + 1] + h[:, 3:4] * t[seg + 1]
        return out.reshape(*shape, 3)

    def point(self, u: ArrayLike) -> Array:
        return self._eval(u, derivative=False)

    def derivative(self, u: ArrayLike) -> Array:
        return self._eval(u, derivative=True)


# --------------------------------------------------------------------------- B-spline


def uniform_clamped_knots(degree: int, controls: int) -> Array:
    """Uniform endpoint-interpolating knot vector on [0, 1] (the thesis's UEIK): degree + 1 zeros,
    evenly spaced interior knots, degree + 1 ones; controls + degree + 1 knots in all."""
    if degree < 0:
        raise ValueError(f"B-spline degree must be >= 0, got {degree}")
    if controls < degree + 1:
        raise ValueError(
            f"a degree-{degree} B-spline needs at least {degree + 1} control points, got {controls}"
        )
    spans = controls - degree
    interior = np.arange(1, spans) / spans
    return np.concatenate([np.zeros(degree + 1), interior, np.ones(degree + 1)])


def bspline_basis_all(n: int, t: ArrayLike, knots: ArrayLike) -> Array:
    """All B-spline bases of degree n at t (vectorised Cox-de Boor): shape (len(t), len(knots)-n-1).

    Spans are half-open [u_i, u_{i+1}) except that t equal to the last knot belongs to the last
    non-empty span (the thesis's ``t = 1`` case), so the bases sum to 1 on the whole closed range.
    Terms whose knot difference is 0 are dropped (0/0 := 0), as in B.1.2.
    """
    u = np.asarray(knots, dtype=np.float64)
    tt = np.asarray(t, dtype=np.float64).reshape(-1)
    if u.ndim != 1 or len(u) < n + 2:
        raise ValueError(f"need at least {n + 2} knots for degree {n}, got {u.size}")
    if np.any(np.diff(u) < 0):
        raise ValueError("knot vector must be non-decreasing")
    tc = tt[:, None]
    nb = (tc >= u[None, :-1]) & (tc < u[None, 1:])
    nonempty = np.nonzero(u[1:] > u[:-1])[0]
    if nonempty.size:
        last = nonempty[-1]
        nb[:, last] |= tt == u[last + 1]
    b = nb.astype(np.float64)
    for d in range(1, n + 1):
        k = len(u) - d - 1
        left_den = u[d : d + k] - u[:k]
        right_den = u[d + 1 : d + 1 + k] - u[1 : 1 + k]
        with np.errstate(divide="ignore", invalid="ignore"):
            left = np.where(left_den > 0, (tc - u[:k]) / left_den, 0.0)
            right = np.where(right_den > 0, (u[d + 1 : d + 1 + k] - tc) / right_den, 0.0)
        b = left * b[:, :k] + right * b[:, 1 : k + 1]
    return b


def bspline_basis(i: int, n: int, t: ArrayLike, knots: ArrayLike) -> Array | float:
    """N(i, n, t) of B.1.2: the i-th base of degree n; a float for scalar t, else an array like t."""
    u = np.asarray(knots, dtype=np.float64)
    count = len(u) - n - 1
    if not 0 <= i < count:
        raise ValueError(f"basis index {i} out of range 0..{count - 1} for degree {n} and {len(u)} knots")
    ta = np.asarray(t, dtype=np.float64)
    v = bspline_basis_all(n, ta, u)[:, i].reshape(ta.shape)
    return float(v) if v.ndim == 0 else v


class BSplinePath:
    """B-spline of the requested degree over its control points with a uniform clamped knot vector,
    so it starts at the first and ends at the last control point.

    With fewer than degree + 1 points the degree is lowered to len(points) - 1 (a 2-point spline is
    the segment between them) rather than refused; `degree` holds the degree actually used.
    """

    def __init__(self, points: ArrayLike, degree: int = 3) -> None:
        self.points = _points(points, "B-spline control points", 1)
        if degree < 1:
            raise ValueError(f"B-spline degree must be >= 1, got {degree}")
        self.requested_degree = degree
        self.degree = min(degree, len(self.points) - 1)
        self.knots = uniform_clamped_knots(self.degree, len(self.points))
        p = self.degree
        if p >= 1:
            den = self.knots[p + 1 : p + 1 + len(self.points) - 1] - self.knots[1 : len(self.points)]
            self._dpoints = p * np.diff(self.points, axis=0) / den[:, None]
        else:
            self._dpoints = np.zeros((0, 3))

    @classmethod
    def from_ir(cls, curve: ir.BSplineCurve) -> BSplinePath:
        return cls(curve.points, curve.degree)

    def point(self, u: ArrayLike) -> Array:
        uc, shape = _params(u)
        return _bspline_eval(self.degree, uc, self.knots, self.points).reshape(*shape, 3)

    def derivative(self, u: ArrayLike) -> Array:
        """The derivative is the degree-(p-1) spline over p (P[i+1]-P[i]) / (u[i+p+1]-u[i+1])."""
        uc, shape = _params(u)
        if self.degree == 0:
            return np.zeros((*shape, 3))
        return _bspline_eval(self.degree - 1, uc, self.knots[1:-1], self._dpoints).reshape(*shape, 3)


def _bspline_eval(p: int, t: Array, knots: Array, ctrl: Array) -> Array:
    """Curve points from only the p + 1 bases that are non-zero in each sample's knot span
    (the triangular Cox-de Boor scheme), vectorised over samples: O(N p^2) instead of building the
    full (N, controls) table of `bspline_basis_all`."""
    n = len(ctrl)
    k = np.clip(np.searchsorted(knots, t, side="right") - 1, p, n - 1)
    nb = np.zeros((len(t), p + 1))
    nb[:, 0] = 1.0
    left = np.empty((len(t), p + 1))
    right = np.empty((len(t), p + 1))
    for j in range(1, p + 1):
        left[:, j] = t - knots[k + 1 - j]
        right[:, j] = knots[k + j] - t
        saved = np.zeros(len(t))
        for r in range(j):
            temp = nb[:, r] / (right[:, r + 1] + left[:, j - r])
            nb[:, r] = saved + right[:, r + 1] * temp
            saved = left[:, j - r] * temp
        nb[:, j] = saved
    idx = (k - p)[:, None] + np.arange(p + 1)[None, :]
    return np.einsum("nr,nrc->nc", nb, ctrl[idx])


# --------------------------------------------------------------------------- parabola chain


class ParabolaPath:
    """Chain of projectile arcs: arc i leaves points[i] and reaches points[i+1] after times[i] s.

    p_i(tau) = s_i + tau v0_i + G tau^2 / 2 with v0_i = (s_{i+1} - s_i) / T_i - G T_i / 2, so the
    horizontal velocity is constant per arc and the vertical motion is free fall under G. The
    parameter maps to chain time tau_total = u * sum(T) (thesis 3.6). The thesis's Table 3.1 and
    (3.8) drop the 1/2 (they describe a fall under 2G that still hits the tips); we keep the
    physical form so that arcs look like real throws at the stated times.
    """

    def __init__(self, points: ArrayLike, times: ArrayLike) -> None:
        self.points = _points(points, "parabola chain points", 2)
        self.times = np.asarray(times, dtype=np.float64).reshape(-1)
        arcs = len(self.points) - 1
        if self.times.size != arcs:
            raise ValueError(
                f"parabola chain needs one throw time per arc: {len(self.points)} points make {arcs} "
                f"arc(s), got {self.times.size} time(s)"
            )
        if not np.all(np.isfinite(self.times)) or np.any(self.times <= 0):
            raise ValueError("parabola chain throw times must be positive seconds")
        self.total_time = float(self.times.sum())
        #: chain time at which each arc starts (len arcs + 1, last = total_time)
        self.starts = np.concatenate([[0.0], np.cumsum(self.times)])
        t = self.times[:, None]
        self.v0 = np.diff(self.points, axis=0) / t - 0.5 * G * t

    @classmethod
    def from_ir(cls, curve: ir.ParabolaChain) -> ParabolaPath:
        return cls(curve.points, curve.times)

    def _locate(self, u: ArrayLike) -> tuple[NDArray[np.intp], Array, tuple[int, ...]]:
        uc, shape = _params(u)
        tau_total = uc * self.total_time
        arc = np.searchsorted(self.starts, tau_total, side="right") - 1
        arc = np.clip(arc, 0, len(self.times) - 1)
        tau = np.clip(tau_total - self.starts[arc], 0.0, self.times[arc])
        return arc, tau, shape

    def point(self, u: ArrayLike) -> Array:
        arc, tau, shape = self._locate(u)
        tc = tau[:, None]
        out = self.points[arc] + tc * self.v0[arc] + 0.5 * G * tc * tc
        return out.reshape(*shape, 3)

    def derivative(self, u: ArrayLike) -> Array:
        """d/du = (v0 + G tau) * sum(T): the velocity scaled by the chain's duration."""
        arc, tau, shape = self._locate(u)
        out = (self.v0[arc] + G * tau[:, None]) * self.total_time
        return out.reshape(*shape, 3)

    def velocity(self, u: ArrayLike) -> Array:
        """Physical velocity dp/dtau (m/s in chain time), for callers that want it."""
        return self.derivative(u) / self.total_time


# --------------------------------------------------------------------------- dispatch


def path_for(geometry: ir.Geometry) -> Path | None:
    """The path a geometry describes, or None for geometry that is not a curve (spheres, keys, ...)."""
    if isinstance(geometry, ir.HermiteCurve):
        return HermitePath.from_ir(geometry)
    if isinstance(geometry, ir.BSplineCurve):
        return BSplinePath.from_ir(geometry)
    if isinstance(geometry, ir.ParabolaChain):
        return ParabolaPath.from_ir(geometry)
    return None


def sample(path: Path, n: int) -> Array:
    """n points evenly spaced in u, ends included: the polyline a wireframe draws."""
    if n < 2:
        raise ValueError(f"sample needs n >= 2, got {n}")
    return np.asarray(path.point(np.linspace(0.0, 1.0, n)), dtype=np.float64)
