"""The space-time positioning algorithm (thesis §2.2.4, B.2.3.3-B.2.3.4): the one time evaluator.

It evaluates an *evaluation group* - G objects whose tracks have the same structure (`signature`:
state times, position and look-at kinds, displacement kinds, interpolation manners, velocities,
whether there is a parent) and differ only in numbers and names - at a sorted array of times, with a
leading member axis on every array: shapes are (G, k, ...), and a single object is a group of one.
`EvalContext` forms the groups and calls it once per group, so a scene of a thousand similar objects
costs a handful of numpy calls per state, and an object unlike any other costs the same calls with G = 1.

It works in two passes:

1. `requests` classifies every time (before the track, inside state i = restore, after state i =
   interpolate), then closes over what those cases read: an interpolation reads restores of its
   two states at their borders and at the finite-difference samples (2.12)-(2.15); a state without
   a position reads the interpolation between its absolute bounds. The result lists, per state, the
   times at which that state must be restored; it depends on the track structure only, so it holds
   for every member. `member_deps` then lists, per object a member reads (parent, `p NAME`,
   `l NAME`), the times at which its world transform is needed.
2. `evaluate` restores each state once, at all its times together (states with a position first,
   then the others from the last backwards, since a state's absolute bounds and the "next" state
   of (2.15) lie after it), builds each interpolation's end poses once, and fills the frames.

Because every dependency is evaluated once over the union of the times anyone needs (see
`context.EvalContext`), a chain of objects positioned by one another costs linear, not
exponential, time in its depth.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from fdd_engine.space import at
from fdd_engine.space.curves import Path
from fdd_engine.time import displacements
from fdd_engine.time import rotations as so3
from fdd_engine.time.displacements import state_fraction
from fdd_engine.time.interpolate import PairEnds, interpolate
from fdd_engine.time.params import UP, param_values, track_of
from fdd_engine.time.restored import Restored
from fdd_engine.time.track import F, Pair, TrackPlan
from fdd_lang import ir

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

#: Time step of the central difference that gives the trajectory direction of an object that is
#: not a curve (`l NAME derivative`).
DERIVATIVE_STEP = 1e-4
#: Below this length a look-at direction is undefined and the orientation is left as it was.
_DEGENERATE = 1e-12
#: Below this sine between the view direction and the up-vector, (2.17) is replaced (docs/engine.md).
_VERTICAL = 1e-6

__all__ = ["DERIVATIVE_STEP", "EvalContext", "Requests", "evaluate", "member_deps", "requests", "signature",
           "slices", "target_basis"]


class EvalContext(Protocol):
    """What the evaluator reads from its evaluation context (`context.EvalContext` is the one; the
    evaluator names only this, so the two modules depend one way)."""

    def obj(self, name: str) -> ir.Object: ...

    def plan(self, name: str) -> TrackPlan: ...

    def path(self, name: str) -> Path | None: ...

    def lookup(self, name: str, t: Array) -> tuple[Array, Mask]:
        """World (k, 4, 4) and existence (k,) of an object evaluated already, at times it was asked for."""
        ...


# --------------------------------------------------------------------------- grouping


def _position_kind(ctx: EvalContext, pos: ir.Position | None) -> str | None:
    if pos is None:
        return None
    if isinstance(pos, ir.PointPosition):
        return "point"
    if isinstance(pos, ir.RefPosition):
        target = pos.target.name
        if ctx.obj(target).kind == "key":
            return "key"  # a key lends its whole frame
        return "path" if ctx.path(target) is not None else "ref"
    raise TypeError(f"unknown position {pos!r}")


def _look_kind(ctx: EvalContext, la: ir.LookAt | None) -> tuple[str, bool] | None:
    if la is None:
        return None
    if la.manner not in ("target", "derivative"):
        raise ValueError(f"unknown look-at manner {la.manner!r}")
    return la.manner, ctx.path(la.target.name) is not None


def signature(ctx: EvalContext, name: str) -> Hashable:
    """What must be equal for objects to be evaluated in one group: everything but the numbers
    (points, displacement parameters) and the names they read (parent, targets)."""
    obj = ctx.obj(name)
    states = tuple((st.ta, st.tb, _position_kind(ctx, st.position), _look_kind(ctx, st.look_at),
                    tuple(d.kind for d in st.displacements), st.interpolation, st.vb, st.va)
                   for st in ctx.plan(name).states)
    # an up-vector track (§2.2.5) is read per member at its own times: only its presence is structure
    return obj.parent is not None, track_of(obj.param_tracks, UP) is not None, states


# --------------------------------------------------------------------------- phase 1


@dataclass
class Requests:
    """Phase 1 for one group: what to compute (per-state restore times).

    `u` is sorted, so the times of state i form one run: u[start:mid] restore it (inside
    [ta_i, tb_i]) and u[mid:end] interpolate after it; u[:start of state 0] lie before the track.
    """

    u: Array
    slices: list[tuple[int, int, int]]
    rtimes: dict[int, Array] = field(default_factory=dict)


def unique_times(a: Array) -> Array:
    """np.unique of finite times, without it: np.unique asks numpy.ma whether its input is masked,
    and importing numpy.ma is ~12 ms of every `fddc render` process."""
    u = np.sort(a)  # the sort np.unique does, so a run of 0.0 and -0.0 keeps the same first value
    if u.size > 1:
        u = u[np.concatenate(([True], u[1:] != u[:-1]))]
    return u


def _uniq(parts: list[Array]) -> Array:
    # a single part is either a run of the sorted, unique u or built from a set: sorted already
    return unique_times(np.concatenate(parts)) if len(parts) > 1 else np.sort(parts[0])


def slices(plan: TrackPlan, u: Array) -> list[tuple[int, int, int]]:
    """Per state (start, mid, end) into sorted u; the same cases as `track.locate` (the last state
    with ta <= t decides; inside when t <= tb), found by three binary searches instead of per-time."""
    if len(plan) == 0:
        return []
    start = np.searchsorted(u, plan.ta, side="left")
    end = np.append(start[1:], u.shape[0])
    mid = np.clip(np.searchsorted(u, plan.tb, side="right"), start, end)
    return list(zip(start.tolist(), mid.tolist(), end.tolist(), strict=True))


def requests(plan: TrackPlan, u: Array) -> Requests:
    """Which state is restored at which times so that the track can be read at every time of u."""
    req = Requests(u, slices(plan, u))
    n = len(plan)
    if n == 0:
        return req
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
        req.rtimes[i] = _uniq(p)
    return req


def member_deps(ctx: EvalContext, name: str, req: Requests) -> dict[str, list[Array]]:
    """Per object that `name` reads, the times at which it reads that object's world transform."""
    obj = ctx.obj(name)
    plan = ctx.plan(name)
    deps: dict[str, list[Array]] = defaultdict(list)
    parent = obj.parent.name if obj.parent is not None else None
    if parent is not None:
        deps[parent].append(req.u)
    for i, t in req.rtimes.items():
        st = plan.states[i]
        frame_needed = False
        if isinstance(st.position, ir.RefPosition):
            deps[st.position.target.name].append(t)
            frame_needed = True
        if st.look_at is not None:
            target = st.look_at.target.name
            deps[target].append(t)
            if st.look_at.manner == "derivative" and ctx.path(target) is None:
                deps[target].extend((t - DERIVATIVE_STEP, t + DERIVATIVE_STEP))
            frame_needed = True
        if frame_needed and parent is not None:
            deps[parent].append(t)
    return deps


