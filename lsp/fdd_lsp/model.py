"""The model behind the editor's preview, track view and director: `fdd/scene` and `fdd/frames`
as plain functions of a compiled scene (docs/lsp.md, "Custom requests", gives the JSON shapes).

`frames` projects the engine's wireframe segments (fdd_engine.render.wireframe) for a run of
frames at once: every object's local segments are built once, moved by all its world matrices in
one array operation, then clipped and projected per camera (frames that share a camera share
one clip call), so a hundred frames cost a few numpy calls per object.
"""

from __future__ import annotations

import base64
from collections.abc import Callable
from typing import Any

import numpy as np

from fdd_engine.frame import ObjectState, SurfaceBlend
from fdd_engine.render import wireframe as wf
from fdd_engine.render.camera import View
from fdd_engine.render.clip import FAR, NEAR_FACTOR, clip_segments
from fdd_engine.space import at
from fdd_engine.time import EvalError, active_camera, ambient, default_camera, evaluate_frames, scene_duration
from fdd_engine.time.scene import DEFAULT_CAMERA_NAME
from fdd_lang import ir
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.span import Span

Range = dict[str, Any]
ToRange = Callable[[Span], Range | None]
DEFAULT_FPS = 25.0
MAX_FRAMES = 2000
_ROUND = 1  # decimals of pixel coordinates in `frames`


class ModelError(ValueError):
    """A request the model cannot answer (a bad parameter, an unknown camera); its text is for a person."""


# --------------------------------------------------------------------------- fdd/scene


def _position(p: ir.Position | None) -> dict | None:
    if isinstance(p, ir.PointPosition):
        return {"point": list(p.point)}
    if isinstance(p, ir.RefPosition):
        return {"ref": p.target.name}
    return None


def _at_state(st: ir.ATState, to_range: ToRange) -> dict:
    return {
        "ta": st.ta, "tb": st.tb, "interpolation": st.interpolation, "va": st.va, "vb": st.vb,
        "position": _position(st.position),
        "lookAt": {"ref": st.look_at.target.name, "manner": st.look_at.manner} if st.look_at else None,
        "displacements": [{"kind": d.kind, "params": list(d.params)} for d in st.displacements],
        "range": to_range(st.span),
    }


def _surface_state(st: ir.SurfaceState, to_range: ToRange) -> dict:
    out: dict[str, Any] = {"ta": st.ta, "tb": st.tb, "interpolation": st.interpolation, "kind": st.kind,
                           "range": to_range(st.span)}
    if st.kind == "color":
        out["diffuse"] = list(st.diffuse)
    elif st.kind == "texture":
        out["texture"] = st.texture
    else:
        out["picture"] = st.picture
    return out


def unique_objects(scene: ir.Scene) -> list[ir.Object]:
    """The first declaration of each name, in declaration order: the objects the engine evaluates
    (later duplicates are E211); their index here is the "id" of every custom request."""
    seen: set[str] = set()
    out = []
    for o in scene.objects:
        if o.name not in seen:
            seen.add(o.name)
            out.append(o)
    return out


def scene_model(scene: ir.Scene, diagnostics: tuple[Diagnostic, ...], version: int | None,
                to_range: ToRange) -> dict:
    objs = unique_objects(scene)
    names = {o.name for o in objs}
    children: dict[str | None, list[str]] = {}
    for o in objs:
        parent = o.parent.name if o.parent is not None and o.parent.name in names else None
        children.setdefault(parent, []).append(o.name)

    def tree(name: str, seen: frozenset[str]) -> dict:
        kids = [k for k in children.get(name, []) if k not in seen]  # a parent cycle (E213) ends here
        return {"name": name, "children": [tree(k, seen | {k}) for k in kids]}

    s = scene.settings
    cameras = [o.name for o in objs if o.kind == "camera"]
    return {
        "version": version,
        "duration": scene_duration(scene),
        "fps": float(s.fps) if s.fps is not None else DEFAULT_FPS,
        "size": [s.width, s.height],
        "errors": sum(d.severity is Severity.ERROR for d in diagnostics),
        "warnings": sum(d.severity is Severity.WARNING for d in diagnostics),
        "objects": [{
            "id": k, "name": o.name, "kind": o.kind,
            "parent": o.parent.name if o.parent is not None else None,
            "range": to_range(o.span), "nameRange": to_range(o.name_span), "autoNamed": o.auto_named,
            "dialect": "classic" if o.auto_named and o.generator is not None else "extended",
            "track": [_at_state(st, to_range) for st in o.track],
            "surface": [_surface_state(st, to_range) for st in o.surface],
        } for k, o in enumerate(objs)],
        "tree": [tree(n, frozenset({n})) for n in children.get(None, [])],
        "cameras": cameras,
        "cuts": [{"time": c.time, "camera": c.camera.name, "range": to_range(c.span)} for c in scene.cuts],
        "ambient": list(ambient(scene)),
        "defaultCamera": not cameras,
    }


