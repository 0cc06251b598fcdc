"""The thesis camera (§3.1, 3.11-3.12): eye at (-d, 0, 0) in the camera CS, looking along +x, +z up.

The view plane is the camera CS's x = 0 plane. The visible window on it is z in [-1/m, 1/m] and
y in [-(W/H)/m, (W/H)/m] (m the magnification), so the vertical field of view is 2·atan(1/(m·d)) and
pixels are square. Camera +y maps to screen LEFT (3.12: x_screen = x0 - P.y·d/(P.x+d)), +z to up.

Pixel coordinates are continuous: (px, py) with px growing to the right from the image's left edge
and py growing downward from its top edge (image row order), so pixel (col i, row j) covers
[i, i+1) x [j, j+1) and its centre is (i + 0.5, j + 0.5). One unit on the view plane is
`scale = m·H/2` pixels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import ObjectState
from fdd_engine.space import at
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["View", "orthonormalise"]


def orthonormalise(world: Array) -> Array:
    """The camera's world matrix with its basis made orthonormal (Gram-Schmidt, x kept first).

    The camera model needs a rigid frame; a scaled camera CS would otherwise silently change the
    field of view."""
    m = np.array(world, dtype=np.float64, copy=True)
    x = m[:3, 0]
    z = m[:3, 2]
    nx = np.linalg.norm(x)
    if not nx >= 1e-12:  # NaN too
        raise ValueError("camera basis vector x (its viewing direction) is zero or not finite")
    x = x / nx
    z = z - np.dot(z, x) * x
    nz = np.linalg.norm(z)
    if nz < 1e-12:  # z parallel to x: fall back on y
        y = m[:3, 1] - np.dot(m[:3, 1], x) * x
        y = y / max(np.linalg.norm(y), 1e-300)
        z = np.cross(x, y)
    else:
        z = z / nz
    y = np.cross(z, x)
    m[:3, 0], m[:3, 1], m[:3, 2] = x, y, z
    m[3] = (0.0, 0.0, 0.0, 1.0)
    return m


@dataclass(frozen=True)
class View:
    """A camera placed in the world together with the image it produces."""

    world: Array
    """Camera CS -> world, rigid."""
    distance: float
    magnification: float
    width: int
    height: int

    @staticmethod
    def from_state(camera: ObjectState, width: int, height: int) -> View:
        """The view of a camera object; ValueError names the camera when it cannot be used."""
        geom = camera.obj.geometry
        if not isinstance(geom, ir.Camera):
            raise ValueError(f"object '{camera.obj.name}' is not a camera")
        try:
            return View.make(camera.world, geom.distance, geom.magnification, width, height)
        except ValueError as exc:
            raise ValueError(f"camera '{camera.obj.name}': {exc}") from None

    @staticmethod
    def make(world: Array, distance: float, magnification: float, width: int, height: int) -> View:
        if not (distance > 0 and np.isfinite(distance)):
            raise ValueError(f"camera distance must be > 0, got {distance}")
        if not (magnification > 0 and np.isfinite(magnification)):
            raise ValueError(f"camera magnification must be > 0, got {magnification}")
        if width < 1 or height < 1:
            raise ValueError(f"image size must be at least 1x1, got {width}x{height}")
        return View(orthonormalise(np.asarray(world, dtype=np.float64)), float(distance),
                    float(magnification), int(width), int(height))

    # ---------------------------------------------------------------- derived constants

    @property
    def aspect(self) -> float:
        return self.width / self.height

    @property
    def scale(self) -> float:
        """Pixels per unit on the view plane."""
        return self.magnification * self.height / 2.0

    @property
    def half_extent(self) -> tuple[float, float]:
        """(s1, s2): the window's half width (camera y) and half height (camera z) on the view plane."""
        return self.aspect / self.magnification, 1.0 / self.magnification

    @property
    def eye_world(self) -> Array:
        return self.to_world(np.array([[-self.distance, 0.0, 0.0]]))[0]

    @property
    def inverse(self) -> Array:
        return at.invert(self.world)

    # ---------------------------------------------------------------- transforms

    def to_camera(self, pts: Array) -> Array:
        """World points (..., 3) in the camera CS (rigid inverse)."""
        return at.apply_points(self.inverse, np.asarray(pts, dtype=np.float64))

    def to_world(self, pts: Array) -> Array:
        return at.apply_points(self.world, np.asarray(pts, dtype=np.float64))

    def project(self, cam_pts: Array) -> Array:
        """Camera-CS points (..., 3) -> continuous pixel coordinates (..., 2) by 3.11/3.12.

        Only meaningful for points in front of the eye (x > -d); callers clip first (clip.py)."""
        p = np.asarray(cam_pts, dtype=np.float64)
        w = p[..., 0] + self.distance
        k = self.distance / w
        s = self.scale
        px = self.width / 2.0 - p[..., 1] * k * s
        py = self.height / 2.0 - p[..., 2] * k * s
        return np.stack([px, py], axis=-1)

    def pixel_to_plane(self, px: Array, py: Array) -> tuple[Array, Array]:
        """Continuous pixel coordinates -> (y, z) on the view plane (the inverse of `project` there)."""
        s = self.scale
        return (self.width / 2.0 - np.asarray(px)) / s, (self.height / 2.0 - np.asarray(py)) / s
