"""Surface states as Mitsuba BSDFs and area-emitter radiance (docs/mitsuba.md, "Surfaces").

- diffuse colour kd, no specular: `diffuse` with reflectance kd (exact).
- specular ks > 0: the Phong lobe has no Mitsuba plugin; the sum kd/π + ks·lobe is written as a
  `blendbsdf` of `diffuse` (kd / (1-w)) and a Fresnel-free `roughconductor` (ks / w, Beckmann) with
  w = max(ks) / (max(kd) + max(ks)): the diffuse part stays exact, the lobe is approximate, and
  every reflectance Mitsuba sees stays within [0, 1]. If max kd + max ks > 1, w = 1 - max kd: the
  diffuse part still exact, the lobe scaled down to fit (with a note; none left when max kd = 1).
- Phong exponent n -> Beckmann roughness α = sqrt(2 / (4n + 2)): Walter et al.'s Blinn-Phong
  correspondence α² = 2/(n'+2), with the reflect-vector exponent n about a quarter of the
  half-vector exponent n' (n' ≈ 4n).
- textures and pictures: baked to float PFM bitmaps in the Mitsuba shape's own (u, v), each texel
  evaluated with the in-engine texture functions at the point of our primitive it covers.
- SurfaceBlend(a, b, w): `blendbsdf` with weight w between the two states (exact: (1-w)·a + w·b).
- Every BSDF is wrapped in `twosided`, as the in-engine shading is two-sided.
- emission ke: an `area` emitter with radiance (1-w)·ke_a + w·ke_b (Mitsuba's is one-sided).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export.mitsuba_nodes import File, Node, Rgb, rgb
from fdd_engine.export.mitsuba_resources import Resources
from fdd_engine.frame import SurfaceBlend
from fdd_lang import ir
from fdd_lang.span import NO_SPAN

Array = NDArray[np.float64]

TEXTURE_RES = 1024
"""Texels along the longer axis of a baked texture (docs/mitsuba.md)."""

class ExportError(ValueError):
    """A frame that cannot be exported as given (unknown texture, unreadable picture); with a position."""


def _where(state: ir.SurfaceState) -> str:
    """'file:line:col: ' (1-based) of the state, or '' for a state without a source position."""
    sp = state.span
    if sp == NO_SPAN:
        return ""
    return f"{sp.file}:{sp.start.line + 1}:{sp.start.character + 1}: "


ToObject = Callable[[Array, Array], tuple[Array, Array]]
"""Mitsuba (u, v) (N,), (N,) -> (point in our object's CS (N, 3), our texture uv (N, 2))."""


@dataclass(frozen=True)
class UVMap:
    """How one Mitsuba shape's (u, v) lands on our primitive, for baking textures."""

    role: str
    width: int
    height: int
    to_object: ToObject
    wrap: str = "repeat"

    def texel_centres(self) -> tuple[Array, Array]:
        u = (np.arange(self.width) + 0.5) / self.width
        v = (np.arange(self.height) + 0.5) / self.height
        uu, vv = np.meshgrid(u, v)  # row i <-> Mitsuba v in [i/H, (i+1)/H]: row 0 is the image's top
        return uu.reshape(-1), vv.reshape(-1)


def phong_alpha(exponent: float) -> float:
    """Beckmann roughness for a Phong (reflect-vector) exponent; see the module docstring."""
    n = max(float(exponent), 0.0)
    return math.sqrt(2.0 / (4.0 * n + 2.0))


@dataclass
class SurfaceContext:
    resources: Resources
    base_dir: Path | None
    notes: list[str]
    where: str
    _pictures: object | None = None

    def note(self, text: str) -> None:
        msg = f"{self.where}: {text}"
        if msg not in self.notes:
            self.notes.append(msg)

    def pictures(self) -> object:
        if self._pictures is None:
            from fdd_engine.render.textures import PictureCache

            self._pictures = PictureCache(self.base_dir)
        return self._pictures


def _texture_colours(state: ir.SurfaceState, uv: Array, local: Array, ctx: SurfaceContext) -> Array:
    """Linear RGB of a texture or picture state at the given points; ExportError for a bad name or
    picture."""
    from fdd_engine.render.textures import TextureError, evaluate_texture

    try:
        if state.kind == "texture":
            if not state.texture:
                raise TextureError("texture surface without a texture name")
            return np.asarray(evaluate_texture(state.texture, uv, local, state.scale), dtype=np.float64)
        if not state.picture:
            raise TextureError("picture surface without a file name")
        return np.asarray(ctx.pictures().sample(state.picture, uv, state.scale),  # type: ignore[attr-defined]
                          dtype=np.float64)
    except TextureError as exc:
        raise ExportError(f"{_where(state)}{ctx.where}: {exc}") from None


def _diffuse_source(state: ir.SurfaceState, uvmap: UVMap | None, ctx: SurfaceContext) -> Array:
    """kd as a colour (3,) or a baked image (H, W, 3)."""
    if state.kind == "color" or uvmap is None:
        if state.kind != "color":
            ctx.note(f"{state.kind} surfaces on this shape are exported as the state's diffuse colour")
        return np.asarray(state.diffuse, dtype=np.float64)
    u, v = uvmap.texel_centres()
    local, ours = uvmap.to_object(u, v)
    colours = _texture_colours(state, ours, local, ctx)
    if uvmap.height == 1 and uvmap.width >= 1 and uvmap.role == "curve":
        ctx.note("textures on paths are exported as their mean colour")
        return colours.mean(axis=0)
    return colours.reshape(uvmap.height, uvmap.width, 3)


def _reflectance(value: Array, stem: str, wrap: str, ctx: SurfaceContext) -> Rgb | Node:
    if value.ndim == 1:
        if np.any(value > 1.0 + 1e-9) or np.any(value < 0.0):
            ctx.note(f"reflectance {tuple(float(x) for x in value)} clamped to [0, 1] (Mitsuba's range)")
        return rgb(np.clip(value, 0.0, 1.0))
    img = np.clip(value, 0.0, 1.0)
    path = ctx.resources.image(stem, img)
    return {"type": "bitmap", "filename": File(path), "raw": True, "filter_type": "bilinear",
            "wrap_mode": wrap}


def state_bsdf(state: ir.SurfaceState, uvmap: UVMap | None, ctx: SurfaceContext, stem: str) -> Node:
    """The (one-sided) BSDF of one surface state."""
    kd = _diffuse_source(state, uvmap, ctx)
    ks = np.clip(np.asarray(state.specular, dtype=np.float64), 0.0, None)
    wrap = uvmap.wrap if uvmap is not None else "repeat"
    ks_max = float(ks.max())
    if ks_max <= 0.0:
        return {"type": "diffuse", "reflectance": _reflectance(kd, f"{stem}-kd", wrap, ctx)}
    if np.any(kd > 1.0 + 1e-9) or np.any(kd < 0.0):
        ctx.note("diffuse colour clamped to [0, 1] (Mitsuba's range)")
    kd = np.clip(kd, 0.0, 1.0)
    kd_max = float(kd.max())
    spec: Node = {"type": "roughconductor", "material": "none", "distribution": "beckmann",
                  "alpha": phong_alpha(state.exponent)}
    if kd_max <= 0.0:
        spec["specular_reflectance"] = rgb(np.clip(ks, 0.0, 1.0))
        return spec
    total = kd_max + ks_max
    if total <= 1.0 + 1e-9:
        w = ks_max / total  # any w in [max ks, 1 - max kd] is exact; this one is symmetric
        ks_eff = ks
    else:  # over budget: the diffuse part stays exact, the lobe gets what is left
        w = 1.0 - kd_max
        ks_eff = ks * (w / ks_max)
        ctx.note(f"max diffuse + max specular = {total:g} > 1: specular scaled by {w / ks_max:g} "
                 "to fit Mitsuba's [0, 1] (diffuse kept exact)")
        if w <= 1e-6:
            return {"type": "diffuse", "reflectance": _reflectance(kd, f"{stem}-kd", wrap, ctx)}
    spec["specular_reflectance"] = rgb(np.clip(ks_eff / w, 0.0, 1.0))
    diff = {"type": "diffuse", "reflectance": _reflectance(np.clip(kd / (1.0 - w), 0.0, 1.0),
                                                           f"{stem}-kd", wrap, ctx)}
    return {"type": "blendbsdf", "weight": w, "diffuse": diff, "specular": spec}


def surface_bsdf(blend: SurfaceBlend, uvmap: UVMap | None, ctx: SurfaceContext, stem: str) -> Node:
    """The two-sided BSDF of a (possibly blended) surface."""
    w = float(np.clip(blend.w, 0.0, 1.0)) if blend.b is not None else 0.0
    if w <= 0.0 or blend.b is None:
        inner = state_bsdf(blend.a, uvmap, ctx, f"{stem}-a")
    elif w >= 1.0:
        inner = state_bsdf(blend.b, uvmap, ctx, f"{stem}-b")
    else:
        # blendbsdf: weight 0 -> the first nested BSDF, 1 -> the second.
        inner = {"type": "blendbsdf", "weight": w, "first": state_bsdf(blend.a, uvmap, ctx, f"{stem}-a"),
                 "second": state_bsdf(blend.b, uvmap, ctx, f"{stem}-b")}
    return {"type": "twosided", "bsdf": inner}


def surface_emission(blend: SurfaceBlend) -> Array:
    ea = np.asarray(blend.a.emission, dtype=np.float64)
    if blend.b is None:
        return ea
    w = float(np.clip(blend.w, 0.0, 1.0))
    return (1.0 - w) * ea + w * np.asarray(blend.b.emission, dtype=np.float64)


def area_emitter(blend: SurfaceBlend) -> Node | None:
    ke = np.clip(surface_emission(blend), 0.0, None)
    if float(ke.max()) <= 0.0:
        return None
    return {"type": "area", "radiance": rgb(ke)}
