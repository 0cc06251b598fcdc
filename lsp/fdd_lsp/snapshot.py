"""The scene in wireframe at one time, for the hover of a state or a cut: the engine's wireframe
segments (fdd_engine.render.wireframe) drawn from a camera, one object highlighted.

Objects are drawn dim and the hovered one bright so that it stands out whatever its colour; the
active camera itself is not drawn (it is the view).
"""

from __future__ import annotations

import numpy as np

from fdd_engine.frame import FrameState
from fdd_engine.render import wireframe as wf
from fdd_engine.render.camera import View
from fdd_engine.render.clip import NEAR_FACTOR
from fdd_engine.space import at
from fdd_engine.time import evaluate_frame
from fdd_engine.time.positioning import target_basis
from fdd_engine.time.scene import DEFAULT_VIEW
from fdd_lang import ir
from fdd_lsp import canvas as cv

WIDTH, HEIGHT = 240, 180
OBJECT: cv.Colour = (0.62, 0.64, 0.68)
_STAR_PX = 4.0


def fitted_view(points: np.ndarray, width: int, height: int, magnification: float = 2.0) -> View:
    """A camera looking along the engine's default view direction that frames `points` (N, 3)
    (their bounding sphere fits the narrower field of view), as the default camera does for a
    whole scene; here for any set of points, e.g. one object's path."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if pts.shape[0] == 0:
        pts = np.zeros((1, 3))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.5)
    d, m = 1.0, magnification
    half = min(np.arctan(1.0 / (m * d)), np.arctan((width / height) / (m * d)))
    view = np.asarray(DEFAULT_VIEW, dtype=np.float64)
    view /= np.linalg.norm(view)
    eye = centre - view * (1.1 * radius / np.sin(half))
    basis = target_basis(view[None, :])[0]
    world = at.from_basis(basis[:, 0], basis[:, 1], basis[:, 2], eye + d * view)
    return View.make(world, d, m, width, height)


def project_points(view: View, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel positions (N, 2) of world points and whether each lies in front of the eye."""
    cam = view.to_camera(np.asarray(pts, dtype=np.float64).reshape(-1, 3))
    front = cam[:, 0] > -NEAR_FACTOR * view.distance
    return view.project(np.where(front[:, None], cam, 0.0)), front


def star(img: cv.Image, view: View, origin: np.ndarray, colour: cv.Colour) -> None:
    p, front = project_points(view, origin[None, :])
    if not front[0]:
        return
    ang = np.pi * np.arange(4) / 4
    d = _STAR_PX * np.stack([np.cos(ang), np.sin(ang)], -1)
    cv.lines(img, p[0] - d, p[0] + d, colour)


def draw_frame(img: cv.Image, view: View, frame: FrameState, highlight: str | None, floor: bool = True,
               skip: str | None = None) -> None:
    """Every existing object of `frame` (but `skip`) from `view`; `highlight` drawn last, bright."""
    if floor:
        wf.draw_segments(img, view, wf.floor_segments(wf.FLOOR_QUADS), cv.GRID)
    hot = None
    for s in frame.objects:
        if not s.exists or s.obj.name == skip:
            continue
        if s.obj.name == highlight:
            hot = s
            continue
        _draw_object(img, view, frame, s, OBJECT)
    if hot is not None:
        _draw_object(img, view, frame, hot, cv.HIGHLIGHT)


def _draw_object(img: cv.Image, view: View, frame: FrameState, s, colour: cv.Colour) -> None:
    if s.obj.kind == "light":
        star(img, view, np.asarray(s.world)[:3, 3], colour)
        return
    wf.draw_segments(img, view, wf.object_segments(s, frame, view.aspect), colour)


def scene_at(scene: ir.Scene, t: float, highlight: str | None = None, camera: str | None = None,
             width: int = WIDTH, height: int = HEIGHT) -> tuple[np.ndarray, str]:
    """The scene at t from `camera` (default: the cut list's active camera, or the engine's default
    camera), `highlight` bright; returns the image and the camera's name. A label gives t."""
    frame = evaluate_frame(scene, t)
    cam = frame.camera
    if camera is not None:
        found = [s for s in frame.objects if s.obj.name == camera]
        if not found or found[0].obj.kind != "camera":
            raise ValueError(f"no camera named {camera!r}")
        cam = found[0]
    view = View.from_state(cam, width, height)
    img = cv.canvas(width, height)
    draw_frame(img, view, frame, highlight, skip=cam.obj.name)
    cv.text(img, f"t={cv.number(t)}s", 4, 4, cv.TEXT)
    return img, cam.obj.name
