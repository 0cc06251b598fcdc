"""The path view of an object hover: its world path over the scene duration in wireframe from a
fitted view, the keys (each AT state's position at its start) marked and numbered, the parent's
axes drawn (the world's when it has none), over a faint floor grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd_engine.render import wireframe as wf
from fdd_engine.time import evaluate_objects
from fdd_lang import ir
from fdd_lsp import canvas as cv
from fdd_lsp.snapshot import fitted_view, project_points

WIDTH, HEIGHT = 320, 200
SAMPLES = 240
PATH: cv.Colour = (0.95, 0.55, 0.15)
KEY: cv.Colour = (0.2, 0.85, 0.85)
_AXIS_FRACTION = 0.25  # the parent's axes are this fraction of the path's extent (at least 0.5 m)


@dataclass(frozen=True)
class PathView:
    image: np.ndarray
    keys: tuple[tuple[float, float], ...]  # pixel position of each numbered key (state order)


def path_view(scene: ir.Scene, name: str, duration: float, highlight: int | None = None,
              width: int = WIDTH, height: int = HEIGHT) -> PathView:
    """`highlight` is the index of the AT state whose key is drawn bright."""
    obj = scene.object(name)
    if obj is None:
        raise ValueError(f"no object named {name!r}")
    times = np.linspace(0.0, duration, SAMPLES)
    key_times = np.array([st.ta for st in obj.track], dtype=np.float64)
    wanted = [name] + ([obj.parent.name] if obj.parent is not None else [])
    arrays = evaluate_objects(scene, wanted, np.concatenate([times, key_times]))
    n = SAMPLES
    world, exists = arrays.world[:, 0], arrays.exists[:, 0]
    origins = world[:, :3, 3]
    if obj.parent is not None:
        pw, pe = arrays.world[:n, 1], arrays.exists[:n, 1]
        k = int(np.argmax(pe)) if np.any(pe) else 0
        parent = pw[k]
    else:
        parent = np.eye(4)
    path_pts = origins[:n][exists[:n]]
    key_pts = origins[n:]
    key_ok = exists[n:]
    extent_pts = np.concatenate([path_pts, key_pts[key_ok], parent[None, :3, 3]])
    lo, hi = extent_pts.min(axis=0), extent_pts.max(axis=0)
    axis_len = max(_AXIS_FRACTION * float(np.linalg.norm(hi - lo)), 0.5)
    tips = parent[:3, 3][None, :] + axis_len * parent[:3, :3].T
    view = fitted_view(np.concatenate([extent_pts, tips]), width, height)
    img = cv.canvas(width, height)
    wf.draw_segments(img, view, wf.floor_segments(wf.FLOOR_QUADS), cv.GRID)
    o = parent[:3, 3]
    for i in range(3):
        wf.draw_segments(img, view, (o[None, :], tips[i][None, :]), cv.AXES[i])
    # the path: consecutive existing samples joined
    ok = exists[:n]
    seg = ok[:-1] & ok[1:]
    if np.any(seg):
        wf.draw_segments(img, view, (origins[:n - 1][seg], origins[1:n][seg]), PATH)
    keys: list[tuple[float, float]] = []
    pix, front = project_points(view, key_pts) if len(key_pts) else (np.zeros((0, 2)), np.zeros(0, bool))
    for i in range(len(key_pts)):
        if not (key_ok[i] and front[i]):
            keys.append((float("nan"), float("nan")))
            continue
        x, y = float(pix[i, 0]), float(pix[i, 1])
        keys.append((x, y))
        colour = cv.HIGHLIGHT if highlight == i else KEY
        r = 3 if highlight == i else 2  # a filled square of side 2r + 1 pixels, centred on the key
        cx, cy = int(x), int(y)
        cv.fill(img, cx - r, cy - r, cx + r + 1, cy + r + 1, colour)
        cv.text(img, str(i + 1), x + 5, y - 8, colour)
    cv.text(img, f"0-{cv.number(duration)}s", 4, 4, cv.TEXT)
    return PathView(img, tuple(keys))
