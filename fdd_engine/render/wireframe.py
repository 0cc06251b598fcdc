"""Wireframe rendering (thesis §3.2, B.3.8.3): primitives sampled in their parameter space, drawn as
antialiased lines after 3D clipping (clip.py).

What each object becomes (docs/render.md gives the numbers):
  sphere    meridians and parallels of Table 3.1's (θ, φ)
  cylinder  rings at both ends and lines along the axis
  plane     its rectangle with a grid of interior lines
  path      its curve as a polyline
  key       its CS: the three basis vectors with a small cross at each tip, and the vertical from
            its origin to its parent's xy-plane (§3.2.3)
  light     a small star, a fixed size on screen
  camera    a small frustum (eye to window corners); the active camera is not drawn
Optional: the floor grid (1 m spacing, D.1.1) and traces (an object's origin over time).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState, ObjectState
from fdd_engine.render.camera import View
from fdd_engine.render.clip import NEAR_FACTOR, clip_segments
from fdd_engine.render.errors import RenderError
from fdd_engine.render.raster import composite, line_coverage
from fdd_engine.shapes import shape_of
from fdd_engine.shapes.segments import Segments, concat, polyline
from fdd_engine.space import at
from fdd_lang import ir

Array = NDArray[np.float64]
Colour = tuple[float, float, float]

__all__ = ["WireframeOptions", "object_segments", "render_wireframe", "draw_segments"]

KEY_AXIS = 0.5
KEY_CROSS = 0.06
CAMERA_SIZE = 0.5
LIGHT_STAR_PX = 5.0
LIGHT_RAYS = 8
FLOOR_QUADS = 10
#: Extra border (pixels) kept by the clipper so antialiased lines reach the image edge.
CLIP_MARGIN_PX = 2.0

BACKGROUND: Colour = (0.0, 0.0, 0.0)
KEY_COLOUR: Colour = (0.0, 0.8, 0.8)
LIGHT_COLOUR: Colour = (1.0, 0.9, 0.2)
CAMERA_COLOUR: Colour = (0.9, 0.3, 0.9)
FLOOR_COLOUR: Colour = (0.25, 0.25, 0.35)
TRACE_COLOUR: Colour = (1.0, 0.55, 0.1)

Trace = Array | Callable[[Array], Array]
"""A precomputed world polyline (N, 3), or times (N,) -> world positions (N, 3)."""


@dataclass(frozen=True)
class WireframeOptions:
    floor: bool = False
    floor_quads: int = FLOOR_QUADS
    traces: Mapping[str, Trace] = field(default_factory=dict)
    trace_samples: int = 200
    trace_span: tuple[float, float] | None = None
    """Time interval of callable traces; default [0, settings.duration] (or [0, 1])."""
    background: Colour = BACKGROUND


# --------------------------------------------------------------------------- sampling


def key_segments() -> Segments:
    """The CS axes (unit basis vectors scaled to KEY_AXIS) with a small cross at each tip, in the key's CS."""
    e = np.eye(3)
    a, b = [], []
    for i in range(3):
        tip = KEY_AXIS * e[i]
        a.append(np.zeros(3))
        b.append(tip)
        for j in range(3):
            if j != i:
                a.append(tip - KEY_CROSS * e[j])
                b.append(tip + KEY_CROSS * e[j])
    return np.array(a), np.array(b)


def camera_segments(cam: ir.Camera, aspect: float) -> Segments:
    s1, s2 = aspect / cam.magnification, 1.0 / cam.magnification
    eye = np.array([-cam.distance, 0.0, 0.0])
    corners = np.array([[0, s1, s2], [0, -s1, s2], [0, -s1, -s2], [0, s1, -s2]], dtype=np.float64)
    k = min(1.0, CAMERA_SIZE / max(cam.distance, s1, s2))
    eye, corners = eye * k, corners * k
    up = np.array([[0, 0.4 * s1, s2], [0, 0, 1.4 * s2], [0, -0.4 * s1, s2]]) * k  # "this way up"
    a = np.concatenate([np.repeat(eye[None], 4, 0), corners, up[:2]])
    b = np.concatenate([corners, np.roll(corners, -1, 0), up[1:]])
    return a, b


def object_segments(s: ObjectState, frame: FrameState | None = None, aspect: float = 4 / 3) -> Segments:
    """World-space segments of one object (empty for lights, drawn in screen space instead); the
    outline of a drawable kind comes from its shape module (fdd_engine.shapes)."""
    g = s.obj.geometry
    local: Segments
    if isinstance(g, ir.Key):
        local = key_segments()
    elif isinstance(g, ir.Camera):
        local = camera_segments(g, aspect)
    elif isinstance(g, ir.Light):
        return concat([])
    else:
        local = shape_of(g.kind).outline(g)
    w = np.asarray(s.world, dtype=np.float64)
    a, b = at.apply_points(w, local[0]), at.apply_points(w, local[1])
    if isinstance(g, ir.Key):
        v = _key_vertical(s, frame)
        if v is not None:
            a, b = np.concatenate([a, v[0]]), np.concatenate([b, v[1]])
    return a, b


