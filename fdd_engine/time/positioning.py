"""The space-time positioning algorithm (thesis §2.2.4, B.2.3.3-B.2.3.4), vectorised over time.

For one object and a sorted array of times it works in two passes, so that a whole film is a
handful of numpy calls per state instead of a recursion per frame:

1. `requests` classifies every time (before the track, inside state i = restore, after state i =
   interpolate), then closes over what those cases read: an interpolation reads restores of its
   two states at their borders and at the finite-difference samples (2.12)-(2.15); a state without
   a position reads the interpolation between its absolute bounds. The result lists, per state, the
   times at which that state must be restored, and, per object this one depends on, the times at
   which its world transform is needed.
2. `evaluate` restores each state once, at all its times together (states with a position first,
   then the others from the last backwards, since a state's absolute bounds and the "next" state
   of (2.15) lie after it), builds each interpolation's end poses once, and fills the frames.

Because every dependency is evaluated once over the union of the times anyone needs (see
`context.EvalContext`), a chain of objects positioned by one another costs linear, not
exponential, time in its depth.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.space import at
from fdd_engine.time import displacements
from fdd_engine.time import rotations as so3
from fdd_engine.time.interpolate import PairEnds, interpolate
from fdd_engine.time.restored import Restored
from fdd_engine.time.track import F, Pair, TrackPlan
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.time.context import EvalContext

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

#: Time step of the central difference that gives the trajectory direction of an object that is
#: not a curve (`l NAME derivative`).
DERIVATIVE_STEP = 1e-4
#: Below this length a look-at direction is undefined and the orientation is left as it was.
_DEGENERATE = 1e-12
#: Below this sine between the view direction and the up-vector, (2.17) is replaced (docs/engine.md).
_VERTICAL = 1e-6

__all__ = ["DERIVATIVE_STEP", "Requests", "evaluate", "requests", "target_basis"]


@dataclass
class Requests:
    """Phase 1 for one object: what to compute (per-state restore times) and what it reads.

    `u` is sorted, so the times of state i form one run: u[start:mid] restore it (inside
    [ta_i, tb_i]) and u[mid:end] interpolate after it; u[:start of state 0] lie before the track.
    """

    u: Array
    slices: list[tuple[int, int, int]]
    rtimes: dict[int, Array] = field(default_factory=dict)
    deps: dict[str, list[Array]] = field(default_factory=lambda: defaultdict(list))


def _uniq(parts: list[Array]) -> Array:
    # a single part is either a run of the sorted, unique u or built from a set: sorted already
    return np.unique(np.concatenate(parts)) if len(parts) > 1 else np.sort(parts[0])


def slices(plan: TrackPlan, u: Array) -> list[tuple[int, int, int]]:
    """Per state (start, mid, end) into sorted u; the same cases as `track.locate` (the last state
    with ta <= t decides; inside when t <= tb), found by three binary searches instead of per-time."""
    if len(plan) == 0:
        return []
    start = np.searchsorted(u, plan.ta, side="left")
    end = np.append(start[1:], u.shape[0])
    mid = np.clip(np.searchsorted(u, plan.tb, side="right"), start, end)
    return list(zip(start.tolist(), mid.tolist(), end.tolist(), strict=True))


def requests(ctx: EvalContext, name: str, u: Array) -> Requests:
    obj = ctx.obj(name)
    plan = ctx.plan(name)
    req = Requests(u, slices(plan, u))
    if obj.parent is not None:
        req.deps[obj.parent.name].append(u)
    if len(plan) == 0:
        return req
    n = len(plan)
    parts: dict[int, list[Array]] = defaultdict(list)
    gaps = []
    for i, (s, m, e) in enumerate(req.slices):
        if m > s:
            parts[i].append(u[s:m])
        if e > m:
            gaps.append(i)
    aux: dict[int, set[float]] = defaultdict(set)
    seen: set[Pair] = set()
    queue: list[Pair] = []

    def add_pair(p: Pair) -> None:
        if p not in seen:
            seen.add(p)
            queue.append(p)

    def need_state(i: int) -> None:
        if not plan.positioned[i]:
            p = plan.abs_pair(i)
            if p is not None:
                add_pair(p)

    for i in list(parts):
        need_state(i)
    for i in gaps:
        add_pair(Pair(i, i + 1 if i + 1 < n else None))
    while queue:
        for i, t in plan.pair_restores(queue.pop()):
            if t not in aux[i]:
                aux[i].add(t)
                need_state(i)
    for i, ts in aux.items():
        parts[i].append(np.fromiter(ts, dtype=np.float64, count=len(ts)))
    for i, p in parts.items():
        rt = _uniq(p)
        req.rtimes[i] = rt
        _state_deps(ctx, obj, plan.states[i], rt, req.deps)
    return req


def _state_deps(ctx: EvalContext, obj: ir.Object, st: ir.ATState, t: Array,
                deps: dict[str, list[Array]]) -> None:
    frame_needed = False
    if isinstance(st.position, ir.RefPosition):
        deps[st.position.target.name].append(t)
        frame_needed = True
    if st.look_at is not None:
        target = st.look_at.target.name
        deps[target].append(t)
        if st.look_at.manner == "derivative" and not ctx.obj(target).is_path:
            deps[target].extend((t - DERIVATIVE_STEP, t + DERIVATIVE_STEP))
        frame_needed = True
    if frame_needed and obj.parent is not None:
        deps[obj.parent.name].append(t)


# --------------------------------------------------------------------------- phase 2


class _ObjectEval:
    def __init__(self, ctx: EvalContext, name: str, req: Requests) -> None:
        self.ctx = ctx
        self.obj = ctx.obj(name)
        self.plan: TrackPlan = ctx.plan(name)
        self.req = req
        self.parent = self.obj.parent.name if self.obj.parent is not None else None
        self.restored: dict[int, Restored] = {}
        self.ends: dict[Pair, tuple[PairEnds, bool]] = {}

    # ----------------------------------------------------------------- helpers

    def frame(self, t: Array) -> tuple[Array | None, Mask]:
        """The inverse of the parent's world transform at t (None: the world itself) and whether
        the parent exists."""
        if self.parent is None:
            return None, np.ones(t.shape, dtype=bool)
        pw, pe = self.ctx.lookup(self.parent, t)
        return at.invert(pw), pe

    # ----------------------------------------------------------------- restore R(s, t)

    def restore(self, i: int, t: Array) -> Restored:
        st = self.plan.states[i]
        n = t.shape[0]
        ex = np.ones(n, dtype=bool)
        inv_pw: Array | None = None
        if isinstance(st.position, ir.RefPosition) or st.look_at is not None:
            inv_pw, pe = self.frame(t)
            ex &= pe
        pos = st.position
        if isinstance(pos, ir.PointPosition):
            m = at.translation(np.broadcast_to(np.asarray(pos.point, dtype=np.float64), (n, 3)))
        elif isinstance(pos, ir.RefPosition):
            m, e = self._referenced(st, pos.target.name, t, inv_pw)
            ex &= e
        else:
            m, e = self._between_bounds(i, t)
            ex &= e
        d = displacements.stack(st, t)
        if d is not None:
            m = m @ d
        if st.look_at is not None:
            m, e = self._look_at(st, t, m, inv_pw)
            ex &= e
        return Restored(t, m, ex)

    def _referenced(self, st: ir.ATState, target: str, t: Array,
                    inv_pw: Array | None) -> tuple[Array, Mask]:
        yw, ye = self.ctx.lookup(target, t)
        tobj = self.ctx.obj(target)
        if tobj.kind == "key":  # a key lends its whole frame, orientation included
            m = yw if inv_pw is None else inv_pw @ yw
            return m.copy(), ye
        path = self.ctx.path(target)
        if path is not None:
            local = np.asarray(path.point(displacements.state_fraction(st, t)), dtype=np.float64)
            p = np.einsum("nij,nj->ni", yw[:, :3, :3], local) + yw[:, :3, 3]
        else:
            p = yw[:, :3, 3]
        if inv_pw is not None:
            p = np.einsum("nij,nj->ni", inv_pw[:, :3, :3], p) + inv_pw[:, :3, 3]
        return at.translation(p), ye

    def _between_bounds(self, i: int, t: Array) -> tuple[Array, Mask]:
        p = self.plan.abs_pair(i)
        n = t.shape[0]
        if p is None:
            return at.identity(n), np.ones(n, dtype=bool)
        if p.b is None:
            m, e = self.restored[p.a].one(float(self.plan.tb[p.a]))
            return np.broadcast_to(m, (n, 4, 4)).copy(), np.full(n, e)
        ends, e = self.pair_ends(p)
        return interpolate(ends, t), np.full(n, e)

    def _look_at(self, st: ir.ATState, t: Array, m: Array, inv_pw: Array | None) -> tuple[Array, Mask]:
        la = st.look_at
        assert la is not None
        target = la.target.name
        yw, ye = self.ctx.lookup(target, t)
        if la.manner == "target":
            d = yw[:, :3, 3]
            if inv_pw is not None:
                d = np.einsum("nij,nj->ni", inv_pw[:, :3, :3], d) + inv_pw[:, :3, 3]
            d = d - m[:, :3, 3]
        else:
            path = self.ctx.path(target)
            if path is not None:
                local = np.asarray(path.derivative(displacements.state_fraction(st, t)), dtype=np.float64)
                d = np.einsum("nij,nj->ni", yw[:, :3, :3], local)
            else:
                wp, ep = self.ctx.lookup(target, t + DERIVATIVE_STEP)
                wm, em = self.ctx.lookup(target, t - DERIVATIVE_STEP)
                scale = np.where(ep & em, 1.0 / (2 * DERIVATIVE_STEP), 0.0)
                d = (wp[:, :3, 3] - wm[:, :3, 3]) * scale[:, None]
            if inv_pw is not None:
                d = np.einsum("nij,nj->ni", inv_pw[:, :3, :3], d)
        norm = np.linalg.norm(d, axis=-1)
        ok = norm > _DEGENERATE
        b0 = d / np.where(ok, norm, 1.0)[:, None]
        basis = target_basis(b0)
        out = m.copy()
        out[:, :3, :3] = np.where(ok[:, None, None], basis, m[:, :3, :3])
        return out, ye

    # ----------------------------------------------------------------- interpolation I(sa, sb, t)

    def pair_ends(self, p: Pair) -> tuple[PairEnds, bool]:
        cached = self.ends.get(p)
        if cached is not None:
            return cached
        assert p.b is not None
        plan, a, b = self.plan, p.a, p.b
        sa, sb = plan.states[a], plan.states[b]
        t0, t1 = float(plan.tb[a]), float(plan.ta[b])
        gap = t1 - t0
        m0, e0 = self.restored[a].one(t0)
        m1, e1 = self.restored[b].one(t1)
        p0, r0, p1, r1 = m0[:3, 3], m0[:3, :3], m1[:3, 3], m1[:3, :3]
        chord_w = so3.log1(r0.T @ r1)

        v0 = w0 = None
        if sa.tb != sa.ta:  # (2.12): backward difference inside sa
            ts = plan.sample_before_end(a)
            ms, es = self.restored[a].one(ts)
            h = t0 - ts
            if es and h > 0:
                v0 = (p0 - ms[:3, 3]) / h
                w0 = so3.log1(ms[:3, :3].T @ r0) / h
        if v0 is None or w0 is None:  # (2.14): a fraction of the directed distance to b
            k = F / gap if gap > 0 else 0.0
            v0, w0 = k * (p1 - p0), k * chord_w

        v1 = w1 = None
        if sb.tb != sb.ta:  # (2.13): forward difference inside sb
            ts = plan.sample_after_start(b)
            ms, es = self.restored[b].one(ts)
            h = ts - t1
            if es and h > 0:
                v1 = (ms[:3, 3] - p1) / h
                w1 = so3.log1(r1.T @ ms[:3, :3]) / h
        elif b + 1 < len(plan):  # (2.15): a fraction of the directed distance to the state after b
            gap2 = float(plan.ta[b + 1] - plan.tb[b])
            mn, en = self.restored[b + 1].one(float(plan.ta[b + 1]))
            k = F / gap2 if (gap2 > 0 and en) else 0.0
            v1, w1 = k * (mn[:3, 3] - p1), k * so3.log1(r1.T @ mn[:3, :3])
        if v1 is None or w1 is None:  # (2.16): leave as we arrived
            v1, w1 = v0, w0
        ends = PairEnds(t0, t1, p0, r0, p1, r1, v0, w0, v1, w1, sa.interpolation, sa.vb, sb.va)
        out = (ends, e0 and e1)
        self.ends[p] = out
        return out

    # ----------------------------------------------------------------- whole object

    def run(self) -> tuple[Array, Mask]:
        req, plan = self.req, self.plan
        u = req.u
        n = u.shape[0]
        local = np.zeros((n, 4, 4))
        local[:, 0, 0] = local[:, 1, 1] = local[:, 2, 2] = local[:, 3, 3] = 1.0
        lex = np.zeros(n, dtype=bool)
        if len(plan) == 0:  # no track: the object rests at its parent's origin for ever
            lex[:] = True
        else:
            order = [i for i in req.rtimes if plan.positioned[i]]
            order += sorted((i for i in req.rtimes if not plan.positioned[i]), reverse=True)
            for i in order:
                self.restored[i] = self.restore(i, req.rtimes[i])
            for i, (s, mid, e) in enumerate(req.slices):
                if mid > s:
                    local[s:mid], lex[s:mid] = self.restored[i].at(u[s:mid])
                if e > mid:
                    if i + 1 >= len(plan):  # after the last state: hold its end (frozen at tb)
                        m, ok = self.restored[i].one(float(plan.tb[i]))
                        local[mid:e], lex[mid:e] = m, ok
                    else:
                        ends, ok = self.pair_ends(Pair(i, i + 1))
                        interpolate(ends, u[mid:e], out=local[mid:e])
                        lex[mid:e] = ok
        if self.parent is None:
            world, ex = local, lex
        else:
            pw, pe = self.ctx.lookup(self.parent, u)
            world, ex = pw @ local, lex & pe
        if not ex.all():  # a non-existing object reports the identity, never a half-computed frame
            world[~ex] = np.eye(4)
        return world, ex


def evaluate(ctx: EvalContext, name: str, req: Requests) -> tuple[Array, Mask]:
    """World transforms (N, 4, 4) and existence (N,) of `name` at req.u."""
    return _ObjectEval(ctx, name, req).run()


def target_basis(b0: Array) -> Array:
    """Orthonormal bases (N, 3, 3) with B[0] = b0 (unit) and B[2] as close to +z as possible
    (2.17)-(2.18). A vertical b0 leaves (2.17) undefined; then B[2] is taken from the parent's -x
    axis when looking up and +x when looking down (so that tilting a camera along +x up to the
    vertical is continuous)."""
    up = np.array([0.0, 0.0, 1.0])
    b2 = up - b0[:, 2:3] * b0
    n2 = np.linalg.norm(b2, axis=-1)
    vertical = n2 < _VERTICAL
    if np.any(vertical):
        sign = np.where(b0[:, 2] >= 0, 1.0, -1.0)
        ref = np.zeros_like(b0)
        ref[:, 0] = -sign
        alt = ref - np.sum(ref * b0, axis=-1, keepdims=True) * b0
        alt /= np.linalg.norm(alt, axis=-1, keepdims=True)
        b2 = np.where(vertical[:, None], alt, b2 / np.where(vertical, 1.0, n2)[:, None])
    else:
        b2 = b2 / n2[:, None]
    b1 = np.cross(b2, b0)
    return np.stack([b0, b1, b2], axis=-1)