# --------------------------------------------------------------------------- fdd/frames


def _times(start: float, end: float, count: int) -> np.ndarray:
    if not (isinstance(count, int) and 1 <= count <= MAX_FRAMES):
        raise ModelError(f"count must be a whole number from 1 to {MAX_FRAMES}, got {count!r}")
    if not (np.isfinite(start) and np.isfinite(end)):
        raise ModelError("start and end must be finite numbers")
    if end < start:
        raise ModelError(f"end ({end}) is before start ({start})")
    return np.linspace(float(start), float(end), count) if count > 1 else np.array([float(start)])


def _local_segments(o: ir.Object, aspect: float) -> tuple[np.ndarray, np.ndarray]:
    """The object's wireframe in its own CS (the engine's segments for an identity transform)."""
    s = ObjectState(o, np.eye(4), True, SurfaceBlend(ir.DEFAULT_SURFACE))
    return wf.object_segments(s, None, aspect)


def _box(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pts = np.concatenate([a, b])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    pairs = [(i, i ^ bit) for i in range(8) for bit in (1, 2, 4) if i < i ^ bit]
    return c[[p for p, _ in pairs]], c[[q for _, q in pairs]]


class _Cameras:
    """Per frame: the world -> camera transform `inverse` (F, 4, 4), an index `which` into `views`
    (the projection: distance, magnification, image size) and the camera's name (None: free view)."""

    def __init__(self, views: list[View], which: np.ndarray, inverse: np.ndarray,
                 names: list[str | None]) -> None:
        self.views, self.which, self.inverse, self.names = views, which, inverse, names


def _cameras(scene: ir.Scene, spec: dict, times: np.ndarray, arrays, width: int, height: int) -> _Cameras:
    """The camera of every frame. Scene cameras' world matrices come from the engine's rigid
    transforms (rotations stay on SO(3)), so they are inverted as rigid transforms in one batch; the
    engine's `View` (validation, projection) is made once per camera."""
    kind = spec.get("kind") if isinstance(spec, dict) else None
    n = len(times)
    if kind == "free":
        try:
            m = np.asarray(spec["matrix"], dtype=np.float64)
            if m.shape != (4, 4):
                raise ValueError(f"its matrix must be 4 x 4, got shape {m.shape}")
            view = View.make(m, float(spec.get("distance", 1.0)), float(spec.get("magnification", 1.0)),
                             width, height)
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"bad free camera: {exc}") from None
        inverse = np.broadcast_to(view.inverse, (n, 4, 4))
        return _Cameras([view], np.zeros(n, dtype=np.int64), inverse, [None] * n)
    if kind == "named":
        name = spec.get("name")
        o = scene.object(name) if isinstance(name, str) else None
        if o is None or o.kind != "camera":
            raise ModelError(f"no camera named {name!r}")
        per: list[str | None] = [name] * n
    elif kind == "active":
        per = [active_camera(scene, float(t)) for t in times]
    else:
        raise ModelError(f"camera kind must be 'active', 'named' or 'free', got {kind!r}")
    views: list[View] = []
    index: dict[str | None, int] = {}
    which = np.zeros(n, dtype=np.int64)
    worlds = np.empty((n, 4, 4))
    default = default_camera(scene) if None in per else None
    for k, name in enumerate(per):
        if name is None:
            assert default is not None
            world, geom = default.world, default.obj.geometry
        else:
            o = scene.object(name)
            if o is None or o.kind != "camera" or name not in arrays.names:
                raise ModelError(f"the cut list names {name!r}, which is not a camera of the scene")
            world, geom = arrays.world[k, arrays.index(name)], o.geometry
        worlds[k] = world
        if name not in index:
            try:
                v = View.make(world, geom.distance, geom.magnification, width, height)
            except ValueError as exc:
                label = name or DEFAULT_CAMERA_NAME
                raise ModelError(f"camera {label!r} at t = {times[k]:g}: {exc}") from None
            index[name] = len(views)
            views.append(v)
        which[k] = index[name]
    return _Cameras(views, which, at.invert(worlds), per)


