"""Scene-level evaluation (thesis B.2.3.6, D.1.2-D.1.4): cut list, default camera, ambient, duration,
frame sampling, and the `evaluate_frame(s)` entry points the renderers use.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState, ObjectState, SurfaceBlend
from fdd_engine.space import at
from fdd_engine.space.curves import path_for
from fdd_engine.time.context import EvalContext, EvalError
from fdd_engine.time.params import ambient_values, effective_objects
from fdd_engine.time.positioning import target_basis
from fdd_engine.time.surfaces import surface_at
from fdd_lang import ir

Array = NDArray[np.float64]

#: Ambient light when the scene sets none (thesis D.1.4: an "Ambient" object every scene has).
DEFAULT_AMBIENT = (0.1, 0.1, 0.1)
#: Duration of a scene with settings.duration unset whose tracks all end at time 0.
STATIC_DURATION = 10.0
#: The synthesized camera looks from this direction (from the eye towards the scene's centre).
DEFAULT_VIEW = (3.0, 2.0, -1.5)
DEFAULT_CAMERA_NAME = "default_camera"
#: Default camera: eye distance d and magnification m; the vertical field of view is 2 atan(1/(m d)).
DEFAULT_DISTANCE = 1.0
DEFAULT_MAGNIFICATION = 2.0
_SAMPLES = 33
_VISIBLE = frozenset({"sphere", "cylinder", "plane", "hermite", "bspline", "parabola"})

__all__ = [
    "DEFAULT_AMBIENT",
    "FrameArrays",
    "active_camera",
    "ambient",
    "default_camera",
    "evaluate_frame",
    "evaluate_frame_states",
    "evaluate_frames",
    "evaluate_objects",
    "frame_times",
    "scene_duration",
]


@dataclass(frozen=True)
class FrameArrays:
    """A frame range evaluated at once: world[k, j] is object names[j] at times[k]."""

    names: tuple[str, ...]
    times: Array
    world: Array
    exists: NDArray[np.bool_]

    def index(self, name: str) -> int:
        return self.names.index(name)


# --------------------------------------------------------------------------- time


def scene_duration(scene: ir.Scene) -> float:
    """settings.duration, else the latest end of any AT, surface or parameter state or cut, else 10 s for a
    scene where nothing happens after time 0."""
    if scene.settings.duration is not None:
        return float(scene.settings.duration)
    ends = [s.tb for o in scene.objects for s in o.track]
    ends += [s.tb for o in scene.objects for s in o.surface]
    ends += [c.time for c in scene.cuts]
    ends += [s.tb for o in scene.objects for tr in o.param_tracks for s in tr.states]
    ends += [s.tb for tr in scene.settings.param_tracks for s in tr.states]
    last = max(ends, default=0.0)
    return float(last) if last > 0 else STATIC_DURATION


def frame_times(start: float, end: float, n: int, cyclic: bool) -> Array:
    """Frame times of a film over [start, end] (D.1)/(D.2). The thesis prints both with /(n - 1);
    a cyclic film must not repeat its first frame at the end, so there the step is (end - start)/n
    and `end` itself is left out. One frame is at `start`."""
    if n < 1:
        raise ValueError(f"a film needs at least one frame, got {n}")
    i = np.arange(n, dtype=np.float64)
    if cyclic:
        return start + i * ((end - start) / n)
    if n == 1:
        return np.array([float(start)])
    return start + i * ((end - start) / (n - 1))


def ambient(scene: ir.Scene, t: float = 0.0) -> tuple[float, float, float]:
    """The ambient light at t: the scene's `ambient` track, else its setting, else DEFAULT_AMBIENT."""
    return ambient_values(scene, np.array([float(t)]), DEFAULT_AMBIENT)[0]


def active_camera(scene: ir.Scene, t: float) -> str | None:
    """The cut list's camera at t (the last cut at or before t; before the first cut, the first
    cut's camera); with no cuts the first declared camera; None when the scene has no camera."""
    if scene.cuts:
        cuts = sorted(scene.cuts, key=lambda c: c.time)
        name = cuts[0].camera.name
        for c in cuts:
            if c.time <= t:
                name = c.camera.name
        return name
    for o in scene.objects:
        if o.kind == "camera":
            return o.name
    return None