def _key_vertical(s: ObjectState, frame: FrameState | None) -> Segments | None:
    """The vertical from the key's origin to its parent's xy-plane (the world's when it has none)."""
    parent = np.eye(4)
    if s.obj.parent is not None and frame is not None:
        for o in frame.objects:
            if o.obj.name == s.obj.parent.name:
                parent = np.asarray(o.world, dtype=np.float64)
                break
    origin = np.asarray(s.world, dtype=np.float64)[:3, 3]
    n = np.cross(parent[:3, 0], parent[:3, 1])
    nn = np.dot(n, n)
    if nn < 1e-24:
        return None
    foot = origin - np.dot(origin - parent[:3, 3], n) / nn * n
    if np.linalg.norm(foot - origin) < 1e-9:
        return None
    return origin[None, :], foot[None, :]


def floor_segments(quads: int) -> Segments:
    half = quads / 2.0
    c = np.arange(quads + 1, dtype=np.float64) - half
    z = np.zeros_like(c)
    lo, hi = np.full_like(c, -half), np.full_like(c, half)
    a = np.concatenate([np.stack([c, lo, z], -1), np.stack([lo, c, z], -1)])
    b = np.concatenate([np.stack([c, hi, z], -1), np.stack([hi, c, z], -1)])
    return a, b


# --------------------------------------------------------------------------- drawing


def _object_colour(s: ObjectState) -> Colour:
    st = s.surface.a
    base = np.asarray(st.diffuse if st.kind == "color" else (0.8, 0.8, 0.8), dtype=np.float64)
    c = 0.25 + 0.75 * np.clip(base, 0.0, 1.0)  # never invisible on the dark background
    return float(c[0]), float(c[1]), float(c[2])


def draw_segments(image: NDArray[np.float32], view: View, segments: Segments, colour: Colour) -> None:
    """Clip world segments to the view, project and paint them antialiased onto `image` in place."""
    a, b = segments
    if len(a) == 0:
        return
    inv = view.inverse
    ca, cb = at.apply_points(inv, a), at.apply_points(inv, b)
    s1, s2 = view.half_extent
    m = CLIP_MARGIN_PX / view.scale
    cl = clip_segments(ca, cb, view.distance, s1 + m, s2 + m)
    if not np.any(cl.visible):
        return
    pa = view.project(cl.p0[cl.visible])
    pb = view.project(cl.p1[cl.visible])
    composite(image, line_coverage(pa, pb, view.width, view.height), colour)


def _light_star(image: NDArray[np.float32], view: View, s: ObjectState) -> None:
    """Drawn in screen space (a fixed size, like the thesis's light), only when its centre is
    in front of the near limit and the star can touch the image."""
    p = view.to_camera(np.asarray(s.world, dtype=np.float64)[None, :3, 3])[0]
    if p[0] <= -NEAR_FACTOR * view.distance:
        return
    c = view.project(p[None])[0]
    r = LIGHT_STAR_PX + 1.0
    if not (-r <= c[0] <= view.width + r and -r <= c[1] <= view.height + r):
        return
    ang = np.pi * np.arange(LIGHT_RAYS) / LIGHT_RAYS
    d = LIGHT_STAR_PX * np.stack([np.cos(ang), np.sin(ang)], -1)
    composite(image, line_coverage(c - d, c + d, view.width, view.height), LIGHT_COLOUR)


def _trace_points(tr: Trace, frame: FrameState, options: WireframeOptions) -> Array:
    if callable(tr):
        t0, t1 = options.trace_span or (0.0, frame.settings.duration or 1.0)
        return np.asarray(tr(np.linspace(t0, t1, max(options.trace_samples, 2))), dtype=np.float64)
    return np.asarray(tr, dtype=np.float64)


def render_wireframe(frame: FrameState, width: int, height: int,
                     options: WireframeOptions = WireframeOptions()) -> NDArray[np.float32]:
    """The frame's wireframe as a linear RGB image (height, width, 3), float32."""
    try:
        view = View.from_state(frame.camera, width, height)
    except ValueError as exc:
        raise RenderError(str(exc)) from None
    image = np.empty((height, width, 3), dtype=np.float32)
    image[:] = np.asarray(options.background, dtype=np.float32)
    if options.floor:
        draw_segments(image, view, floor_segments(options.floor_quads), FLOOR_COLOUR)
    for tr in options.traces.values():
        pts = _trace_points(tr, frame, options)
        if pts.ndim == 2 and pts.shape[0] >= 2 and pts.shape[1] == 3:
            draw_segments(image, view, polyline(pts), TRACE_COLOUR)
    active = frame.camera.obj.name
    for s in frame.objects:
        if not s.exists:
            continue
        kind = s.obj.kind
        if kind == "light":
            _light_star(image, view, s)
            continue
        if kind == "camera" and s.obj.name == active:
            continue
        colour = KEY_COLOUR if kind == "key" else CAMERA_COLOUR if kind == "camera" else _object_colour(s)
        draw_segments(image, view, object_segments(s, frame, view.aspect), colour)
    return image
