"""What the language's names mean, for hover text: kinds, generators, displacements, textures.

Every read of the language's vocabulary by the hover goes through this module, so that it
switches in one place when `fdd_lang.kinds` (issue 9: one kind table with per-parameter docs)
replaces `fdd_lang.registry`. The one-line descriptions below say what docs/language.md and
docs/engine.md say; they move into the kind table with it. Textures are described by the
engine's texture functions themselves.
"""

from __future__ import annotations

from typing import NamedTuple

from fdd_engine.render.textures import TEXTURES
from fdd_lang import registry


class Entry(NamedTuple):
    name: str  # as written in the text
    what: str  # "object kind", "classic generator", "displacement", "texture"
    doc: str
    params: tuple[str, ...]  # parameter names in positional order


_KIND_DOCS: dict[str, str] = {
    "sphere": "a sphere centred on its CS origin",
    "cylinder": "a capped cylinder, axis +z, base disc at z = 0, top at z = height",
    "plane": "a bounded rectangle in its CS's xy-plane, centred on the origin, normal +z",
    "light": "a point light at its CS origin",
    "camera": "a camera: eye at (-distance, 0, 0) in its CS, looking along +x, +z up",
    "key": "a named coordinate system with no geometry: a position and orientation to refer to",
    "hermite": "a C1 space curve through its points with the given tangents",
    "bspline": "a B-spline over its control points (uniform, endpoint-interpolating knots)",
    "parabola": "ballistic arcs under gravity (0, 0, -9.81) from point to point, one time per arc",
}

_DISPLACEMENT_DOCS: dict[str, str] = {
    "wheel": "rotation about the axis through the CS origin, `frequency` turns per second from ta",
    "salto": "`turns` eased full turns about the axis over the state's interval (identity at both ends)",
    "translation": "an offset growing linearly from 0 at ta to the full offset at tb",
    "rotate": "a constant rotation about the axis by `degrees`",
}

_DIS_PARAM_NAMES = {"axis": ("ax", "ay", "az"), "offset": ("dx", "dy", "dz")}


def kind(name: str) -> Entry | None:
    """An object kind word of the extended language (`sphere`) or an IR geometry kind (`hermite`)."""
    doc = _KIND_DOCS.get(name)
    if doc is None:
        return None
    return Entry(name, "object kind", doc, registry.OBJECT_PARAMS.get(name, ()))


def generator(name: str) -> Entry | None:
    """A classic `NEW "FDDObj.Read…"` generator or a classic `d "FDDDis.New…"` displacement."""
    name = name.strip('"')
    gen = registry.PRIMITIVES.get(name)
    if gen is not None:
        return Entry(name, "classic generator", f"makes {_KIND_DOCS[gen.kind]}", gen.params)
    dis = registry.CLASSIC_DISPLACEMENTS.get(name)
    if dis is not None:
        return Entry(name, "classic displacement", _DISPLACEMENT_DOCS[dis.kind], flat_params(dis))
    return None


def displacement(name: str) -> Entry | None:
    dis = registry.DISPLACEMENTS.get(name)
    if dis is None:
        return None
    return Entry(name, "displacement", _DISPLACEMENT_DOCS[dis.kind], dis.names)


def flat_params(dis: registry.DisplacementGen) -> tuple[str, ...]:
    """The flat positional names of a displacement's numbers (axis → ax ay az)."""
    out: list[str] = []
    for sig, n in zip(dis.signature, dis.names, strict=True):
        out.extend(_DIS_PARAM_NAMES.get(n, (f"{n}.x", f"{n}.y", f"{n}.z")) if sig == "v" else (n,))
    return tuple(out)


def displacement_params(kind_or_generator: str) -> tuple[str, ...] | None:
    """Flat parameter names of a displacement given its extended name or classic generator."""
    name = kind_or_generator.strip('"')
    dis = registry.DISPLACEMENTS.get(name) or registry.CLASSIC_DISPLACEMENTS.get(name)
    return flat_params(dis) if dis is not None else None


def primitive_params(generator_name: str) -> tuple[str, ...] | None:
    gen = registry.PRIMITIVES.get(generator_name.strip('"'))
    return gen.params if gen is not None else None


def texture(name: str) -> Entry | None:
    """A procedural texture; its description is the engine function's own docstring."""
    if name not in registry.TEXTURES:
        return None
    tex = TEXTURES[name]
    doc = " ".join((tex.fn.__doc__ or "").split())
    where = "(u, v)" if tex.dims == 2 else "the object-space point"
    return Entry(name, "texture", f"{doc} Reads {where}.", ("scale",))
