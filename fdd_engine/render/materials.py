"""Surface states evaluated at hit points: the Phong coefficients each hit is shaded with.

A colour state gives its diffuse colour everywhere; a texture or picture state gives the texture's
colour as the diffuse colour at the hit's coordinates. Specular colour, emission and exponent always
come from the state. Blending two states (thesis 2.23-2.25) happens after shading (phong.py), so
procedural textures keep their full resolution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fdd_engine.render.textures import PictureCache, TextureError, evaluate_texture
from fdd_lang import ir
from fdd_lang.span import NO_SPAN

Array = NDArray[np.float64]

__all__ = ["Material", "RenderError", "evaluate_state"]


class RenderError(ValueError):
    """A frame cannot be rendered as given (bad texture, unreadable picture); message has a position."""


@dataclass
class Material:
    """Per-hit coefficients, all (N, 3) except the exponent (N,)."""

    diffuse: Array
    specular: Array
    emission: Array
    exponent: Array


def _where(state: ir.SurfaceState) -> str:
    """'file:line:col: ' (1-based) of the state, or '' for a state without a source position."""
    sp = state.span
    if sp == NO_SPAN:
        return ""
    return f"{sp.file}:{sp.start.line + 1}:{sp.start.character + 1}: "


def evaluate_state(state: ir.SurfaceState, uv: Array, local: Array, pictures: PictureCache) -> Material:
    n = uv.shape[0]
    if state.kind == "texture":
        if not state.texture:
            raise RenderError(f"{_where(state)}texture surface without a texture name")
        try:
            kd = evaluate_texture(state.texture, uv, local, state.scale)
        except TextureError as exc:
            raise RenderError(f"{_where(state)}{exc}") from None
    elif state.kind == "picture":
        if not state.picture:
            raise RenderError(f"{_where(state)}picture surface without a file name")
        try:
            kd = pictures.sample(state.picture, uv, state.scale)
        except TextureError as exc:
            raise RenderError(f"{_where(state)}{exc}") from None
    else:
        kd = np.broadcast_to(np.asarray(state.diffuse, dtype=np.float64), (n, 3))
    return Material(
        diffuse=np.asarray(kd, dtype=np.float64),
        specular=np.broadcast_to(np.asarray(state.specular, dtype=np.float64), (n, 3)),
        emission=np.broadcast_to(np.asarray(state.emission, dtype=np.float64), (n, 3)),
        exponent=np.full(n, float(state.exponent)),
    )
