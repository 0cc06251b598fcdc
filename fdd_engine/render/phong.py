"""The Phong ray tracer (thesis §3.3, 3.15): one primary ray per sample, shadow rays to every light.

Outgoing colour at a hit, in linear RGB (docs/render.md):

    C = ke + kd·A + Σ_lights visible (kd·max(0, N·L) + ks·max(0, R·V)^n) · Li · falloff(|L|²)

ke emission, kd diffuse, ks specular, n exponent (from the surface state, a texture giving kd),
A the frame's ambient colour, Li a light's colour × intensity, R the light direction mirrored at the
normal, V the direction to the eye; the specular term is counted only where N·L > 0. Surfaces are
two-sided (N is turned toward the viewer). A blended surface (a, b, w) is shaded with both states at
the hit and mixed as (1 - w)·C_a + w·C_b (thesis 2.25). Rays that hit nothing get the background.

`render_phong` packs the frame into arrays (jit_scene.flatten) and runs the compiled kernel
(jit_kernels) over the image rows: in parallel over Numba's threads, or, where this thread may use
only one (a film worker), on this thread alone. The `reference` variant of the same kernels does no
culling and takes no shortcut; tests compare the two.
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
from fdd_engine.render.jit_scene import flatten
from fdd_engine.render.textures import PictureCache
from fdd_engine.shapes import primitives
from fdd_engine.shapes.tube import TUBE_RADIUS

__all__ = ["BACKGROUND", "VARIANTS", "PhongOptions", "render_phong", "row_stride"]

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
    """A key of jit_scene.FALLOFF_CODES."""
    background: tuple[float, float, float] = BACKGROUND
    base_dir: Path | None = None
    """Folder that relative picture paths are read from (the scene file's folder)."""
    tube_radius: float = TUBE_RADIUS
    variant: str = "fast"
    """One of VARIANTS."""


def row_stride(height: int) -> int:
    """The stride s (coprime with height, near height / golden ratio) by which the parallel kernel
    visits rows: iteration i draws row (i * s) mod height. Numba hands each thread one contiguous
    block of iterations (its OpenMP loop is statically scheduled, whatever the chunk size), and
    contiguous rows cost very different amounts (sky against floor); strided, every block holds
    rows from all over the image."""
    s = max(1, round(height / 1.618033988749895))
    while math.gcd(s, height) != 1:
        s += 1
    return s


def salt(axis: int, seed: int) -> np.uint64:
    """The per-axis key term of the sampling hash (jit_kernels.uniform): (axis·0x27D4EB2F + seed) mod
    2^32, computed with Python integers so that any seed, negative or huge, is well defined."""
    return np.uint64((axis * 0x27D4EB2F + seed) & 0xFFFFFFFF)


def render_phong(frame: FrameState, width: int, height: int, options: PhongOptions = PhongOptions()
                 ) -> NDArray[np.float32]:
    """The frame as a linear RGB image (height, width, 3), float32."""
    import numba

    from fdd_engine.render import jit_kernels as kern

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
    args = (image, scene.camera, spp, nx, ny, salt(1, options.seed), salt(2, options.seed), scene.prim_i,
            scene.prim_f, scene.seg, scene.chunk, scene.node_f, scene.node_i, scene.order, scene.state_i,
            scene.state_f, scene.pixels, scene.pic_meta,
            scene.lights, scene.ambient, scene.background, bool(options.shadows), scene.falloff,
            options.variant == "reference")
    if numba.get_num_threads() == 1:  # a film worker: no OpenMP at all (jit_kernels.render_kernel_serial)
        kern.render_kernel_serial(*args)
        return image
    kern.render_kernel(*args, row_stride(height))
    return image
