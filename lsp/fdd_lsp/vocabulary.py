"""Everything the server knows about the language's words, read from ONE place.

Kinds, parameters, generators, displacements, textures and reserved words come from
`fdd_lang.kinds` (the descriptions), `fdd_lang.registry` (the signatures) and `fdd_lang.keywords`;
every feature of the server reads them through this module only: completion, signature help,
inlay hints, semantic tokens and code actions through `entry`/`entries`, the hover through
`kind`, `generator`, `displacement`, `texture` and the flat parameter names.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from fdd_engine.render.textures import TEXTURE_DIMS
from fdd_lang import keywords as K
from fdd_lang import kinds
from fdd_lang import registry as R
from fdd_lang.expr import FUNCTIONS

#: Words that can never be a name anywhere (statement keywords and the extended keywords),
#: plus the built-in constants, which a name would shadow.
RESERVED: frozenset[str] = K.STATEMENT_WORDS | K.EXTENDED_KEYWORDS | K.CLASSIC_RESERVED
BUILTIN_CONSTANTS: tuple[str, ...] = ("pi", "e", "deg")
STATEMENT_WORDS: frozenset[str] = K.STATEMENT_WORDS
KEYWORDS: frozenset[str] = RESERVED
TEXTURES: tuple[str, ...] = R.TEXTURES
FUNCTION_NAMES: tuple[str, ...] = tuple(sorted(FUNCTIONS))
INTERPOLATIONS: tuple[str, ...] = ("C0", "C1")
_NAME_RE = re.compile(r"[^\W\d]\w*\Z")
_INTERP_RE = re.compile(r"C[0-9]+\Z")


def valid_name(name: str) -> str | None:
    """None when `name` can name an object, constant or displacement; otherwise why not."""
    if not _NAME_RE.match(name):
        return f"'{name}' is not a name (a letter or '_', then letters, digits or '_')"
    if name in RESERVED:
        return f"'{name}' is a reserved word"
    if name in BUILTIN_CONSTANTS:
        return f"'{name}' is a built-in constant"
    if _INTERP_RE.match(name):
        return f"'{name}' reads as an interpolation"
    return None


@dataclass(frozen=True)
class Param:
    name: str
    vector: bool  # three numbers (x, y, z)
    doc: str


#: what each category is called in a hover's title
_WHAT = {"kind": "object kind", "generator": "classic generator", "displacement": "displacement",
         "classic-displacement": "classic displacement", "texture": "texture", "function": "function"}


@dataclass(frozen=True)
class Entry:
    """One word of the vocabulary: what it is, its parameters and a sentence about it."""

    word: str
    category: str  # "kind", "generator", "displacement", "classic-displacement", "texture", "function"
    params: tuple[Param, ...]
    doc: str
    kind: str = ""  # the IR kind a generator or displacement builds

    @property
    def name(self) -> str:
        return self.word

    @property
    def what(self) -> str:
        """The category as a hover says it ("classic displacement")."""
        return _WHAT[self.category]

    @property
    def names(self) -> tuple[str, ...]:
        """The parameter names in positional order, a vector as one name."""
        return tuple(p.name for p in self.params)

    @property
    def flat_names(self) -> tuple[str, ...]:
        """The names of the numbers as a classic list writes them (a vector's three: ax ay az)."""
        out: list[str] = []
        for p in self.params:
            out.extend(_flat(p.name) if p.vector else (p.name,))
        return tuple(out)


_PARAM_DOCS = {
    "radius": "radius of the sphere or cylinder",
    "height": "height of the cylinder along +z (base at z = 0)",
    "distance": "eye distance behind the camera's origin (eye at (-distance, 0, 0))",
    "magnification": "zoom factor of the camera",
    "tips": "number of points of the parabola chain, then that many ( x y z ) groups",
    "size": "width and depth of the plane (W D)",
    "color": "light colour (r, g, b)",
    "intensity": "light intensity",
    "axis": "rotation axis (x, y, z)",
    "frequency": "turns per second",
    "turns": "full turns over the state's interval (eased)",
    "offset": "offset reached at the state's end (dx, dy, dz)",
    "degrees": "constant rotation angle in degrees",
    "scale": "size of one repeat of the pattern",
}

#: the three numbers of a vector parameter, as classic lists and inlay hints name them
_FLAT = {"axis": ("ax", "ay", "az"), "offset": ("dx", "dy", "dz")}


def _flat(name: str) -> tuple[str, str, str]:
    got = _FLAT.get(name)
    return got if got is not None else (f"{name}.x", f"{name}.y", f"{name}.z")


def _sentence(doc: str) -> str:
    return f"{doc[0].upper()}{doc[1:]}."


# Kind, displacement and texture descriptions are the kind table's (fdd_lang.kinds), written once.
_KIND_DOCS = {k.name: _sentence(k.doc) for k in kinds.KINDS.values()}
_DIS_DOCS = {d.name: _sentence(d.doc) for d in kinds.DISPLACEMENTS.values()}
_TEXTURE_DOCS = {t.name: t.doc for t in kinds.TEXTURES.values()}


def _param(name: str, vector: bool = False) -> Param:
    return Param(name, vector, _PARAM_DOCS.get(name, name))


def _build() -> dict[tuple[str, str], Entry]:
    out: dict[tuple[str, str], Entry] = {}
    for kind, names in R.OBJECT_PARAMS.items():
        params = tuple(_param(n, n in R.VECTOR_PARAMS) for n in names)
        out["kind", kind] = Entry(kind, "kind", params, _KIND_DOCS[kind], kind)
    for gen, spec in R.PRIMITIVES.items():
        params = tuple(_param(n) for n in spec.params)
        out["generator", gen] = Entry(gen, "generator", params, _KIND_DOCS[spec.kind], spec.kind)
    for name, spec in R.DISPLACEMENTS.items():
        params = tuple(_param(n, s == "v") for s, n in zip(spec.signature, spec.names, strict=True))
        out["displacement", name] = Entry(name, "displacement", params, _DIS_DOCS[spec.kind], spec.kind)
    for gen, spec in R.CLASSIC_DISPLACEMENTS.items():
        flat: list[Param] = []
        for s, n in zip(spec.signature, spec.names, strict=True):
            if s == "v":
                flat.extend(Param(f, False, f"{_PARAM_DOCS[n]}: {c}")
                            for f, c in zip(_flat(n), "xyz", strict=True))
            else:
                flat.append(_param(n))
        out["classic-displacement", gen] = Entry(
            gen, "classic-displacement", tuple(flat), _DIS_DOCS[spec.kind], spec.kind
        )
    for t in R.TEXTURES:
        where = "(u, v)" if TEXTURE_DIMS[t] == 2 else "the object-space point"
        doc = f"{_sentence(_TEXTURE_DOCS[t])} Reads {where}."
        out["texture", t] = Entry(t, "texture", (_param("scale"),), doc)
    for f, (sig, _) in FUNCTIONS.items():
        args = ", ".join("a vector" if c == "v" else "a number" for c in sig)
        out["function", f] = Entry(f, "function", (), f"Built-in function `{f}` of {args}.")
    return out


ENTRIES: dict[tuple[str, str], Entry] = _build()


def entry(category: str, word: str) -> Entry | None:
    return ENTRIES.get((category, word))


def entries(category: str) -> list[Entry]:
    return [e for (c, _), e in ENTRIES.items() if c == category]


def kind_of_generator(gen: str) -> str | None:
    spec = R.PRIMITIVES.get(gen)
    return spec.kind if spec is not None else None


def generator_of_kind(kind: str) -> str | None:
    """The classic generator that builds `kind`, or None (curves, for instance, have none)."""
    for gen, spec in R.PRIMITIVES.items():
        if spec.kind == kind:
            return gen
    return None


def classic_displacement_of(kind: str) -> str | None:
    for gen, spec in R.CLASSIC_DISPLACEMENTS.items():
        if spec.kind == kind:
            return gen
    return None


#: Classic state heads: the positional fields of `( ta tb C1 ... )`.
CLASSIC_STATE_PARAMS: tuple[Param, ...] = (
    Param("ta", False, "the state's start time (s)"),
    Param("tb", False, "the state's end time (s)"),
    Param("interpolation", False, "C0 or C1: how the track moves on toward the next state"),
)


# --------------------------------------------------------------------------- the hover's reads


def kind(name: str) -> Entry | None:
    """An object kind word of the extended language (`sphere`) or any IR geometry kind (`hermite`)."""
    got = ENTRIES.get(("kind", name))
    if got is None and name in _KIND_DOCS:  # a kind with no word of its own: no parameters to list
        got = Entry(name, "kind", (), _KIND_DOCS[name], name)
    return got


def generator(name: str) -> Entry | None:
    """A classic `NEW "FDDObj.Read…"` generator or a classic `d "FDDDis.New…"` displacement."""
    name = name.strip('"')
    return ENTRIES.get(("generator", name)) or ENTRIES.get(("classic-displacement", name))


def displacement(name: str) -> Entry | None:
    return ENTRIES.get(("displacement", name))


def texture(name: str) -> Entry | None:
    return ENTRIES.get(("texture", name))


def displacement_params(kind_or_generator: str) -> tuple[str, ...] | None:
    """The flat names of a displacement's numbers, given its extended name or classic generator."""
    name = kind_or_generator.strip('"')
    e = ENTRIES.get(("displacement", name)) or ENTRIES.get(("classic-displacement", name))
    return e.flat_names if e is not None else None


def primitive_params(generator_name: str) -> tuple[str, ...] | None:
    e = ENTRIES.get(("generator", generator_name.strip('"')))
    return e.names if e is not None else None
