"""Evaluating many objects that share one track structure together, vectorised across objects.

`positioning` pays a few hundred numpy calls per object whatever the number of frames, so a scene of
a thousand objects costs about a second even for one frame. Objects whose tracks have the same
structure - the same state times, position kinds, displacement kinds, interpolation manners and
velocities - differ only in numbers (points, targets, displacement parameters), so one pass with a
leading object axis does them all. `signature` says which objects qualify (no parent, no look-at, no
`p CURVE`; everything else keeps the per-object path); `EvalContext` groups qualifying objects of
one dependency depth by signature and evaluates each group at the union of its members' times.
The formulas are those of `positioning` and `interpolate`, written for arrays of shape (G, N, ...).
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.time import rotations as so3
from fdd_engine.time.displacements import smoothstep, state_fraction
from fdd_engine.time.interpolate import hermite, time_warp
from fdd_engine.time.positioning import Requests
from fdd_engine.time.restored import Restored
from fdd_engine.time.track import F, Pair, TrackPlan
from fdd_lang import ir

if TYPE_CHECKING:
    from fdd_engine.time.context import EvalContext

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

__all__ = ["evaluate_group", "member_deps", "signature"]


def signature(ctx: EvalContext, name: str) -> Hashable | None:
    """What must be equal for objects to be evaluated together, or None when `name` needs the
    per-object path (a parent, a look-at, a position on a curve, or an empty track)."""
    obj = ctx.obj(name)
    plan = ctx.plan(name)
    if obj.parent is not None or len(plan) == 0:
        return None
    sig: list[Hashable] = []
    for st in plan.states:
        if st.look_at is not None:
            return None
        pos = st.position
        kind: str | None
        if isinstance(pos, ir.RefPosition):
            target = pos.target.name
            if ctx.obj(target).kind == "key":
                kind = "key"
            elif ctx.path(target) is not None:
                return None
            else:
                kind = "ref"
        elif isinstance(pos, ir.PointPosition):
            kind = "point"
        else:
            kind = None
        sig.append((st.ta, st.tb, kind, tuple(d.kind for d in st.displacements), st.interpolation,
                    st.vb, st.va))
    return tuple(sig)


def member_deps(plan: TrackPlan, req: Requests) -> dict[str, list[Array]]:
    """Phase 1 for one group member, given the group's requests: what its `p NAME` targets are read at."""
    deps: dict[str, list[Array]] = {}
    for i, rt in req.rtimes.items():
        pos = plan.states[i].position
        if isinstance(pos, ir.RefPosition):
            deps.setdefault(pos.target.name, []).append(rt)
    return deps


class _Ends:
    """PairEnds with a leading member axis."""

    __slots__ = ("t0", "t1", "p0", "r0", "p1", "r1", "v0", "w0", "v1", "w1", "manner", "vb", "va", "ok",
                 "chord")

    def __init__(self, **kw: object) -> None:
        for k, v in kw.items():
            setattr(self, k, v)


def _translation(p: Array) -> Array:
    out = np.zeros((*p.shape[:-1], 4, 4))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = out[..., 3, 3] = 1.0
    out[..., :3, 3] = p
    return out


def _rotations(axes: Array, angle: Array) -> Array:
    """(G, k, 3, 3) rotations about per-member axes (G, 3) by angles (G, k); a zero axis holds still."""
    norm = np.linalg.norm(axes, axis=-1, keepdims=True)
    unit = axes / np.where(norm == 0.0, 1.0, norm)
    g, k = angle.shape
    return so3.exp((angle[..., None] * unit[:, None, :]).reshape(-1, 3)).reshape(g, k, 3, 3)