def _project(cams: _Cameras, frames: np.ndarray, world: np.ndarray | None, a: np.ndarray, b: np.ndarray
             ) -> list[tuple[int, np.ndarray]]:
    """Segments a -> b (S, 3) moved by `world` (F, 4, 4; None: already in the world) for `frames`
    (F,), clipped and projected: [(frame, pixel segments (K, 4) as x0 y0 x1 y1)]."""
    inv = cams.inverse[frames]
    m = inv if world is None else np.matmul(inv, world)
    rot = np.swapaxes(m[:, :3, :3], 1, 2)
    t = m[:, None, :3, 3]
    return _clip_project(cams, frames, np.matmul(a, rot) + t, np.matmul(b, rot) + t)


def _project_world(cams: _Cameras, frames: np.ndarray, a: np.ndarray, b: np.ndarray
                   ) -> list[tuple[int, np.ndarray]]:
    """Like `_project` for world segments given per frame, a and b (F, S, 3)."""
    inv = cams.inverse[frames]
    rot = np.swapaxes(inv[:, :3, :3], 1, 2)
    return _clip_project(cams, frames, np.matmul(a, rot) + inv[:, None, :3, 3],
                         np.matmul(b, rot) + inv[:, None, :3, 3])


def _inside(ca: np.ndarray, cb: np.ndarray, v: View, margin: float) -> np.ndarray:
    """Per frame (F,): whether every end of every segment (F, S, 3) lies inside the view frustum
    (the clipper's near and far planes and window, with its margin), so that the segments can be
    projected without clipping (a frustum is convex: the segments between inside ends are inside)."""
    d = v.distance
    s1, s2 = v.half_extent
    near = -NEAR_FACTOR * d

    def ok(p: np.ndarray) -> np.ndarray:
        w = (p[..., 0] + d) / d
        return ((p[..., 0] > near) & (p[..., 0] < FAR) & (np.abs(p[..., 1]) <= (s1 + margin) * w)
                & (np.abs(p[..., 2]) <= (s2 + margin) * w))

    return (ok(ca) & ok(cb)).all(axis=1)


def _clip_project(cams: _Cameras, frames: np.ndarray, ca: np.ndarray, cb: np.ndarray
                  ) -> list[tuple[int, np.ndarray]]:
    """Camera-CS segments (F, S, 3) of `frames` to pixel segments. Frames whose segments all lie
    inside the frustum are projected directly; the others go through the engine's clipper (frames
    of one camera in one call)."""
    out: list[tuple[int, np.ndarray]] = []
    groups: dict[int, list[int]] = {}
    for i, k in enumerate(frames):
        groups.setdefault(int(cams.which[k]), []).append(i)
    s = ca.shape[1]
    for vi, idx in groups.items():
        v = cams.views[vi]
        s1, s2 = v.half_extent
        margin = wf.CLIP_MARGIN_PX / v.scale
        sel = np.asarray(idx)
        inside = _inside(ca[sel], cb[sel], v, margin)
        whole = sel[inside]
        if whole.size:
            pts = np.concatenate([v.project(ca[whole]), v.project(cb[whole])], axis=2)
            for r, i in enumerate(whole):
                out.append((int(frames[i]), pts[r]))
        part = sel[~inside]
        if part.size:
            cl = clip_segments(ca[part].reshape(-1, 3), cb[part].reshape(-1, 3), v.distance,
                               s1 + margin, s2 + margin)
            pts = np.concatenate([v.project(cl.p0), v.project(cl.p1)], axis=1).reshape(len(part), s, 4)
            vis = cl.visible.reshape(len(part), s)
            for r, i in enumerate(part):
                if vis[r].any():
                    out.append((int(frames[i]), pts[r][vis[r]]))
    out.sort(key=lambda x: x[0])
    return out