# --------------------------------------------------------------------------- phase 2


def _apply(m: Array, p: Array) -> Array:
    """Points (G, k, 3) through ATs (G, k, 4, 4)."""
    return np.einsum("gkij,gkj->gki", m[..., :3, :3], p) + m[..., :3, 3]


def _turn(m: Array, d: Array) -> Array:
    """Directions (G, k, 3) through ATs (G, k, 4, 4)."""
    return np.einsum("gkij,gkj->gki", m[..., :3, :3], d)


class _GroupEval:
    def __init__(self, ctx: EvalContext, names: list[str], req: Requests) -> None:
        self.ctx = ctx
        self.names = names
        self.objs = [ctx.obj(n) for n in names]
        self.plans = [ctx.plan(n) for n in names]
        self.plan = self.plans[0]
        self.parents = [o.parent.name for o in self.objs if o.parent is not None]
        self.req = req
        self.restored: dict[int, Restored] = {}
        self.ends: dict[Pair, PairEnds] = {}

    # ----------------------------------------------------------------- helpers

    def _states(self, i: int) -> list[ir.ATState]:
        return [p.states[i] for p in self.plans]

    def _gather(self, targets: list[str], t: Array) -> tuple[Array, Mask]:
        """World (G, k, 4, 4) and existence (G, k) of each member's own target at times t."""
        if len(targets) == 1:
            w, e = self.ctx.lookup(targets[0], t)
            return w[None], e[None]
        seen: dict[str, tuple[Array, Mask]] = {}
        ws, es = [], []
        for name in targets:
            got = seen.get(name)
            if got is None:
                got = seen[name] = self.ctx.lookup(name, t)
            ws.append(got[0])
            es.append(got[1])
        return np.stack(ws), np.stack(es)

    def _path_local(self, targets: list[str], u: Array, derivative: bool) -> Array:
        """Each member's target curve (point or derivative) at parameters u (k,): (G, k, 3)."""
        out = []
        for name in targets:
            path = self.ctx.path(name)
            assert path is not None  # the signature says every target is a curve
            out.append(np.asarray(path.derivative(u) if derivative else path.point(u), dtype=np.float64))
        return np.stack(out)

    def frame(self, t: Array) -> tuple[Array | None, Mask]:
        """The inverse of each member's parent world transform at t (None: the world itself) and
        whether the parents exist."""
        g = len(self.names)
        if not self.parents:
            return None, np.ones((g, t.shape[0]), dtype=bool)
        pw, pe = self._gather(self.parents, t)
        return at.invert(pw), pe

    # ----------------------------------------------------------------- restore R(s, t)

    def restore(self, i: int, t: Array) -> Restored:
        states = self._states(i)
        st = states[0]
        g, k = len(states), t.shape[0]
        ex = np.ones((g, k), dtype=bool)
        inv_pw: Array | None = None
        if isinstance(st.position, ir.RefPosition) or st.look_at is not None:
            inv_pw, pe = self.frame(t)
            ex &= pe
        kind = _position_kind(self.ctx, st.position)
        rot: Array | None = None  # the absolute part as (rotation or None = identity, translation)
        if kind == "point":
            pts = np.array([s.position.point for s in states], dtype=np.float64)  # type: ignore[union-attr]
            move = np.broadcast_to(pts[:, None, :], (g, k, 3))
        elif kind is None:
            m, e = self._between_bounds(i, t, g)
            rot, move = m[..., :3, :3], m[..., :3, 3]
            ex &= e
        else:
            targets = [s.position.target.name for s in states]  # type: ignore[union-attr]
            yw, ye = self._gather(targets, t)
            ex &= ye
            if kind == "key":  # a key lends its whole frame, orientation included
                m = yw if inv_pw is None else inv_pw @ yw
                rot, move = m[..., :3, :3], m[..., :3, 3]
            else:
                if kind == "path":
                    move = _apply(yw, self._path_local(targets, state_fraction(st, t), False))
                else:
                    move = yw[..., :3, 3]
                if inv_pw is not None:
                    move = _apply(inv_pw, move)
        d = displacements.stack(states, t)
        if d is not None:  # abs · D: (R, p) · (Rd, pd) = (R Rd, R pd + p)
            drot, dmove = d
            if dmove is not None:
                move = move + (dmove if rot is None else np.einsum("gkij,gkj->gki", rot, dmove))
            if drot is not None:
                rot = drot if rot is None else rot @ drot
        if st.look_at is not None:
            rot, e = self._look_at(i, t, rot, move, inv_pw)
            ex &= e
        out = np.zeros((g, k, 4, 4))
        out[..., 3, 3] = 1.0
        if rot is None:
            out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = 1.0
        else:
            out[..., :3, :3] = rot
        out[..., :3, 3] = move
        return Restored(t, out, ex)

    def _between_bounds(self, i: int, t: Array, g: int) -> tuple[Array, Mask]:
        p = self.plan.abs_pair(i)
        k = t.shape[0]
        if p is None:
            return np.broadcast_to(np.eye(4), (g, k, 4, 4)), np.ones((g, k), dtype=bool)
        if p.b is None:
            m, e = self.restored[p.a].one(float(self.plan.tb[p.a]))
            return np.repeat(m[:, None], k, axis=1), np.repeat(e[:, None], k, axis=1)
        ends = self.pair_ends(p)
        assert ends.ok is not None
        return interpolate(ends, t), np.repeat(ends.ok[:, None], k, axis=1)

    def _look_at(self, i: int, t: Array, rot: Array | None, move: Array,
                 inv_pw: Array | None) -> tuple[Array, Mask]:
        """(2.17)-(2.18): the rotation replaced by the basis that looks at each member's target."""
        states = self._states(i)
        st = states[0]
        la = st.look_at
        assert la is not None
        targets = [s.look_at.target.name for s in states]  # type: ignore[union-attr]
        yw, ye = self._gather(targets, t)
        if la.manner == "target":
            d = yw[..., :3, 3]
            if inv_pw is not None:
                d = _apply(inv_pw, d)
            d = d - move
        else:
            if self.ctx.path(targets[0]) is not None:
                d = _turn(yw, self._path_local(targets, state_fraction(st, t), True))
            else:
                wp, ep = self._gather(targets, t + DERIVATIVE_STEP)
                wm, em = self._gather(targets, t - DERIVATIVE_STEP)
                scale = np.where(ep & em, 1.0 / (2 * DERIVATIVE_STEP), 0.0)
                d = (wp[..., :3, 3] - wm[..., :3, 3]) * scale[..., None]
            if inv_pw is not None:
                d = _turn(inv_pw, d)
        norm = np.linalg.norm(d, axis=-1)
        ok = norm > _DEGENERATE
        b0 = d / np.where(ok, norm, 1.0)[..., None]
        ups = [track_of(o.param_tracks, UP) for o in self.objs]
        up = None
        if ups[0] is not None:  # the signature says every member has one: (G, k, 3) in the parent's CS
            up = np.stack([param_values(tr, t) for tr in ups]).reshape(-1, 3)  # type: ignore[arg-type]
        basis = target_basis(b0.reshape(-1, 3), up).reshape(*b0.shape, 3)
        before = np.eye(3) if rot is None else rot
        return np.where(ok[..., None, None], basis, before), ye

    # ----------------------------------------------------------------- interpolation I(sa, sb, t)

    def pair_ends(self, p: Pair) -> PairEnds:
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
        p0, r0, p1, r1 = m0[:, :3, 3], m0[:, :3, :3], m1[:, :3, 3], m1[:, :3, :3]
        g = p0.shape[0]
        # The relative rotations whose logs the cases below need, taken in one `log` call.
        rel = [np.swapaxes(r0, -1, -2) @ r1]
        before = after = None
        if sa.tb != sa.ta and t0 - plan.sample_before_end(a) > 0:  # (2.12) applies
            before = self.restored[a].one(plan.sample_before_end(a))
            rel.append(np.swapaxes(before[0][:, :3, :3], -1, -2) @ r0)
        if sb.tb != sb.ta:
            if plan.sample_after_start(b) - t1 > 0:  # (2.13) applies
                after = self.restored[b].one(plan.sample_after_start(b))
        elif b + 1 < len(plan):  # (2.15) applies
            after = self.restored[b + 1].one(float(plan.ta[b + 1]))
        if after is not None:
            rel.append(np.swapaxes(r1, -1, -2) @ after[0][:, :3, :3])
        logs = so3.log(np.concatenate(rel) if len(rel) > 1 else rel[0]).reshape(len(rel), g, 3)
        chord_w = logs[0]
        k = F / gap if gap > 0 else 0.0
        v0, w0 = k * (p1 - p0), k * chord_w  # (2.14), replaced below where (2.12) applies
        if before is not None:  # (2.12): backward difference inside sa
            ms, es = before
            h = t0 - plan.sample_before_end(a)
            if es.all():
                v0, w0 = (p0 - ms[:, :3, 3]) / h, logs[1] / h
            else:  # a sample that does not exist: that member keeps (2.14)
                v0 = np.where(es[:, None], (p0 - ms[:, :3, 3]) / h, v0)
                w0 = np.where(es[:, None], logs[1] / h, w0)
        v1, w1 = v0, w0  # (2.16): leave as we arrived, unless (2.13) or (2.15) applies
        if sb.tb != sb.ta:
            if after is not None:  # (2.13): forward difference inside sb
                ms, es = after
                h = plan.sample_after_start(b) - t1
                if es.all():
                    v1, w1 = (ms[:, :3, 3] - p1) / h, logs[-1] / h
                else:  # a sample that does not exist: that member keeps (2.16)
                    v1 = np.where(es[:, None], (ms[:, :3, 3] - p1) / h, v0)
                    w1 = np.where(es[:, None], logs[-1] / h, w0)
        elif after is not None:  # (2.15): a fraction of the directed distance to the state after b
            mn, en = after
            gap2 = float(plan.ta[b + 1] - plan.tb[b])
            kk = np.where(en, F / gap2, 0.0)[:, None] if gap2 > 0 else np.zeros((g, 1))
            v1 = kk * (mn[:, :3, 3] - p1)
            w1 = kk * logs[-1]
        ends = PairEnds(t0, t1, p0, r0, p1, r1, v0, w0, v1, w1, sa.interpolation, sa.vb, sb.va,
                        ok=e0 & e1, chord=chord_w)
        self.ends[p] = ends
        return ends

    # ----------------------------------------------------------------- whole group

    def run(self) -> tuple[Array, Mask]:
        req, plan = self.req, self.plan
        u = req.u
        g, n = len(self.names), u.shape[0]
        local = np.zeros((g, n, 4, 4))
        local[..., 0, 0] = local[..., 1, 1] = local[..., 2, 2] = local[..., 3, 3] = 1.0
        ex = np.zeros((g, n), dtype=bool)
        if len(plan) == 0:  # no track: the object rests at its parent's origin for ever
            ex[:] = True
        order = [i for i in req.rtimes if plan.positioned[i]]
        order += sorted((i for i in req.rtimes if not plan.positioned[i]), reverse=True)
        for i in order:
            self.restored[i] = self.restore(i, req.rtimes[i])
        for i, (s, mid, e) in enumerate(req.slices):
            if mid > s:
                local[:, s:mid], ex[:, s:mid] = self.restored[i].at(u[s:mid])
            if e > mid:
                if i + 1 >= len(plan):  # after the last state: hold its end (frozen at tb)
                    m, ok = self.restored[i].one(float(plan.tb[i]))
                    local[:, mid:e], ex[:, mid:e] = m[:, None], ok[:, None]
                else:
                    ends = self.pair_ends(Pair(i, i + 1))
                    interpolate(ends, u[mid:e], out=local[:, mid:e])
                    assert ends.ok is not None
                    ex[:, mid:e] = ends.ok[:, None]
        if self.parents:
            pw, pe = self._gather(self.parents, u)
            world, ex = pw @ local, ex & pe
        else:
            world = local
        if not ex.all():  # a non-existing object reports the identity, never a half-computed frame
            world[~ex] = np.eye(4)
        return world, ex


