"""A frame flattened into plain numpy arrays for the C render kernel (kernel.c).

The kernel cannot walk dataclasses, so every primitive, surface state, picture and light is
packed into a few C-contiguous arrays of fixed layout (shapes/layout.py, read from the kernel).

A frame the kernels cannot draw is bad input: `flatten` raises RenderError with the reason and, for
a surface, its source position (an unknown texture, an unreadable picture, an unknown falloff,
non-finite camera or object parameters), whether or not a ray would have seen the bad surface.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import FrameState
from fdd_engine.render import bvh
from fdd_engine.render.camera import View
from fdd_engine.render.errors import RenderError, where
from fdd_engine.render.kernel import ext
from fdd_engine.render.lights import FALLOFFS, point_lights
from fdd_engine.render.textures import TEXTURE_DIMS, TEXTURE_NAMES, PictureCache, TextureError
from fdd_engine.shapes import Primitive, plane, tube
from fdd_engine.shapes.layout import (
    CULL_ABS,
    CULL_REL,
    PF_BR,
    PF_BX,
    PF_BZ,
    PF_COLS,
    PF_CR2,
    PF_CX,
    PF_EYE,
    PF_NRM,
    PF_P0,
    PF_P1,
    PF_W,
    PI_CHUNK0,
    PI_COLS,
    PI_CONVEX,
    PI_KIND,
    PI_NCHUNK,
    PI_NEEDS_UV,
    PI_NSEG,
    PI_SEG0,
    PI_STATE_A,
    PI_STATE_B,
    SF_COLS,
    ST_COLOUR,
    ST_PICTURE,
    ST_TEXTURE,
)
from fdd_lang import ir

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["PackedScene", "flatten", "texture_ids"]

#: Falloff codes the kernel knows, by lights.FALLOFFS name (the kernel's own table: a name it lacks
#: is refused at import rather than drawn with another falloff).
FALLOFF_CODES: dict[str, int] = {name: ext.FALLOFF_CODES[name] for name in FALLOFFS}


def texture_ids() -> dict[str, int]:
    """Kernel id of each procedural texture (kernel.c's `procedural` dispatches on these)."""
    return {name: i for i, name in enumerate(TEXTURE_NAMES)}


@dataclass
class PackedScene:
    """Everything one frame's render kernel reads, as arrays (layouts in the module constants)."""

    prim_i: IntArray
    prim_f: Array
    seg: Array
    """(S, 10): tube segment start (3), end (3), bounding-sphere centre (3) and radius."""
    chunk: Array
    """(C, 4): bounding spheres of groups of tube segments: centre (3), radius."""
    node_f: Array
    """The culling spheres' hierarchy (bvh.py): node spheres (M, 4)."""
    node_i: IntArray
    """(M, 4): first, count, left, right."""
    order: IntArray
    """(N,): primitive indices of the leaves."""
    state_i: IntArray
    """(M, 2): kind, texture or picture id."""
    state_f: Array
    pixels: Array
    """(T, 3): every picture's texels, rows top to bottom, concatenated."""
    pic_meta: IntArray
    """(Q, 3): offset into `pixels`, height, width."""
    lights: Array
    """(L, 6): position, colour × intensity."""
    camera: Array
    """(16,): eye (3), camera basis R row-major (9), distance, pixels per view-plane unit, W/2, H/2."""
    ambient: Array
    background: Array
    falloff: int


def _state_index(state: ir.SurfaceState, states: dict[int, int], rows_i: list[list[int]],
                 rows_f: list[list[float]], pictures: PictureCache, pics: dict[str, int],
                 images: list[Array]) -> int:
    """Index of `state` in the packed state table, appending it (and its picture) when new. States
    are told apart by identity (id: the frame keeps them alive while it is packed), in O(1)."""
    known = states.get(id(state))
    if known is not None:
        return known
    ids = texture_ids()
    if state.kind == "texture":
        if not state.texture:
            raise RenderError(f"{where(state)}texture surface without a texture name")
        if state.texture.lower() not in ids:
            raise RenderError(f"{where(state)}unknown texture '{state.texture}' "
                              f"(known: {', '.join(TEXTURE_NAMES)})")
        kind, ident = ST_TEXTURE, ids[state.texture.lower()]
    elif state.kind == "picture":
        if not state.picture:
            raise RenderError(f"{where(state)}picture surface without a file name")
        key = str(pictures.resolve(state.picture))
        if key not in pics:
            try:
                images.append(pictures.get(state.picture))
            except TextureError as exc:
                raise RenderError(f"{where(state)}{exc}") from None
            pics[key] = len(images) - 1
        kind, ident = ST_PICTURE, pics[key]
    elif state.kind == "color":
        kind, ident = ST_COLOUR, 0
    else:
        raise RenderError(f"{where(state)}unknown surface kind '{state.kind}'")
    states[id(state)] = len(rows_i)
    rows_i.append([kind, ident])
    rows_f.append([*map(float, state.diffuse), *map(float, state.specular), *map(float, state.emission),
                   float(state.exponent), float(state.scale)])
    return len(rows_i) - 1


def _needs_uv(kind: int, ident: int) -> bool:
    return kind == ST_PICTURE or (kind == ST_TEXTURE and TEXTURE_DIMS[TEXTURE_NAMES[ident]] == 2)


def _cull_spheres(shapes: list[ModuleType], params: Array, worlds: Array, prims: list[Primitive]
                  ) -> tuple[Array, Array]:
    """Centres (N, 3) and squared radii (N,) of world spheres that certainly contain every hit on
    each primitive: per kind its module's `bounds` over all its objects at once, carried to the
    world and enlarged by the world matrix's largest stretch (one batched SVD), then a margin."""
    n = len(prims)
    centre = np.zeros((n, 3))
    radius = np.zeros(n)
    kinds: dict[ModuleType, list[int]] = {}
    for k, shape in enumerate(shapes):
        kinds.setdefault(shape, []).append(k)
    for shape, rows in kinds.items():
        idx = np.asarray(rows, dtype=np.int64)
        if shape is tube:
            centre[idx] = [np.asarray(prims[k].tube.centre, dtype=np.float64) for k in rows]  # type: ignore[union-attr]
            radius[idx] = [float(prims[k].tube.bound) for k in rows]  # type: ignore[union-attr]
            continue
        local, r = shape.bounds(params[idx])
        lin = worlds[idx, :3, :3]
        centre[idx] = np.matmul(lin, local[:, :, None])[:, :, 0] + worlds[idx, :3, 3]
        # a non-finite transform has no norm (the SVD fails): NaN, which flatten then reports by name
        ok = np.all(np.isfinite(lin), axis=(1, 2))
        radius[idx] = np.nan
        radius[idx[ok]] = r[ok] * np.linalg.norm(lin[ok], 2, axis=(1, 2))
    radius = radius * (1.0 + CULL_REL) + CULL_ABS * (1.0 + np.max(np.abs(centre), axis=1, initial=0.0))
    return centre, radius * radius


def _camera_row(view: View) -> Array:
    eye = view.eye_world
    return np.array([*eye, *view.world[:3, :3].reshape(-1), view.distance, view.scale,
                     view.width / 2.0, view.height / 2.0], dtype=np.float64)


#: The farthest from the origin that an object's culling sphere, a light or the eye may lie: the
#: kernel's shadow tests multiply two squared lengths (|c - o|² · |d|², the shapes' quadratics with
#: a direction as long as the way to the light), which overflow a double beyond ~1e77, and the
#: shadows would silently vanish (docs/render.md, "Limits of scale").
MAX_REACH = 1e75


def _check_reach(frame: FrameState, prims: list[Primitive], prim_f: NDArray[np.float64],
                 light_rows: NDArray[np.float64], cam: NDArray[np.float64]) -> None:
    """RenderError naming what lies beyond MAX_REACH."""
    limit = f"the renderer takes positions and sizes up to {MAX_REACH:.0e}"
    reach = np.max(np.abs(prim_f[:, PF_CX:PF_CX + 3]), axis=1) + np.sqrt(prim_f[:, PF_CR2])
    far = np.flatnonzero(reach > MAX_REACH)
    if far.size:
        k = int(far[0])
        name = prims[k].state.obj.name
        raise RenderError(f"object '{name}' reaches {reach[k]:.3g} from the origin: {limit}")
    light = float(np.max(np.abs(light_rows[:, :3]), initial=0.0))
    if light > MAX_REACH:
        raise RenderError(f"a light lies {light:.3g} from the origin: {limit}")
    eye = float(np.max(np.abs(cam[:3])))
    if eye > MAX_REACH:
        raise RenderError(f"camera '{frame.camera.obj.name}' lies {eye:.3g} from the origin: {limit}")


def flatten(frame: FrameState, view: View, prims: list[Primitive], pictures: PictureCache, falloff: str,
            background: tuple[float, float, float]) -> PackedScene:
    """Pack a frame for the kernels; RenderError for what they cannot draw. Python visits each
    object once (its surface states, its shape's two parameters); the rest is numpy over all of
    them (10,000 spheres: docs/render.md, "Packing")."""
    if falloff not in FALLOFF_CODES:
        raise RenderError(f"unknown light falloff '{falloff}' (known: {', '.join(FALLOFFS)})")
    states: dict[int, int] = {}
    st_i: list[list[int]] = []
    st_f: list[list[float]] = []
    pics: dict[str, int] = {}
    images: list[Array] = []
    n = len(prims)
    prim_i = np.zeros((n, PI_COLS), dtype=np.int64)
    prim_f = np.zeros((n, PF_COLS), dtype=np.float64)
    params = np.zeros((n, 2), dtype=np.float64)
    blend_a = np.zeros(n, dtype=np.int64)
    blend_b = np.full(n, -1, dtype=np.int64)
    blend_w = np.zeros(n, dtype=np.float64)
    shapes = [p.shape for p in prims]
    for k, p in enumerate(prims):
        assert p.index == k, "primitives are numbered in order"
        blend = p.state.surface
        blend_a[k] = _state_index(blend.a, states, st_i, st_f, pictures, pics, images)
        if blend.b is not None and blend.w > 0.0:
            blend_b[k] = _state_index(blend.b, states, st_i, st_f, pictures, pics, images)
            blend_w[k] = float(np.clip(blend.w, 0.0, 1.0))
        if p.tube is not None:
            params[k, 0] = p.tube.radius
        else:
            params[k] = p.shape.params(p.state.obj.geometry)
    needs_state = np.array([_needs_uv(kind, ident) for kind, ident in st_i], dtype=bool)
    needs = np.zeros(n, dtype=bool)
    if n:
        needs = needs_state[blend_a] | ((blend_b >= 0) & needs_state[np.maximum(blend_b, 0)])
    prim_i[:, PI_KIND] = [shape.KERNEL_ID for shape in shapes]
    prim_i[:, PI_STATE_A] = blend_a
    prim_i[:, PI_STATE_B] = blend_b
    prim_i[:, PI_NEEDS_UV] = needs
    prim_i[:, PI_CONVEX] = [shape.CONVEX for shape in shapes]
    worlds = np.array([p.world for p in prims], dtype=np.float64).reshape(n, 4, 4)
    inv = np.array([p.inverse for p in prims], dtype=np.float64).reshape(n, 4, 4)
    prim_f[:, :12] = inv[:, :3, :4].reshape(n, 12)
    prim_f[:, PF_W] = blend_w
    prim_f[:, PF_P0] = params[:, 0]
    prim_f[:, PF_P1] = params[:, 1]
    centre, r2 = _cull_spheres(shapes, params, worlds, prims)
    prim_f[:, PF_CX:PF_CX + 3] = centre
    prim_f[:, PF_CR2] = r2
    eye = np.asarray(view.eye_world, dtype=np.float64)
    prim_f[:, PF_EYE:PF_EYE + 3] = np.matmul(inv[:, :3, :3], eye) + inv[:, :3, 3]
    segs: list[Array] = []
    chunks: list[Array] = []
    n_seg = n_chunk = 0
    for k, p in enumerate(prims):
        if p.tube is not None:
            t = p.tube
            prim_i[k, [PI_SEG0, PI_NSEG, PI_CHUNK0, PI_NCHUNK]] = n_seg, len(t.a), n_chunk, len(t.chunk_mid)
            prim_f[k, PF_BX:PF_BZ + 1] = t.centre
            prim_f[k, PF_BR] = t.bound
            segs.append(np.column_stack([t.a, t.b, t.seg_mid, t.seg_half]))
            chunks.append(np.column_stack([t.chunk_mid, t.chunk_half]))
            n_seg += len(t.a)
            n_chunk += len(t.chunk_mid)
        elif p.shape is plane:
            nrm = inv[k, 2, :3].copy()  # (0, 0, 1) @ inverse[:3, :3]: the normal by the inverse transpose
            prim_f[k, PF_NRM:PF_NRM + 3] = nrm / max(float(np.linalg.norm(nrm)), 1e-300)
    meta = np.zeros((len(images), 3), dtype=np.int64)
    offset = 0
    for q, img in enumerate(images):
        meta[q] = offset, img.shape[0], img.shape[1]
        offset += img.shape[0] * img.shape[1]
    pixels = (np.concatenate([img.reshape(-1, 3) for img in images]) if images
              else np.zeros((0, 3), dtype=np.float64))
    lights = point_lights(frame)
    light_rows = np.array([[*lt.position, *lt.radiance] for lt in lights], dtype=np.float64).reshape(-1, 6)
    cam = _camera_row(view)
    bad = np.flatnonzero(~np.all(np.isfinite(prim_f), axis=1))
    if bad.size:  # first: the default camera is placed from the objects, so it inherits their NaN
        name = prims[int(bad[0])].state.obj.name
        raise RenderError(f"object '{name}': its transform or size is not finite")
    if not np.all(np.isfinite(cam)):
        raise RenderError(f"camera '{frame.camera.obj.name}': its position or parameters are not finite")
    if not np.all(np.isfinite(light_rows)):
        raise RenderError("a light's position, colour or intensity is not finite")
    _check_reach(frame, prims, prim_f, light_rows, cam)
    node_f, node_i, order = bvh.build(prim_f[:, PF_CX:PF_CX + 3], prim_f[:, PF_CR2])
    return PackedScene(
        prim_i=np.ascontiguousarray(prim_i), prim_f=np.ascontiguousarray(prim_f), node_f=node_f,
        node_i=node_i, order=order,
        seg=np.ascontiguousarray(np.concatenate(segs) if segs else np.zeros((0, 10))),
        chunk=np.ascontiguousarray(np.concatenate(chunks) if chunks else np.zeros((0, 4))),
        state_i=np.ascontiguousarray(np.array(st_i, dtype=np.int64).reshape(-1, 2)),
        state_f=np.ascontiguousarray(np.array(st_f, dtype=np.float64).reshape(-1, SF_COLS)),
        pixels=np.ascontiguousarray(pixels, dtype=np.float64), pic_meta=meta,
        lights=np.ascontiguousarray(light_rows), camera=cam,
        ambient=np.asarray(frame.ambient, dtype=np.float64).copy(),
        background=np.asarray(background, dtype=np.float64).copy(),
        falloff=FALLOFF_CODES[falloff])