def frames(scene: ir.Scene, version: int | None, start: float, end: float, count: int, width: int,
           height: int, camera: dict, options: dict | None = None, encoding: str = "json",
           focus: str | None = None) -> dict:
    """Projected wireframe segments for `count` frames evenly spaced over [start, end].

    encoding "json": each line's "points" is a list of numbers (x0 y0 x1 y1 per segment, 0.1 px);
    "f32": each line's "data" is the same numbers as base64 little-endian float32, about a fifth
    of the bytes and no per-number JSON work on either side. `focus` names the object whose CS the
    floor grid is drawn in (the thesis's Focus, §3.9). Option "controls" adds to each frame the
    camera's projection and every drawn object's CS in the world, which the editor mode's gestures
    and control crosses need (docs/lsp.md)."""
    if encoding not in _ENCODERS:
        raise ModelError(f"encoding must be one of {', '.join(_ENCODERS)}, got {encoding!r}")
    fmt = _ENCODERS[encoding]
    opts = {"grid": True, "keys": True, "axes": False, "traces": False, "bounds": False, "controls": False}
    for k, v in (options or {}).items():
        if k not in opts:
            raise ModelError(f"unknown option {k!r} (known: {', '.join(opts)})")
        opts[k] = bool(v)
    if not (isinstance(width, int) and isinstance(height, int) and 0 < width <= 8192 and 0 < height <= 8192):
        raise ModelError(f"width and height must be whole numbers from 1 to 8192, got {width!r} x {height!r}")
    times = _times(start, end, count)
    objs = unique_objects(scene)
    try:
        arrays = evaluate_frames(scene, times)
    except EvalError as exc:
        raise ModelError(str(exc)) from None
    cams = _cameras(scene, camera, times, arrays, width, height)
    n = len(times)
    all_frames = np.arange(n)
    lines: list[list[dict]] = [[] for _ in range(n)]
    aspect = width / height

    def emit(obj_id: int, world: np.ndarray | None, a: np.ndarray, b: np.ndarray, which: np.ndarray,
             **extra: Any) -> None:
        if a.shape[0] == 0 or which.size == 0:
            return
        for k, pts in _project(cams, which, world, a, b):
            lines[k].append({"object": obj_id, **extra, **fmt(pts)})

    if focus is not None and (not isinstance(focus, str) or focus not in arrays.names):
        raise ModelError(f"focus: no object named {focus!r}")
    if opts["grid"] and focus is None:
        emit(-1, None, *wf.floor_segments(wf.FLOOR_QUADS), all_frames, role="grid")
    elif opts["grid"]:
        col = arrays.index(focus)
        on = all_frames[arrays.exists[:, col]]
        emit(-1, arrays.world[on, col], *wf.floor_segments(wf.FLOOR_QUADS), on, role="grid")
    if opts["axes"]:
        emit(-1, None, np.zeros((3, 3)), np.eye(3), all_frames, role="axes")
    for j, o in enumerate(objs):
        col = arrays.index(o.name)
        w = arrays.world[:, col]
        live = np.array([arrays.exists[k, col] and cams.names[k] != o.name for k in range(n)], dtype=bool)
        if opts["traces"]:
            org = w[:, :3, 3][arrays.exists[:, col]]
            if len(org) >= 2:
                emit(-1, None, org[:-1], org[1:], all_frames, role="trace", of=j)
        if not np.any(live):
            continue
        which = all_frames[live]
        if o.kind == "light":
            _light(lines, cams, which, w, j, fmt)
            continue
        if o.kind == "key" and not opts["keys"]:
            continue
        if o.kind == "key":
            _keys(lines, cams, which, arrays, o, j, fmt)
            continue
        la, lb = _local_segments(o, aspect)
        emit(j, w[which], la, lb, which)
        if opts["bounds"] and len(la):
            emit(j, w[which], *_box(la, lb), which, role="bounds")
    out = [{"time": float(times[k]), "camera": cams.names[k], "lines": lines[k]} for k in range(n)]
    if opts["controls"]:
        _controls(out, objs, cams, arrays)
    return {
        "version": version, "width": width, "height": height,
        "objects": [{"id": j, "name": o.name, "kind": o.kind} for j, o in enumerate(objs)],
        "frames": out,
    }


def _controls(out: list[dict], objs: list[ir.Object], cams: _Cameras, arrays) -> None:
    """Per frame: "view" (the camera's CS -> world matrix, distance, magnification: the projection the
    lines were drawn with) and "controls", per object that exists there and is not the camera
    looking: its world origin, its axes and its parent's axes (columns of the world rotations)."""
    worlds = np.round(at.invert(np.asarray(cams.inverse)), 6).tolist()
    for k, frame in enumerate(out):
        v = cams.views[int(cams.which[k])]
        frame["view"] = {"matrix": worlds[k], "distance": v.distance, "magnification": v.magnification}
        frame["controls"] = []
    for j, o in enumerate(objs):  # each object's arrays rounded and listed once for all frames
        col = arrays.index(o.name)
        live = arrays.exists[:, col] & np.array([name != o.name for name in cams.names])
        if not live.any():
            continue
        w = arrays.world[:, col]
        parent = o.parent.name if o.parent is not None and o.parent.name in arrays.names else None
        pr = (arrays.world[:, arrays.index(parent), :3, :3] if parent is not None
              else np.broadcast_to(np.eye(3), (len(out), 3, 3)))
        origin = np.round(w[:, :3, 3], 6).tolist()
        axes = np.round(np.swapaxes(w[:, :3, :3], 1, 2), 6).tolist()
        paxes = np.round(np.swapaxes(pr, 1, 2), 6).tolist()
        for k in np.flatnonzero(live).tolist():
            out[k]["controls"].append({"object": j, "origin": origin[k], "axes": axes[k],
                                       "parentAxes": paxes[k]})


