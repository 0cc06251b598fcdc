"""The JIT (numba) engine of the Phong ray tracer: same image as the numpy path, much faster.

`render_jit` packs the frame into arrays (jit_scene.flatten) and runs one numba kernel over the
image rows: in parallel over Numba's threads (jit_kernels.render_kernel), or, where this thread may
use only one (a film worker), on this thread alone (render_kernel_serial; both call one row
function). A row needs only a few spp-long scratch arrays, so memory is the output image plus the
packed scene at any resolution. The numpy path (phong.py) stays the reference: tests/test_render_jit*.py
render varied scenes both ways and compare them.

`try_render` is what `render_phong` calls for engine "jit"/"auto": it returns None, after logging
the reason, when the frame needs something the kernels do not implement (jit_scene.JitUnsupported:
an unknown falloff, an unknown or missing texture name, a picture without a name or that cannot be
read, a primitive class without a kernel, non-finite camera or primitive parameters) so the caller
falls back to the numpy path, which then reports bad input exactly as it always did.
"""

from __future__ import annotations

import functools
import logging
import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState
from fdd_engine.render.camera import View
from fdd_engine.render.jit_scene import JitUnsupported, flatten
from fdd_engine.render.materials import RenderError
from fdd_engine.render.shapes import Tracer
from fdd_engine.render.textures import PictureCache

if TYPE_CHECKING:
    from fdd_engine.render.phong import PhongOptions

__all__ = ["JitUnsupported", "numba_available", "render_jit", "try_render"]

log = logging.getLogger(__name__)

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


@functools.cache
def numba_available() -> bool:
    """Whether numba imports here (what engine "auto" decides on)."""
    try:
        import numba  # noqa: F401
    except Exception:  # ImportError, or a numba that does not match this numpy
        return False
    return True


def _salt(salt: int, seed: int) -> np.uint64:
    """camera._uniform's per-axis key term, precomputed with Python integers as there."""
    return np.uint64((salt * 0x27D4EB2F + seed) & 0xFFFFFFFF)


def render_jit(frame: FrameState, width: int, height: int, options: PhongOptions) -> NDArray[np.float32]:
    """The frame as render_phong's numpy path draws it; JitUnsupported when some part has no kernel."""
    import numba  # only when the engine is used

    from fdd_engine.render import jit_kernels as kern

    try:
        view = View.from_state(frame.camera, width, height)
    except ValueError as exc:
        raise RenderError(str(exc)) from None
    tracer = Tracer.from_states(frame.objects, options.tube_radius)
    scene = flatten(frame, view, tracer, PictureCache(options.base_dir), options.falloff, options.background)
    spp = int(options.spp)
    nx = int(math.ceil(math.sqrt(spp)))
    ny = int(math.ceil(spp / nx))
    image = np.empty((height, width, 3), dtype=np.float32)
    args = (image, scene.camera, spp, nx, ny, _salt(1, options.seed), _salt(2, options.seed), scene.prim_i,
            scene.prim_f, scene.seg, scene.chunk, scene.state_i, scene.state_f, scene.pixels, scene.pic_meta,
            scene.lights, scene.ambient, scene.background, bool(options.shadows), scene.falloff)
    if numba.get_num_threads() == 1:  # a film worker: no OpenMP at all (jit_kernels.render_kernel_serial)
        kern.render_kernel_serial(*args)
        return image
    kern.render_kernel(*args, row_stride(height))
    return image


def try_render(frame: FrameState, width: int, height: int,
               options: PhongOptions) -> NDArray[np.float32] | None:
    """render_jit, or None (reason logged at INFO) when the frame must go to the numpy path."""
    try:
        return render_jit(frame, width, height, options)
    except JitUnsupported as exc:
        log.info("phong: JIT engine not used for this frame (%s); rendering with numpy", exc)
        return None