class _GroupEval:
    def __init__(self, ctx: EvalContext, names: list[str], req: Requests) -> None:
        self.ctx = ctx
        self.names = names
        self.plans = [ctx.plan(n) for n in names]
        self.plan = self.plans[0]
        self.req = req
        self.restored: dict[int, Restored] = {}
        self.ends: dict[Pair, _Ends] = {}

    def _states(self, i: int) -> list[ir.ATState]:
        return [p.states[i] for p in self.plans]

    def _gather(self, targets: list[str], t: Array) -> tuple[Array, Mask]:
        seen: dict[str, tuple[Array, Mask]] = {}
        ws, es = [], []
        for name in targets:
            got = seen.get(name)
            if got is None:
                got = seen[name] = self.ctx.lookup(name, t)
            ws.append(got[0])
            es.append(got[1])
        return np.stack(ws), np.stack(es)

    def _displacements(self, i: int, t: Array) -> tuple[Array | None, Array | None] | None:
        """D_1 ... D_n of state i as (rotation (G, k, 3, 3), translation (G, k, 3)), either None when
        it is the identity, or None for an empty stack. Kept apart rather than as 4x4 products: a
        wheel and a salto compose as 3x3 rotations, a translation is only added."""
        states = self._states(i)
        st = states[0]
        if not st.displacements:
            return None
        g, k = len(states), t.shape[0]
        rot: Array | None = None
        move: Array | None = None
        for j, d in enumerate(st.displacements):
            p = np.array([s.displacements[j].params for s in states], dtype=np.float64)
            if d.kind == "translation":
                step = state_fraction(st, t)[None, :, None] * p[:, None, :3]
                step = step if rot is None else np.einsum("gkij,gkj->gki", rot, step)
                move = step if move is None else move + step
                continue
            if d.kind == "wheel":
                r = _rotations(p[:, :3], 2.0 * np.pi * p[:, 3:4] * (t - st.ta)[None, :])
            elif d.kind == "salto":
                r = _rotations(p[:, :3], 2.0 * np.pi * p[:, 3:4] * smoothstep(state_fraction(st, t))[None, :])
            else:  # rotate: constant per member
                r = np.broadcast_to(_rotations(p[:, :3], np.deg2rad(p[:, 3:4])), (g, k, 3, 3))
            rot = r if rot is None else rot @ r
        return rot, move

    def restore(self, i: int, t: Array) -> Restored:
        states = self._states(i)
        g, k = len(states), t.shape[0]
        pos = states[0].position
        rot: Array | None = None  # the absolute part as (rotation or None = identity, translation)
        if isinstance(pos, ir.PointPosition):
            pts = np.array([s.position.point for s in states], dtype=np.float64)  # type: ignore[union-attr]
            move = np.broadcast_to(pts[:, None, :], (g, k, 3))
            ex = np.ones((g, k), dtype=bool)
        elif isinstance(pos, ir.RefPosition):
            targets = [s.position.target.name for s in states]  # type: ignore[union-attr]
            yw, ex = self._gather(targets, t)
            if self.ctx.obj(targets[0]).kind == "key":  # a key lends its whole frame
                rot = yw[..., :3, :3]
            move = yw[..., :3, 3]
        else:
            m, ex = self._between_bounds(i, t, g)
            rot, move = m[..., :3, :3], m[..., :3, 3]
        d = self._displacements(i, t)
        if d is not None:  # abs · D: (R, p) · (Rd, pd) = (R Rd, R pd + p)
            drot, dmove = d
            if dmove is not None:
                move = move + (dmove if rot is None else np.einsum("gkij,gkj->gki", rot, dmove))
            if drot is not None:
                rot = drot if rot is None else rot @ drot
        out = np.zeros((g, k, 4, 4))
        out[..., 3, 3] = 1.0
        if rot is None:
            out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = 1.0
        else:
            out[..., :3, :3] = rot
        out[..., :3, 3] = move
        return Restored(t, out, ex, lead=1)

    def _between_bounds(self, i: int, t: Array, g: int) -> tuple[Array, Mask]:
        p = self.plan.abs_pair(i)
        k = t.shape[0]
        if p is None:
            return _translation(np.zeros((g, k, 3))), np.ones((g, k), dtype=bool)
        if p.b is None:
            m, e = self.restored[p.a].one(float(self.plan.tb[p.a]))
            return np.repeat(m[:, None], k, axis=1), np.repeat(e[:, None], k, axis=1)
        ends = self.pair_ends(p)
        return self.interpolate(ends, t), np.broadcast_to(ends.ok[:, None], (g, k)).copy()

    def pair_ends(self, p: Pair) -> _Ends:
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
        r0t = np.swapaxes(r0, -1, -2)
        chord_w = so3.log(r0t @ r1)
        k = F / gap if gap > 0 else 0.0
        v0, w0 = k * (p1 - p0), k * chord_w  # (2.14), replaced below where (2.12) applies
        if sa.tb != sa.ta:  # (2.12): backward difference inside sa
            ts = plan.sample_before_end(a)
            ms, es = self.restored[a].one(ts)
            h = t0 - ts
            if h > 0:
                use = es[:, None]
                v0 = np.where(use, (p0 - ms[:, :3, 3]) / h, v0)
                w0 = np.where(use, so3.log(np.swapaxes(ms[:, :3, :3], -1, -2) @ r0) / h, w0)
        v1, w1 = v0, w0  # (2.16): leave as we arrived, unless (2.13) or (2.15) applies
        if sb.tb != sb.ta:  # (2.13): forward difference inside sb
            ts = plan.sample_after_start(b)
            ms, es = self.restored[b].one(ts)
            h = ts - t1
            if h > 0:
                use = es[:, None]
                v1 = np.where(use, (ms[:, :3, 3] - p1) / h, v0)
                w1 = np.where(use, so3.log(np.swapaxes(r1, -1, -2) @ ms[:, :3, :3]) / h, w0)
        elif b + 1 < len(plan):  # (2.15): a fraction of the directed distance to the state after b
            gap2 = float(plan.ta[b + 1] - plan.tb[b])
            mn, en = self.restored[b + 1].one(float(plan.ta[b + 1]))
            kk = np.where(en, F / gap2, 0.0)[:, None] if gap2 > 0 else np.zeros((len(en), 1))
            v1 = kk * (mn[:, :3, 3] - p1)
            w1 = kk * so3.log(np.swapaxes(r1, -1, -2) @ mn[:, :3, :3])
        ends = _Ends(t0=t0, t1=t1, p0=p0, r0=r0, p1=p1, r1=r1, v0=v0, w0=w0, v1=v1, w1=w1,
                     manner=sa.interpolation, vb=sa.vb, va=sb.va, ok=e0 & e1, chord=chord_w)
        self.ends[p] = ends
        return ends

    def interpolate(self, e: _Ends, t: Array, out: Array | None = None) -> Array:
        """Into `out` (G, k, 4, 4) when given; its last rows must already be (0, 0, 0, 1)."""
        g, k = e.p0.shape[0], t.shape[0]
        if out is None:
            out = np.zeros((g, k, 4, 4))
            out[..., 3, 3] = 1.0
        gap = e.t1 - e.t0
        if gap <= 0:
            out[..., :3, :3] = e.r1[:, None]
            out[..., :3, 3] = e.p1[:, None]
            return out
        s = time_warp(np.clip((t - e.t0) / gap, 0.0, 1.0), e.vb, e.va)
        r = e.chord
        if e.manner == "C0":
            p = e.p0[:, None] + s[None, :, None] * (e.p1 - e.p0)[:, None]
            phi = s[None, :, None] * r[:, None, :]
        else:
            h = np.stack(hermite(s), axis=1)  # (k, 4)
            p = np.einsum("kj,gjc->gkc", h, np.stack((e.p0, e.v0 * gap, e.p1, e.v1 * gap), axis=1))
            k1 = np.einsum("gij,gj->gi", so3.right_jacobian_inv(r), e.w1 * gap)
            phi = np.einsum("kj,gjc->gkc", h[:, 1:], np.stack((e.w0 * gap, r, k1), axis=1))
        if not (r.any() or (e.manner != "C0" and (e.w0.any() or e.w1.any()))):
            out[..., :3, :3] = e.r0[:, None]
        else:
            out[..., :3, :3] = e.r0[:, None] @ so3.exp(phi.reshape(-1, 3)).reshape(g, k, 3, 3)
        out[..., :3, 3] = p
        return out

    def run(self) -> tuple[Array, Mask]:
        req, plan = self.req, self.plan
        u = req.u
        g, n = len(self.names), u.shape[0]
        world = np.zeros((g, n, 4, 4))
        world[..., 0, 0] = world[..., 1, 1] = world[..., 2, 2] = world[..., 3, 3] = 1.0
        ex = np.zeros((g, n), dtype=bool)
        order = [i for i in req.rtimes if plan.positioned[i]]
        order += sorted((i for i in req.rtimes if not plan.positioned[i]), reverse=True)
        for i in order:
            self.restored[i] = self.restore(i, req.rtimes[i])
        for i, (s, mid, e) in enumerate(req.slices):
            if mid > s:
                world[:, s:mid], ex[:, s:mid] = self.restored[i].at(u[s:mid])
            if e > mid:
                if i + 1 >= len(plan):  # after the last state: hold its end
                    m, ok = self.restored[i].one(float(plan.tb[i]))
                    world[:, mid:e], ex[:, mid:e] = m[:, None], ok[:, None]
                else:
                    ends = self.pair_ends(Pair(i, i + 1))
                    self.interpolate(ends, u[mid:e], out=world[:, mid:e])
                    ex[:, mid:e] = ends.ok[:, None]
        if not ex.all():
            world[~ex] = np.eye(4)
        return world, ex


def evaluate_group(ctx: EvalContext, names: list[str], req: Requests) -> tuple[Array, Mask]:
    """World transforms (G, N, 4, 4) and existence (G, N) of objects of one signature at req.u."""
    return _GroupEval(ctx, names, req).run()