def _json_points(pts: np.ndarray) -> dict:
    return {"points": np.round(pts, _ROUND).reshape(-1).tolist()}


def _f32_points(pts: np.ndarray) -> dict:
    return {"data": base64.b64encode(np.ascontiguousarray(pts, dtype="<f4").tobytes()).decode("ascii")}


_ENCODERS: dict[str, Callable[[np.ndarray], dict]] = {"json": _json_points, "f32": _f32_points}


def _light(lines: list[list[dict]], cams: _Cameras, which: np.ndarray, w: np.ndarray, j: int,
           fmt: Callable[[np.ndarray], dict]) -> None:
    """A light is a star of fixed size on screen, as the wireframe renderer draws it: drawn where its
    centre is in front of the near limit and the star can touch the image."""
    ang = np.pi * np.arange(wf.LIGHT_RAYS) / wf.LIGHT_RAYS
    d = wf.LIGHT_STAR_PX * np.stack([np.cos(ang), np.sin(ang)], -1)
    inv = cams.inverse[which]
    p = np.einsum("fij,fj->fi", inv[:, :3, :3], w[which, :3, 3]) + inv[:, :3, 3]
    r = wf.LIGHT_STAR_PX + 1.0
    for vi in np.unique(cams.which[which]):
        v = cams.views[int(vi)]
        sel = cams.which[which] == vi
        front = p[sel, 0] > -NEAR_FACTOR * v.distance
        c = v.project(np.where(front[:, None], p[sel], 0.0))
        show = (front & (c[:, 0] >= -r) & (c[:, 0] <= v.width + r)
                & (c[:, 1] >= -r) & (c[:, 1] <= v.height + r))
        for k, ck in zip(which[sel][show], c[show], strict=True):
            lines[int(k)].append({"object": j, **fmt(np.concatenate([ck - d, ck + d], axis=1))})


def key_verticals(origins: np.ndarray, parents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For keys at world `origins` (F, 3) in parents `parents` (F, 4, 4): the vertical from each
    origin to the foot on its parent's xy-plane (wireframe.py's `_key_vertical`, one frame at a
    time there; here batched over frames) and which frames have one (not degenerate, not zero)."""
    n = np.cross(parents[:, :3, 0], parents[:, :3, 1])
    nn = np.einsum("fi,fi->f", n, n)
    ok = nn >= 1e-24
    k = np.einsum("fi,fi->f", origins - parents[:, :3, 3], n) / np.where(ok, nn, 1.0)
    foot = origins - k[:, None] * n
    ok &= np.linalg.norm(foot - origins, axis=1) >= 1e-9
    return foot, ok


def _keys(lines: list[list[dict]], cams: _Cameras, which: np.ndarray, arrays, o: ir.Object, j: int,
          fmt: Callable[[np.ndarray], dict]) -> None:
    """A key: its axes with their tip crosses, and the vertical to its parent's xy-plane."""
    la, lb = wf.key_segments()
    col = arrays.index(o.name)
    w = arrays.world[which, col]
    parent = o.parent.name if o.parent is not None else None
    if parent is not None and parent in arrays.names:
        pw = arrays.world[which, arrays.index(parent)]
    else:
        pw = np.broadcast_to(np.eye(4), (len(which), 4, 4))
    origins = w[:, :3, 3]
    foot, ok = key_verticals(origins, pw)
    rot = w[:, :3, :3]
    a = np.matmul(la, np.swapaxes(rot, 1, 2)) + origins[:, None, :]
    b = np.matmul(lb, np.swapaxes(rot, 1, 2)) + origins[:, None, :]
    # one extra segment per frame: the vertical, or a zero-length one that the clipper drops
    foot = np.where(ok[:, None], foot, np.nan)
    a = np.concatenate([a, origins[:, None, :]], axis=1)
    b = np.concatenate([b, foot[:, None, :]], axis=1)
    for k, pts in _project_world(cams, which, a, b):
        lines[k].append({"object": j, **fmt(pts)})


__all__ = ["ModelError", "frames", "scene_model", "unique_objects"]
