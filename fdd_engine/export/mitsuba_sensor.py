"""The thesis camera as Mitsuba's `perspective` sensor, with film, filter and sampler.

Our camera: eye at (-d, 0, 0) of its CS, view plane x = 0, window z in [-1/m, 1/m] (camera +z up)
and y in [-(W/H)/m, (W/H)/m] with +y on the screen's LEFT. Mitsuba's sensor looks along +z of its
to_world with +y up and its +x on the image's left (that is what its look_at builds: the first
column is cross(up, dir)). So the sensor frame's columns are (camera y, camera z, camera x) and the
vertical field of view is 2·atan(1/(m·d)), exact for any window aspect because pixels are square.
The camera basis is first made orthonormal by the in-engine renderer's own function (x kept, z made
orthogonal to it, y = z × x), and the eye is placed at distance d along -x of that frame.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export.mitsuba_nodes import Node, matrix
from fdd_engine.frame import FrameState
from fdd_engine.render.camera import View, orthonormalise

Array = NDArray[np.float64]

NEAR_CLIP_FACTOR = 1e-3
"""near_clip = NEAR_CLIP_FACTOR · d: anything in front of the eye is visible, as in-engine."""
FAR_CLIP = 1e7


def vertical_fov_degrees(distance: float, magnification: float) -> float:
    return math.degrees(2.0 * math.atan(1.0 / (magnification * distance)))


def sensor_to_world(camera_world: Array, distance: float) -> Array:
    """Mitsuba sensor frame (columns: image-left, up, forward, eye) in world coordinates."""
    c = orthonormalise(np.asarray(camera_world, dtype=np.float64).reshape(4, 4))
    eye = c[:3, 3] - distance * c[:3, 0]
    out = np.eye(4)
    out[:3, 0], out[:3, 1], out[:3, 2], out[:3, 3] = c[:3, 1], c[:3, 2], c[:3, 0], eye
    return out


def sensor_node(frame: FrameState, width: int, height: int, spp: int, rfilter: str = "box") -> Node:
    view = View.from_state(frame.camera, width, height)  # the in-engine camera's checks and basis
    d, m = view.distance, view.magnification
    if spp < 1:
        raise ValueError(f"spp must be >= 1, got {spp}")
    if rfilter not in ("box", "gaussian"):
        raise ValueError(f"rfilter must be 'box' or 'gaussian', got {rfilter!r}")
    return {
        "type": "perspective",
        "fov": vertical_fov_degrees(d, m),
        "fov_axis": "y",
        "near_clip": NEAR_CLIP_FACTOR * d,
        "far_clip": FAR_CLIP,
        "to_world": matrix(sensor_to_world(view.world, d)),
        "film": {"type": "hdrfilm", "width": int(width), "height": int(height), "pixel_format": "rgb",
                 "component_format": "float32", "rfilter": {"type": rfilter}},
        "sampler": {"type": "independent", "sample_count": int(spp)},
    }
