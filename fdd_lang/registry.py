"""The generator registry's names, as a view derived from the kind table (fdd_lang.kinds).

Kept for the modules written against it before the kind table existed (the language server's
vocabulary, the editor grammar generator): every value here is computed from `fdd_lang.kinds`
and refreshed when a kind is registered, so it is never a second source. New code reads
`fdd_lang.kinds`, which also has each parameter's type, default, unit and doc.
"""

from __future__ import annotations

from typing import NamedTuple

from fdd_lang import kinds


class PrimitiveGen(NamedTuple):
    kind: str  # IR geometry kind
    params: tuple[str, ...]  # classic parameter names in order (ParabolaChain: the tip count)


class DisplacementGen(NamedTuple):
    kind: str
    signature: tuple[str, ...]  # "v" a vector (3 numbers), "n" a number
    names: tuple[str, ...]

    @property
    def flat_count(self) -> int:
        return sum(3 if s == "v" else 1 for s in self.signature)


#: Classic `NEW "FDDObj.Read..."` generator -> its kind and parameters.
PRIMITIVES: dict[str, PrimitiveGen] = {}
#: Classic `d "FDDDis.New..."` generators.
CLASSIC_DISPLACEMENTS: dict[str, DisplacementGen] = {}
#: Extended `d wheel((0, 0, 1), 2)` displacement functions.
DISPLACEMENTS: dict[str, DisplacementGen] = {}
#: Procedural texture names.
TEXTURES: tuple[str, ...] = tuple(kinds.TEXTURES)
#: Object keyword -> the parameter words it takes (besides `at`, `rotate`).
OBJECT_PARAMS: dict[str, tuple[str, ...]] = {}
#: Parameter words whose value is a vector.
VECTOR_PARAMS: set[str] = set()
#: Curve statement keyword -> its shapes.
CURVE_SHAPES: dict[str, tuple[str, ...]] = {}


def _dis(d: kinds.DisplacementKind) -> DisplacementGen:
    return DisplacementGen(d.name, d.signature, tuple(p.name for p in d.params))


def _refresh() -> None:
    PRIMITIVES.clear()
    PRIMITIVES.update({g: PrimitiveGen(k.name, k.classic_names()) for g, k in kinds.generators().items()})
    CLASSIC_DISPLACEMENTS.clear()
    CLASSIC_DISPLACEMENTS.update({g: _dis(d) for g, d in kinds.displacement_generators().items()})
    DISPLACEMENTS.clear()
    DISPLACEMENTS.update({n: _dis(d) for n, d in kinds.DISPLACEMENTS.items()})
    OBJECT_PARAMS.clear()
    for k in kinds.KINDS.values():
        if not k.curve:
            OBJECT_PARAMS[k.keyword] = tuple(k.words())
    VECTOR_PARAMS.clear()
    VECTOR_PARAMS.update(
        p.word for k in kinds.KINDS.values() for p in k.params if p.word and p.type in ("vector", "color")
    )
    VECTOR_PARAMS.add("at")
    CURVE_SHAPES.clear()
    CURVE_SHAPES.update(kinds.curve_keywords())


_refresh()
kinds.on_change(_refresh)
