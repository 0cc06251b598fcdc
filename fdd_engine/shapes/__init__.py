"""The drawable kinds of the engine, one module each (sphere, cylinder, plane, torus, tube), and the one
table that finds them by IR geometry kind.

A shape module holds everything about its kind: its IR class(es) and kind strings (`IR`, `KINDS`),
its kind code in the C render kernel (`KERNEL_ID`), whether it is convex (`CONVEX`), either `params` /
`bounds` (an analytic surface in its object CS) or `build` (a tube in the world), `outline`
(wireframe) and `mitsuba_nodes` (the Mitsuba export); its ray test and surface frame are C, in
`KERNEL_SOURCE` (<kind>.c beside the module: `<kind>_intersect` / `<kind>_surface`, a tube's
`tube_hit` / `tube_surface`), which render/kernel.c includes and dispatches to in one switch on the
kind code (an unknown code is an error returned to Python, never a default); wireframe, packing and
export find the module through `shape_of`, which raises for a kind without one. Kinds that are not
drawn as surfaces are listed in NOT_DRAWN with who handles them; tests/test_render_shapes_complete.py
checks that every IR geometry class is in exactly one of the two.

Adding a drawable kind: its IR class (fdd_lang), a module here and its C file beside it, its line in
`MODULES`, its kind code in render/kernel.h, its include and its cases in kernel.c's `local_intersect`
/ `local_surface` (the stale-build check finds the new C file by itself); the completeness test names
what is missing.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from fdd_engine.frame import ObjectState
from fdd_engine.shapes import cylinder, plane, sphere, torus, tube

Array = NDArray[np.float64]

__all__ = ["MODULES", "NOT_DRAWN", "SHAPES", "Primitive", "UnknownKind", "primitives", "shape_of"]

MODULES: tuple[ModuleType, ...] = (sphere, cylinder, plane, torus, tube)
#: IR geometry kind (`obj.geometry.kind`) -> its shape module.
SHAPES: dict[str, ModuleType] = {kind: m for m in MODULES for kind in m.KINDS}
#: Geometry kinds that are not drawn as surfaces, and the engine code that handles each.
NOT_DRAWN: dict[str, str] = {
    "light": "fdd_engine.render.lights.point_lights (ray tracer); wireframe star; Mitsuba point emitter",
    "camera": "fdd_engine.render.camera.View (every renderer); wireframe frustum; Mitsuba sensor",
    "key": "fdd_engine.render.wireframe.key_segments (its CS axes); nothing in the ray tracer or Mitsuba",
}


class UnknownKind(TypeError):
    """A geometry kind the engine has no shape module (and no other handling) for."""


def shape_of(kind: str) -> ModuleType:
    """The shape module of a drawable kind; UnknownKind for any other."""
    try:
        return SHAPES[kind]
    except KeyError:
        if kind in NOT_DRAWN:
            raise UnknownKind(f"geometry kind '{kind}' is not drawn as a surface "
                              f"({NOT_DRAWN[kind]})") from None
        raise UnknownKind(f"geometry kind '{kind}' has no shape module in fdd_engine.shapes "
                          f"(known: {', '.join(SHAPES)})") from None


@dataclass
class Primitive:
    """One drawable object of a frame as the ray tracer packs it (render/packed.py)."""

    index: int
    state: ObjectState
    shape: ModuleType
    world: Array
    inverse: Array
    tube: tube.Tube | None = None
    """A path's world-space capsules (shape `tube` only)."""


def primitives(states: list[ObjectState] | tuple[ObjectState, ...],
               tube_radius: float = tube.TUBE_RADIUS) -> list[Primitive]:
    """The drawable objects of a frame that exist and have a visible surface, numbered in order
    (their index breaks ties between equal hits); UnknownKind for a geometry kind the engine does
    not know at all. The world matrices are inverted together (one batched solve)."""
    drawn: list[tuple[ObjectState, ModuleType]] = []
    for s in states:
        if not s.exists:
            continue
        kind = s.obj.geometry.kind
        if kind in NOT_DRAWN:
            continue
        drawn.append((s, shape_of(kind)))
    if not drawn:
        return []
    worlds = np.array([s.world for s, _ in drawn], dtype=np.float64).reshape(-1, 4, 4)
    # a degenerate (flattened) object has no visible surface (at.invert_general's test)
    solid = ~(np.abs(np.linalg.det(worlds[:, :3, :3])) < 1e-300)
    inverses = np.full_like(worlds, np.nan)
    if solid.any():
        inverses[solid] = np.linalg.inv(worlds[solid])
    prims: list[Primitive] = []
    for (s, shape), world, inv, ok in zip(drawn, worlds, inverses, solid, strict=True):
        if not ok:
            continue
        made = tube.build(s.obj.geometry, world, tube_radius) if shape is tube else None
        prims.append(Primitive(len(prims), s, shape, world, inv, made))
    return prims


def _check_table() -> None:
    ids = [m.KERNEL_ID for m in MODULES]
    if len(set(ids)) != len(ids):
        raise RuntimeError(f"shape modules share a kernel id: {ids}")
    if set(SHAPES) & set(NOT_DRAWN):
        raise RuntimeError(f"kinds both drawn and not drawn: {sorted(set(SHAPES) & set(NOT_DRAWN))}")
    for m in MODULES:
        classes = m.IR if isinstance(m.IR, tuple) else (m.IR,)
        if sorted(c.__dataclass_fields__["kind"].default for c in classes) != sorted(m.KINDS):
            raise RuntimeError(f"{m.__name__}: KINDS {m.KINDS} do not match its IR classes")


_check_table()
