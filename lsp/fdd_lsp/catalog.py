"""What the language's names mean, for hover text: kinds, generators, displacements, textures.

Every read of the language's vocabulary by the hover goes through this module, so that it
switches in one place when `fdd_lang.kinds` (issue 9: one kind table with per-parameter docs)
replaces `fdd_lang.registry`. Every description is the kind table's own line.
"""

from __future__ import annotations

from typing import NamedTuple

from fdd_engine.render.textures import TEXTURE_DIMS
from fdd_lang import kinds, registry


class Entry(NamedTuple):
    name: str  # as written in the text
    what: str  # "object kind", "classic generator", "displacement", "texture"
    doc: str
    params: tuple[str, ...]  # parameter names in positional order


# What each kind and displacement is: the kind table's line (fdd_lang.kinds), written once.
_KIND_DOCS: dict[str, str] = {k.name: k.doc for k in kinds.KINDS.values()}
_DISPLACEMENT_DOCS: dict[str, str] = {d.name: d.doc for d in kinds.DISPLACEMENTS.values()}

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
    """A procedural texture: its line in the kind table, and what the engine's pattern reads."""
    tex = kinds.TEXTURES.get(name)
    if tex is None:
        return None
    where = "(u, v)" if TEXTURE_DIMS[name] == 2 else "the object-space point"
    return Entry(name, "texture", f"{tex.doc[0].upper()}{tex.doc[1:]}. Reads {where}.", ("scale",))
