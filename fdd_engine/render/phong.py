"""The Phong ray tracer (thesis §3.3, 3.15): one primary ray per sample, shadow rays to every light.

Outgoing colour at a hit, in linear RGB (docs/render.md):

    C = ke + kd·A + Σ_lights visible (kd·max(0, N·L) + ks·max(0, R·V)^n) · Li · falloff(|L|²)

ke emission, kd diffuse, ks specular, n exponent (from the surface state, a texture giving kd),
A the frame's ambient colour, Li a light's colour × intensity, R the light direction mirrored at the
normal, V the direction to the eye; the specular term is counted only where N·L > 0. Surfaces are
two-sided (N is turned toward the viewer). A blended surface (a, b, w) is shaded with both states at
the hit and mixed as (1 - w)·C_a + w·C_b (thesis 2.25). Rays that hit nothing get the background.

`render_phong` packs the frame into arrays (packed.flatten) and runs the compiled C kernel
(kernel.c) over the image rows, on as many threads as threads.threads() says (one, the calling
thread, in a film worker). The `reference` variant of the same kernel does no culling and takes no
shortcut; tests compare the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState
from fdd_engine.render.camera import View
from fdd_engine.render.errors import RenderError
from fdd_engine.render.kernel import ext
from fdd_engine.render.packed import flatten
from fdd_engine.render.textures import PictureCache
from fdd_engine.render.threads import threads
from fdd_engine.shapes import primitives
from fdd_engine.shapes.tube import TUBE_RADIUS

__all__ = ["BACKGROUND", "VARIANTS", "PhongOptions", "render_phong", "salt"]

#: Colour of rays that hit nothing (linear RGB): black, as in Mitsuba with no environment light.
BACKGROUND = (0.0, 0.0, 0.0)
#: "fast": the production kernels; "reference": the same kernels with every shortcut off (tests).
VARIANTS = ("fast", "reference")


@dataclass(frozen=True)
class PhongOptions:
    spp: int = 1
    seed: int = 0
    shadows: bool = True
    falloff: str = "none"
    """A key of packed.FALLOFF_CODES."""
    background: tuple[float, float, float] = BACKGROUND
    base_dir: Path | None = None
    """Folder that relative picture paths are read from (the scene file's folder)."""
    tube_radius: float = TUBE_RADIUS
    variant: str = "fast"
    """One of VARIANTS."""


def salt(axis: int, seed: int) -> int:
    """The per-axis key term of the sampling hash (kernel.c: uniform): (axis·0x27D4EB2F + seed) mod
    2^32, computed with Python integers so that any seed, negative or huge, is well defined."""
    return (axis * 0x27D4EB2F + seed) & 0xFFFFFFFF


def render_phong(frame: FrameState, width: int, height: int, options: PhongOptions = PhongOptions()
                 ) -> NDArray[np.float32]:
    """The frame as a linear RGB image (height, width, 3), float32."""
    if options.spp < 1:
        raise RenderError(f"spp must be >= 1, got {options.spp}")
    if options.variant not in VARIANTS:
        raise RenderError(f"unknown Phong variant '{options.variant}' (known: {', '.join(VARIANTS)})")
    try:
        view = View.from_state(frame.camera, width, height)
    except ValueError as exc:
        raise RenderError(str(exc)) from None
    prims = primitives(frame.objects, options.tube_radius)
    scene = flatten(frame, view, prims, PictureCache(options.base_dir), options.falloff, options.background)
    spp = int(options.spp)
    nx = int(math.ceil(math.sqrt(spp)))
    ny = int(math.ceil(spp / nx))
    image = np.empty((height, width, 3), dtype=np.float32)
    try:
        ext.render(image, scene.camera, spp, nx, ny, salt(1, options.seed),
                   salt(2, options.seed), scene.prim_i, scene.prim_f, scene.seg, scene.chunk,
                   scene.node_f, scene.node_i, scene.order,
                   scene.state_i, scene.state_f, scene.pixels, scene.pic_meta, scene.lights, scene.ambient,
                   scene.background, bool(options.shadows), scene.falloff, options.variant == "reference",
                   threads())
    except ValueError as exc:  # a code or index the kernel does not know: flatten let it through
        raise RenderError(f"the render kernel refused the packed frame: {exc}") from None
    return image