# --------------------------------------------------------------------------- evaluation


def _names(scene: ir.Scene) -> tuple[str, ...]:
    seen: dict[str, None] = {}
    for o in scene.objects:
        seen.setdefault(o.name, None)
    return tuple(seen)


def evaluate_objects(scene: ir.Scene, names: list[str] | tuple[str, ...], times: Array) -> FrameArrays:
    """Selective evaluation: only `names` and what they depend on are evaluated."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    ctx = EvalContext(scene)
    res = ctx.evaluate(names, t)
    n, m = t.shape[0], len(names)
    # Filled object by object into contiguous (M, N) blocks, handed out as an (N, M) view.
    world = np.empty((m, n, 4, 4))
    exists = np.empty((m, n), dtype=bool)
    picks: dict[int, NDArray[np.intp] | None] = {}  # per time set (a group's members share one)
    for j, name in enumerate(names):
        r = res[name]
        key = id(r.times)
        if key not in picks:
            same = r.times.shape == t.shape and np.array_equal(r.times, t)
            picks[key] = None if same else np.searchsorted(r.times, t)
        k = picks[key]
        if k is None:
            world[j], exists[j] = r.world, r.exists
        else:
            world[j], exists[j] = r.world[k], r.exists[k]
    return FrameArrays(tuple(names), t, world.transpose(1, 0, 2, 3), exists.T)


def evaluate_frames(scene: ir.Scene, times: Array) -> FrameArrays:
    """Every declared object (declaration order) at every time, vectorised over the time axis."""
    return evaluate_objects(scene, _names(scene), times)


def _take(arrays: FrameArrays, sl: slice) -> FrameArrays:
    return FrameArrays(arrays.names, arrays.times[sl], arrays.world[sl], arrays.exists[sl])


def evaluate_frame_states(scene: ir.Scene, times: Array) -> list[FrameState]:
    """`evaluate_frame` for many times with one vectorised evaluation (what a film renderer wants).
    A scene without a camera gets its default camera from the same evaluation: its sample times
    are evaluated along with `times`, so every object is evaluated once per call."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    first = {o.name: o for o in reversed(scene.objects)}
    names = _names(scene)
    objs = [first[n] for n in names]
    default = None
    if any(o.kind == "camera" for o in objs):
        arrays = evaluate_objects(scene, names, t)
    else:
        both = evaluate_objects(scene, names, np.concatenate((t, _camera_samples(scene))))
        arrays = _take(both, slice(0, t.shape[0]))
        default = _default_camera_from(scene, _take(both, slice(t.shape[0], None)))
    out = []
    at_t = [effective_objects(o, arrays.times) for o in objs]  # each parameter track at each time
    ambients = ambient_values(scene, arrays.times, DEFAULT_AMBIENT)
    for k, tk in enumerate(arrays.times.tolist()):
        states = tuple(ObjectState(at_t[j][k], arrays.world[k, j].copy(), bool(arrays.exists[k, j]),
                                   surface_at(o.surface, tk)) for j, o in enumerate(objs))
        cam_name = active_camera(scene, tk)
        if cam_name is None:
            assert default is not None
            camera = default
        else:
            try:
                camera = states[arrays.index(cam_name)]
            except ValueError:
                raise EvalError(f"the cut list names {cam_name!r}, which is not defined") from None
        out.append(FrameState(tk, states, camera, ambients[k], scene.settings))
    return out


def evaluate_frame(scene: ir.Scene, t: float) -> FrameState:
    """The scene at time t: every object's world transform, existence and surface, the active
    camera (a synthesized default camera when the scene has none) and the ambient light."""
    return evaluate_frame_states(scene, np.array([float(t)]))[0]


# --------------------------------------------------------------------------- default camera