def evaluate(ctx: EvalContext, names: list[str], req: Requests) -> tuple[Array, Mask]:
    """World transforms (G, N, 4, 4) and existence (G, N) at req.u of the members of one group
    (objects of one `signature`; a single object is a group of one)."""
    return _GroupEval(ctx, names, req).run()


def target_basis(b0: Array, up: Array | None = None) -> Array:
    """Orthonormal bases (N, 3, 3) with B[0] = b0 (unit) and B[2] as close as possible to the
    up-vector (2.17)-(2.18): `up` (N, 3), the up-vector TVV of §2.2.5, or the parent's +z when None.
    A b0 along the up-vector leaves (2.17) undefined; then the basis is the one +z gives, and where
    b0 is vertical too, B[2] is taken from the parent's -x axis when looking up and +x when looking
    down (so that tilting a camera along +x up to the vertical is continuous)."""
    if up is not None:
        up = np.asarray(up, dtype=np.float64)
        b2 = up - np.sum(up * b0, axis=-1, keepdims=True) * b0
        n2 = np.linalg.norm(b2, axis=-1)
        along = n2 <= _VERTICAL * np.linalg.norm(up, axis=-1)  # a zero up-vector too
        b2 = b2 / np.where(along, 1.0, n2)[:, None]
        if np.any(along):
            b2 = np.where(along[:, None], target_basis(b0)[..., 2], b2)
        return np.stack([b0, np.cross(b2, b0), b2], axis=-1)
    z = np.array([0.0, 0.0, 1.0])
    b2 = z - b0[:, 2:3] * b0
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
