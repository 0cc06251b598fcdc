"""The generator registry: classic generator strings and extended names are keys here, never imports.

A scene file can name only what this table holds; nothing in a scene selects code to run.
"""

from __future__ import annotations

from typing import NamedTuple


class PrimitiveGen(NamedTuple):
    kind: str  # IR geometry kind
    params: tuple[str, ...]  # parameter names in order (ParabolaChain: special)


#: Classic `NEW "FDDObj.Read..."` generators (thesis Table B.3); ReadKey is an addition (keys are
#: primitives in the thesis's editor).
PRIMITIVES: dict[str, PrimitiveGen] = {
    "FDDObj.ReadSphere": PrimitiveGen("sphere", ("radius",)),
    "FDDObj.ReadCylinder": PrimitiveGen("cylinder", ("radius", "height")),
    "FDDObj.ReadLight": PrimitiveGen("light", ()),
    "FDDObj.ReadCamera": PrimitiveGen("camera", ("distance", "magnification")),
    "FDDObj.ReadParabolaChain": PrimitiveGen("parabola", ("tips",)),
    "FDDObj.ReadPlane": PrimitiveGen("plane", ()),
    "FDDObj.ReadKey": PrimitiveGen("key", ()),
}


class DisplacementGen(NamedTuple):
    kind: str
    signature: tuple[str, ...]  # "v" a vector (3 numbers), "n" a number
    names: tuple[str, ...]

    @property
    def flat_count(self) -> int:
        return sum(3 if s == "v" else 1 for s in self.signature)


_WHEEL = DisplacementGen("wheel", ("v", "n"), ("axis", "frequency"))
_SALTO = DisplacementGen("salto", ("v", "n"), ("axis", "turns"))
_TRANSLATION = DisplacementGen("translation", ("v",), ("offset",))
_ROTATE = DisplacementGen("rotate", ("v", "n"), ("axis", "degrees"))

#: Classic `d "FDDDis.New..."` generators (thesis B.2.2, D.1.5: axis first, then the rate).
CLASSIC_DISPLACEMENTS: dict[str, DisplacementGen] = {
    "FDDDis.NewWheel": _WHEEL,
    "FDDDis.NewSalto": _SALTO,
    "FDDDis.NewTranslation": _TRANSLATION,
}

#: Extended `d wheel((0, 0, 1), 2)` displacement functions.
DISPLACEMENTS: dict[str, DisplacementGen] = {
    "wheel": _WHEEL,
    "salto": _SALTO,
    "translation": _TRANSLATION,
    "rotate": _ROTATE,
}

#: Procedural textures (thesis Table D.2 / B.3.6).
TEXTURES = ("chessboard", "chessboard3d", "mandelbrot", "rainbow", "rubik", "waves", "yinyang")

#: Object keywords of the extended language and the parameters each takes (besides `at`, `rotate`).
OBJECT_PARAMS: dict[str, tuple[str, ...]] = {
    "sphere": ("radius",),
    "cylinder": ("radius", "height"),
    "plane": ("size",),
    "light": ("color", "intensity"),
    "camera": ("distance", "magnification"),
    "key": (),
}
VECTOR_PARAMS = frozenset({"color", "at"})

CURVE_SHAPES = {"curve": ("hermite", "bspline"), "chain": ("parabola",)}