def _local_points(o: ir.Object) -> tuple[Hashable, Array] | None:
    """A key for the shape and the local points that bound what the renderers draw of `o`."""
    g = o.geometry
    if isinstance(g, ir.Sphere):
        r = g.radius
        return ("sphere", r), np.array([[x, y, z] for x in (-r, r) for y in (-r, r) for z in (-r, r)])
    if isinstance(g, ir.Cylinder):
        r = g.radius
        return (("cylinder", r, g.height),
                np.array([[x, y, z] for x in (-r, r) for y in (-r, r) for z in (0.0, g.height)]))
    if isinstance(g, ir.Plane):
        hw, hd = g.width / 2, g.depth / 2
        return ("plane", hw, hd), np.array([[x, y, 0.0] for x in (-hw, hw) for y in (-hd, hd)])
    if o.kind in _VISIBLE:
        path = path_for(g)
        if path is not None:
            return (id(o), np.asarray(path.point(np.linspace(0.0, 1.0, 17)), dtype=np.float64))
    return None


def _visible_points(scene: ir.Scene, arrays: FrameArrays) -> Array:
    """World points bounding what the renderers draw, over all sampled times. Objects of one shape
    are transformed together (a scene may hold a thousand equal spheres)."""
    first = {o.name: o for o in reversed(scene.objects)}
    shapes: dict[Hashable, tuple[Array, list[Array]]] = {}
    varying: dict[tuple[int, ...], tuple[list[Array], list[Array]]] = {}  # local points, world per sample
    origins: list[Array] = []
    for j, name in enumerate(arrays.names):
        w = arrays.world[arrays.exists[:, j], j]
        if w.shape[0] == 0:
            continue
        origins.append(w[:, :3, 3])
        obj = first[name]
        if obj.param_tracks:  # the shape changes over time: its bounds at each sample that exists
            now = effective_objects(obj, arrays.times[arrays.exists[:, j]])
            for o, wk in zip(now, w, strict=True):
                found = _local_points(o)
                if found is not None:
                    locs, worlds = varying.setdefault(found[1].shape, ([], []))
                    locs.append(found[1])
                    worlds.append(wk)
            continue
        found = _local_points(obj)
        if found is not None:
            shapes.setdefault(found[0], (found[1], []))[1].append(w)
    pts = []
    for local, ws in shapes.values():
        w = np.concatenate(ws)
        pts.append(at.apply_points(w, np.broadcast_to(local, (w.shape[0], *local.shape))).reshape(-1, 3))
    for locs, worlds in varying.values():  # one transform per point count (8 for boxes, 4 for planes)
        pts.append(at.apply_points(np.stack(worlds), np.stack(locs)).reshape(-1, 3))
    if pts:
        return np.concatenate(pts)
    if origins:
        return np.concatenate(origins)
    return np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])


def _camera_samples(scene: ir.Scene) -> Array:
    return frame_times(0.0, scene_duration(scene), _SAMPLES, False)


def default_camera(scene: ir.Scene) -> ObjectState:
    """A static camera that frames the bounding box of everything drawable over the whole duration,
    looking along DEFAULT_VIEW with +z up; it fits the box's bounding sphere in the narrower of the
    vertical and horizontal fields of view."""
    return _default_camera_from(scene, evaluate_frames(scene, _camera_samples(scene)))


def _default_camera_from(scene: ir.Scene, arrays: FrameArrays) -> ObjectState:
    """The default camera from every declared object evaluated at `_camera_samples`."""
    pts = _visible_points(scene, arrays)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.5)
    d, m = DEFAULT_DISTANCE, DEFAULT_MAGNIFICATION
    aspect = scene.settings.width / scene.settings.height if scene.settings.height else 1.0
    half = min(np.arctan(1.0 / (m * d)), np.arctan(aspect / (m * d)))
    view = np.asarray(DEFAULT_VIEW, dtype=np.float64)
    view /= np.linalg.norm(view)
    eye = centre - view * (1.05 * radius / np.sin(half))
    origin = eye + d * view  # the eye sits at (-d, 0, 0) in the camera's CS
    basis = target_basis(view[None, :])[0]
    world = at.from_basis(basis[:, 0], basis[:, 1], basis[:, 2], origin)
    obj = ir.Object(DEFAULT_CAMERA_NAME, ir.Camera(distance=d, magnification=m))
    return ObjectState(obj, world, True, SurfaceBlend(ir.DEFAULT_SURFACE))
