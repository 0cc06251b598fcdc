"""The Phong ray tracer (thesis §3.3, 3.15): one primary ray per sample, shadow rays to every light.

Outgoing colour at a hit, in linear RGB (docs/render.md):

    C = ke + kd·A + Σ_lights visible (kd·max(0, N·L) + ks·max(0, R·V)^n) · Li · falloff(|L|²)

ke emission, kd diffuse, ks specular, n exponent (from the surface state, a texture giving kd),
A the frame's ambient colour, Li a light's colour × intensity, R the light direction mirrored at the
normal, V the direction to the eye; the specular term is counted only where N·L > 0. Surfaces are
two-sided (N is turned toward the viewer). A blended surface (a, b, w) is shaded with both states at
the hit and mixed as (1 - w)·C_a + w·C_b (thesis 2.25). Rays that hit nothing get the background.

The image is computed in square tiles, so memory stays bounded at any resolution; samples are fixed
per pixel (camera.sample_offsets), so the result does not depend on the tile size.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState
from fdd_engine.render.camera import View, sample_offsets
from fdd_engine.render.lights import FALLOFFS, Falloff, LightSample, PointLight, light_samples, point_lights
from fdd_engine.render.materials import Material, RenderError, evaluate_state
from fdd_engine.render.shapes import TUBE_RADIUS, Tracer
from fdd_engine.render.textures import PictureCache

Array = NDArray[np.float64]

__all__ = ["BACKGROUND", "ENGINES", "PhongOptions", "render_phong", "shade_rays"]

#: Colour of rays that hit nothing (linear RGB): black, as in Mitsuba with no environment light.
BACKGROUND = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PhongOptions:
    spp: int = 1
    tile: int = 64
    seed: int = 0
    shadows: bool = True
    falloff: str = "none"
    """A key of lights.FALLOFFS."""
    background: tuple[float, float, float] = BACKGROUND
    base_dir: Path | None = None
    """Folder that relative picture paths are read from (the scene file's folder)."""
    tube_radius: float = TUBE_RADIUS
    engine: str = "auto"
    """"jit" (numba kernels, fdd_engine.render.jit), "numpy" (this module, the reference) or "auto":
    jit when numba imports and the frame has at least JIT_MIN_SAMPLES pixel-samples, else numpy (a
    cold JIT compiles for ~30-40 CPU-seconds, more than numpy needs for a small frame). A frame the
    JIT cannot draw falls back to numpy (logged)."""


def _falloff(name: str) -> Falloff:
    try:
        return FALLOFFS[name]
    except KeyError:
        raise RenderError(f"unknown light falloff '{name}' (known: {', '.join(FALLOFFS)})") from None


class _Lighting:
    """Light arriving at a batch of hit points, shared by both states of a blended surface."""

    def __init__(self, normals: Array, view_dir: Array, samples: list[LightSample]) -> None:
        self.diffuse = np.zeros_like(normals)
        self._spec: list[tuple[Array, Array]] = []
        for s in samples:
            ndl = np.einsum("ij,ij->i", normals, s.direction)
            lit = ndl > 0
            self.diffuse += s.radiance * np.maximum(ndl, 0.0)[:, None]
            refl = 2.0 * ndl[:, None] * normals - s.direction
            rv = np.where(lit, np.maximum(np.einsum("ij,ij->i", refl, view_dir), 0.0), 0.0)
            self._spec.append((s.radiance, rv))

    def specular(self, exponent: Array, rows: NDArray[np.intp] | slice = slice(None)) -> Array:
        out = np.zeros((len(exponent), 3))
        for rad, rv in self._spec:
            out += rad[rows] * np.power(rv[rows], exponent)[:, None]
        return out


def _colour(m: Material, light: _Lighting, ambient: Array, rows: NDArray[np.intp] | slice) -> Array:
    return m.emission + m.diffuse * (ambient[None, :] + light.diffuse[rows]) + m.specular * light.specular(
        m.exponent, rows)


def shade_rays(tracer: Tracer, lights: list[PointLight], ambient: Array, o: Array, d: Array,
               pictures: PictureCache, options: PhongOptions) -> Array:
    """Colour (N, 3) seen along world rays (o, d); d unit length."""
    n_rays = o.shape[0]
    out = np.broadcast_to(np.asarray(options.background, dtype=np.float64), (n_rays, 3)).copy()
    hit = tracer.intersect(o, d)
    rows = np.nonzero(hit.mask)[0]
    if rows.size == 0:
        return out
    t = hit.t[rows]
    p = o[rows] + t[:, None] * d[rows]
    normals = np.empty_like(p)
    uv = np.empty((rows.size, 2))
    local = np.empty_like(p)
    prim_of = hit.prim[rows]
    order = np.argsort(prim_of, kind="stable")
    bounds = np.flatnonzero(np.diff(prim_of[order])) + 1
    groups = np.split(order, bounds)
    for g in groups:
        prim = tracer.primitives[int(prim_of[g[0]])]
        nrm, loc, tex = prim.surface(p[g], hit.aux[rows][g])
        normals[g], local[g], uv[g] = nrm, loc, tex
    view_dir = -d[rows]
    facing = np.einsum("ij,ij->i", normals, view_dir) < 0
    normals[facing] *= -1.0
    shadow_tracer = tracer if options.shadows else None
    samples = light_samples(p, normals, lights, shadow_tracer, _falloff(options.falloff))
    light = _Lighting(normals, view_dir, samples)
    colour = np.empty_like(p)
    for g in groups:
        blend = tracer.primitives[int(prim_of[g[0]])].state.surface
        ca = _colour(evaluate_state(blend.a, uv[g], local[g], pictures), light, ambient, g)
        if blend.b is not None and blend.w > 0.0:
            w = float(np.clip(blend.w, 0.0, 1.0))
            cb = _colour(evaluate_state(blend.b, uv[g], local[g], pictures), light, ambient, g)
            ca = (1.0 - w) * ca + w * cb
        colour[g] = ca
    out[rows] = colour
    return out


ENGINES = ("auto", "jit", "numpy")
#: "auto" renders frames smaller than this many pixel-samples with numpy (about a second there).
JIT_MIN_SAMPLES = 1_000_000


def _use_jit(engine: str, samples: int) -> bool:
    if engine not in ENGINES:
        raise RenderError(f"unknown Phong engine '{engine}' (known: {', '.join(ENGINES)})")
    if engine == "numpy" or (engine == "auto" and samples < JIT_MIN_SAMPLES):
        return False
    from fdd_engine.render.jit import numba_available

    if numba_available():
        return True
    if engine == "jit":
        raise RenderError("Phong engine 'jit' needs numba (pip install 'numba>=0.60'); use engine 'numpy'")
    return False


def render_phong(frame: FrameState, width: int, height: int, options: PhongOptions = PhongOptions()
                 ) -> NDArray[np.float32]:
    """The frame as a linear RGB image (height, width, 3), float32."""
    if options.spp < 1:
        raise RenderError(f"spp must be >= 1, got {options.spp}")
    if options.tile < 1:
        raise RenderError(f"tile must be >= 1, got {options.tile}")
    try:
        view = View.from_state(frame.camera, width, height)
    except ValueError as exc:
        raise RenderError(str(exc)) from None
    if _use_jit(options.engine, width * height * max(1, options.spp)):
        from fdd_engine.render.jit import try_render

        jit_image = try_render(frame, width, height, options)
        if jit_image is not None:
            return jit_image
    tracer = Tracer.from_states(frame.objects, options.tube_radius)
    lights = point_lights(frame)
    ambient = np.asarray(frame.ambient, dtype=np.float64)
    pictures = PictureCache(options.base_dir)
    image = np.empty((height, width, 3), dtype=np.float32)
    spp, ts = options.spp, options.tile
    for y0 in range(0, height, ts):
        for x0 in range(0, width, ts):
            ys = np.arange(y0, min(y0 + ts, height))
            xs = np.arange(x0, min(x0 + ts, width))
            iy, ix = np.meshgrid(ys, xs, indexing="ij")
            ix, iy = ix.reshape(-1), iy.reshape(-1)
            ox, oy = sample_offsets(ix, iy, spp, options.seed)
            px = (ix[:, None] + ox).reshape(-1)
            py = (iy[:, None] + oy).reshape(-1)
            o, d = view.primary_rays(px, py)
            c = shade_rays(tracer, lights, ambient, o, d, pictures, options)
            c = c.reshape(-1, spp, 3).mean(axis=1)
            image[y0:y0 + len(ys), x0:x0 + len(xs)] = c.reshape(len(ys), len(xs), 3)
    return image
