"""The kind table: every object kind, displacement and texture of the language, written once.

One entry answers "what is X and what are its parameters" for every consumer: the reserved words
(fdd_lang.keywords), the grammar's object rules (fdd_lang.parser fills them in from here), the
classic fast path, lowering (one `build` per kind for classic, extended and fast-path
statements), the value checks (each parameter's validator), `scene_to_text`, `fddc fmt`, the
completion data and the tables of docs/language.md (`python -m fdd_lang.kinds_table`
prints them; tests/test_kinds.py fails when the docs disagree). The language server reads its
hover text, completion snippets and signature help from here.

Public API:

    KINDS                      name -> Kind, in declaration order ("sphere", ..., "parabola")
    by_name(kind)              the Kind of an IR geometry kind; UnknownKind if there is none
    by_keyword(word)           the kinds a statement keyword declares ("curve" -> hermite, bspline)
    by_shape(keyword, shape)   the kind of `curve NAME hermite`, or None
    by_generator(gen)          the kind a classic `NEW "FDDObj.Read..."` builds, or None
    build(kind, values)        its IR geometry from parameter values (defaults filled in)
    DISPLACEMENTS              name -> DisplacementKind (wheel, salto, translation, rotate)
    displacement_by_generator(gen)   the DisplacementKind of `d "FDDDis.New..."`, or None
    TEXTURES                   name -> Texture (name and one-line doc)
    register(kind), unregister(name)  add or remove a kind at run time (tests do, for a torus)

Each `Kind` and `DisplacementKind` has `.params`, a tuple of `Param` with name, type, default,
unit, doc and validator. A validator takes one value and gives `(code, problem)` or None; it
knows nothing of where the value came from, so the same check can later run over every value a
time-variate parameter takes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, fields, is_dataclass
from functools import cached_property
from types import MappingProxyType
from typing import Any, Literal

from fdd_lang import ir

ParamType = Literal["number", "integer", "vector", "color", "points", "vectors", "numbers"]
#: The parameter types a parameter track may drive (`Param.varies`).
VARYING_TYPES = frozenset({"number", "vector", "color"})
#: one value -> (diagnostic code, what is wrong, e.g. "must be positive, got 0") or None
Validator = Callable[[Any], "tuple[str, str] | None"]


class UnknownKind(KeyError):
    """A geometry kind, keyword or generator that the table does not hold."""


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


#: The default of a parameter that has none: it must be given.
REQUIRED: Any = _Required()


def _g(x: float) -> str:
    return f"{x:g}"


# --------------------------------------------------------------------------- validators


def positive(v: float) -> tuple[str, str] | None:
    """> 0 and finite."""
    if v > 0 and v != math.inf:
        return None
    if not math.isfinite(v):
        return ("E405", f"is not finite ({v})")
    return ("E404", f"must be positive, got {_g(v)}")


def non_negative(v: float) -> tuple[str, str] | None:
    """>= 0 and finite."""
    if v >= 0 and v != math.inf:
        return None
    if not math.isfinite(v):
        return ("E405", f"is not finite ({v})")
    return ("E404", f"must not be negative, got {_g(v)}")


def colour(v: tuple[float, ...]) -> tuple[str, str] | None:
    """Three finite components, none negative."""
    if len(v) == 3 and v[0] >= 0 and v[1] >= 0 and v[2] >= 0 and v[0] + v[1] + v[2] < math.inf:
        return None  # NaN fails every comparison
    if not all(map(math.isfinite, v)):
        return ("E405", f"is not finite {tuple(v)}")
    if any(c < 0 for c in v):
        return ("E404", f"must not be negative, got ({', '.join(map(_g, v))})")
    return ("E404", f"must have 3 components, got {len(v)}")


def nonzero_vector(v: tuple[float, ...]) -> tuple[str, str] | None:
    """Three finite components, not all zero (a direction)."""
    if len(v) == 3 and all(map(math.isfinite, v)) and any(v):
        return None
    if not all(map(math.isfinite, v)):
        return ("E405", f"is not finite {tuple(v)}")
    return ("E404", "must have a positive length, got (0, 0, 0)")


def at_least_one(v: int) -> tuple[str, str] | None:
    """A whole number >= 1."""
    return None if v >= 1 else ("E404", f"must be at least 1, got {v}")


# --------------------------------------------------------------------------- table entries


@dataclass(frozen=True)
class Param:
    """One parameter of a kind: an IR field, how it is written and what values it accepts."""

    name: str  # the IR field it sets
    type: ParamType
    default: Any = REQUIRED  # a value, or a function of the other values (see `Kind.defaults`)
    unit: str = ""
    doc: str = ""
    validator: Validator | None = None
    #: the extended-language word that sets it (`size` sets plane width and depth, in order);
    #: "" for the parameters of curve statements, which their own syntax gives
    word: str = ""
    label: str = ""  # how messages name it ("colour"); the name by default

    @property
    def what(self) -> str:
        return self.label or self.name

    @property
    def varies(self) -> bool:
        """Whether a track may drive it over time (docs/language.md, parameter tracks): numbers and
        vectors do; whole numbers and point lists shape a kind's structure and do not."""
        return self.type in VARYING_TYPES

    def default_text(self) -> str:
        d = self.default
        if d is REQUIRED:
            return "required"
        if callable(d):
            return getattr(d, "__doc__", None) or "derived"
        if isinstance(d, tuple):
            return "(" + ", ".join(_g(x) for x in d) + ")"
        return _g(d) if isinstance(d, float | int) else str(d)


@dataclass(frozen=True)
class Positional:
    """Classic parameters: one plain number per named parameter, in this order."""

    names: tuple[str, ...]


@dataclass(frozen=True)
class CountedPoints:
    """Classic parameters: a count, then that many `( x y z )` groups for the parameter `param`."""

    param: str
    minimum: int = 2


ClassicForm = Positional | CountedPoints


@dataclass(frozen=True)
class Kind:
    """An object kind: its IR class, how it is written (classic and extended) and its role."""

    name: str  # the IR geometry's `kind`
    ir_class: type
    keyword: str  # the extended statement keyword ("curve" for hermite and bspline)
    params: tuple[Param, ...]
    doc: str
    shape: str | None = None  # `curve NAME hermite`: the word after the name, for curve statements
    generator: str | None = None  # the classic `NEW` generator
    classic: ClassicForm | None = None  # how the classic generator takes its parameters
    prefix: str = ""  # auto names of classic objects: PREFIX_1, PREFIX_2, ...
    path: bool = False  # a curve that `p NAME` follows
    drawable: bool = False  # renderers draw it
    light: bool = False
    camera: bool = False
    key: bool = False  # a bare coordinate system
    #: checks across parameters (counts that must agree): geometry, object name -> (code, message)
    check: Callable[[Any, str], Iterable[tuple[str, str]]] | None = None

    def __post_init__(self) -> None:
        if not self.prefix:
            object.__setattr__(self, "prefix", self.name)

    @property
    def curve(self) -> bool:
        """Written as a curve statement (`curve`/`chain NAME SHAPE { points }`)."""
        return self.shape is not None

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise UnknownKind(f"{self.name} has no parameter '{name}'")

    @cached_property
    def validators(self) -> tuple[tuple[str, Validator, str], ...]:
        """(IR field, validator, how messages name it) of each parameter that has a validator."""
        return tuple((p.name, p.validator, f"{self.name} {p.what}") for p in self.params if p.validator)

    def words(self) -> Mapping[str, tuple[Param, ...]]:
        """Extended-language word -> the parameters it sets, in order (`size` -> width, depth).

        Made once per kind (lowering asks for it at every object statement); read-only."""
        return self._words

    @cached_property
    def _words(self) -> Mapping[str, tuple[Param, ...]]:
        out: dict[str, list[Param]] = {}
        for p in self.params:
            if p.word:
                out.setdefault(p.word, []).append(p)
        return MappingProxyType({w: tuple(ps) for w, ps in out.items()})

    def classic_names(self) -> tuple[str, ...]:
        """The classic parameters as the docs and messages name them."""
        c = self.classic
        if isinstance(c, Positional):
            return c.names
        if isinstance(c, CountedPoints):
            return ("tips",)
        return ()

    def build(self, values: Mapping[str, Any]) -> Any:
        """The IR geometry from parameter values; omitted parameters take their defaults."""
        if len(values) != len(self.params):
            done = dict(values)
            for p in self.params:
                if p.name not in done:
                    d = p.default
                    if d is REQUIRED:
                        raise ValueError(f"{self.name}: parameter '{p.name}' is required")
                    done[p.name] = d(done) if callable(d) else d
            values = done
        try:
            return self.ir_class(**values)
        except TypeError:
            extra = set(values) - {p.name for p in self.params}
            raise ValueError(f"{self.name}: no parameter {', '.join(sorted(extra))}") from None

    def defaults(self) -> Any:
        """The geometry every parameter of which is its default (what a bare `NEW` gives)."""
        return self.build({})


@dataclass(frozen=True)
class DisplacementKind:
    """A displacement: the classic generator, the extended function and its parameters."""

    name: str  # the IR `Displacement.kind`
    params: tuple[Param, ...]
    doc: str
    generator: str | None = None  # classic `d "FDDDis.New..."`; None: extended language only

    @cached_property
    def signature(self) -> tuple[str, ...]:
        """"v" for a vector argument, "n" for a number, in order."""
        return tuple("v" if p.type == "vector" else "n" for p in self.params)

    @cached_property
    def flat_count(self) -> int:
        """How many plain numbers the classic and the flat form take."""
        return sum(3 if p.type == "vector" else 1 for p in self.params)


@dataclass(frozen=True)
class Texture:
    name: str
    doc: str


# --------------------------------------------------------------------------- curve checks


def _points_check(kind: str, g: Any, name: str) -> list[tuple[str, str]]:
    out = []
    if not all(all(map(math.isfinite, p)) for p in g.points):
        out.append(("E405", f"a point of '{name}' is not finite"))
    if len(g.points) < 2:
        out.append(("E404", f"{kind} curve '{name}' needs at least 2 points, got {len(g.points)}"))
    return out


def _check_hermite(g: Any, name: str) -> list[tuple[str, str]]:
    out = _points_check("hermite", g, name)
    if not all(all(map(math.isfinite, t)) for t in g.tangents):
        out.append(("E405", f"a tangent of '{name}' is not finite"))
    if len(g.tangents) != len(g.points):
        out.append(("E404", f"hermite curve '{name}' needs one tangent per point: "
                    f"{len(g.points)} points, {len(g.tangents)} tangents"))
    return out


def _check_bspline(g: Any, name: str) -> list[tuple[str, str]]:
    return _points_check("bspline", g, name)  # the degree has its own validator


def _check_parabola(g: Any, name: str) -> list[tuple[str, str]]:
    out = _points_check("parabola", g, name)
    arcs = max(len(g.points) - 1, 0)
    if len(g.times) != arcs:
        out.append(("E404", f"parabola '{name}' needs one throw time per arc: {len(g.points)} "
                    f"points make {arcs} arcs, got {len(g.times)} times"))
    if not all(map(math.isfinite, g.times)):
        out.append(("E405", f"a throw time of '{name}' is not finite"))
    else:
        bad = [t for t in g.times if t <= 0]
        if bad:
            out.append(("E404", f"throw times of '{name}' must be positive, got {_g(bad[0])}"))
    return out


def _check_torus(g: Any, name: str) -> list[tuple[str, str]]:
    """A ring torus only: a tube as wide as the ring or wider (a horn or spindle torus) would pass
    through the axis, where (u, v) and the outline fold over."""
    r, t = g.radius, g.tube
    if positive(r) is None and positive(t) is None and not t < r:
        return [("E404", f"torus tube of '{name}' must be less than its radius {_g(r)}, got {_g(t)}")]
    return []


def _one_second_per_arc(values: Mapping[str, Any]) -> tuple[float, ...]:
    """1 s per arc"""
    return (1.0,) * max(len(values["points"]) - 1, 0)


# --------------------------------------------------------------------------- the table

_LEN = "scene units"
_POINTS = Param("points", "points", doc="the points the curve passes through or is shaped by")

_BUILTIN: tuple[Kind, ...] = (
    Kind("sphere", ir.Sphere, "sphere", (
        Param("radius", "number", 1.0, _LEN, "radius, centred on the origin", positive, "radius"),
    ), "a sphere centred on its CS origin", generator="FDDObj.ReadSphere",
        classic=Positional(("radius",)), drawable=True),
    Kind("cylinder", ir.Cylinder, "cylinder", (
        Param("radius", "number", 1.0, _LEN, "radius of the discs", positive, "radius"),
        Param("height", "number", 1.0, _LEN, "from the base disc at z = 0 to the top disc", positive,
              "height"),
    ), "a capped cylinder along +z, its base disc at z = 0", generator="FDDObj.ReadCylinder",
        classic=Positional(("radius", "height")), drawable=True),
    Kind("plane", ir.Plane, "plane", (
        Param("width", "number", 2.0, _LEN, "extent along x", positive, "size"),
        Param("depth", "number", 2.0, _LEN, "extent along y", positive, "size"),
    ), "a bounded rectangle in the xy-plane, centred on the origin, normal +z",
        generator="FDDObj.ReadPlane", classic=Positional(()), drawable=True),
    Kind("torus", ir.Torus, "torus", (
        Param("radius", "number", 1.0, _LEN, "radius of the ring (the tube's centre circle) in the xy-plane",
              positive, "radius"),
        Param("tube", "number", 0.25, _LEN, "radius of the tube; less than `radius`", positive, "tube"),
    ), "a ring torus around the z axis, centred on the origin", drawable=True, check=_check_torus),
    Kind("light", ir.Light, "light", (
        Param("color", "color", (1.0, 1.0, 1.0), "RGB", "colour of the light", colour, "color", "colour"),
        Param("intensity", "number", 1.0, "", "brightness factor", non_negative, "intensity"),
    ), "a point light at its CS origin", generator="FDDObj.ReadLight", classic=Positional(()),
        light=True),
    Kind("camera", ir.Camera, "camera", (
        Param("distance", "number", 1.0, _LEN, "eye at (-distance, 0, 0), looking along +x", positive,
              "distance"),
        Param("magnification", "number", 1.0, "", "zoom factor of the image plane", positive,
              "magnification"),
    ), "a camera looking along its CS's +x axis, +z up", generator="FDDObj.ReadCamera",
        classic=Positional(("distance", "magnification")), camera=True),
    Kind("key", ir.Key, "key", (), "a named coordinate system with no geometry",
         generator="FDDObj.ReadKey", classic=Positional(()), key=True),
    Kind("hermite", ir.HermiteCurve, "curve", (
        _POINTS,
        Param("tangents", "vectors", doc="the curve's tangent at each point (`P tangent T`)"),
    ), "a C1 space curve through the points with the given tangents", shape="hermite", path=True,
        check=_check_hermite),
    Kind("bspline", ir.BSplineCurve, "curve", (
        _POINTS,
        Param("degree", "integer", 3, "", "polynomial degree; needs at least degree + 1 points",
              at_least_one, "degree"),
    ), "a B-spline over the points, endpoint-interpolating", shape="bspline", path=True,
        check=_check_bspline),
    Kind("parabola", ir.ParabolaChain, "chain", (
        _POINTS,
        Param("times", "numbers", _one_second_per_arc, "s", "flight time of each arc", word="times"),
    ), "ballistic arcs under gravity from each point to the next", shape="parabola",
        generator="FDDObj.ReadParabolaChain", classic=CountedPoints("points"), path=True,
        check=_check_parabola),
)

_AXIS = "rotation axis (any length but zero)"
DISPLACEMENTS: dict[str, DisplacementKind] = {d.name: d for d in (
    DisplacementKind("wheel", (
        Param("axis", "vector", doc=_AXIS),
        Param("frequency", "number", unit="turns/s", doc="turns per second"),
    ), "rotation about the axis, `frequency` turns per second", "FDDDis.NewWheel"),
    DisplacementKind("salto", (
        Param("axis", "vector", doc=_AXIS),
        Param("turns", "number", unit="turns", doc="full turns over the state's interval, eased"),
    ), "`turns` eased full turns over the state's interval", "FDDDis.NewSalto"),
    DisplacementKind("translation", (
        Param("offset", "vector", unit=_LEN, doc="offset reached at tb"),
    ), "offset growing linearly from 0 at ta to `offset` at tb", "FDDDis.NewTranslation"),
    DisplacementKind("rotate", (
        Param("axis", "vector", doc=_AXIS),
        Param("degrees", "number", unit="degrees", doc="angle of the constant rotation"),
    ), "a constant rotation (extended language only)"),
)}

TEXTURES: dict[str, Texture] = {t.name: t for t in (
    Texture("chessboard", "black and white squares over the surface's (u, v)"),
    Texture("chessboard3d", "a solid 3-D chessboard of unit cubes in the object's CS"),
    Texture("mandelbrot", "the Mandelbrot set over (u, v)"),
    Texture("rainbow", "hue bands along u"),
    Texture("rubik", "coloured squares like a Rubik's cube face"),
    Texture("waves", "solid concentric waves in the object's CS"),
    Texture("yinyang", "the yin-yang symbol over (u, v)"),
)}

#: Parameters every positioned object has besides its kind's, which only a parameter track sets
#: (`up { at 0: (1, 0, 0) }`): the up-vector of look-at and derivative states (thesis §2.2.5).
OBJECT_PARAMS: dict[str, Param] = {p.name: p for p in (
    Param("up", "vector", None, "", "up-vector of look-at and derivative states, in the parent's CS "
          "(unset: the parent's +z)", nonzero_vector, "up"),
)}
#: Scene settings a parameter track may drive (`scene { ambient { at 0: (0.1, 0.1, 0.1) } }`).
SCENE_PARAMS: dict[str, Param] = {p.name: p for p in (
    Param("ambient", "color", (0.1, 0.1, 0.1), "RGB", "ambient light", colour, "ambient"),
)}


def track_param(kind: Kind, word: str) -> Param | None:
    """The parameter a track block named `word` drives on an object of `kind`: a parameter word
    that sets one parameter (`radius`, `color`), a parameter's own name (`width`, `depth` of the
    plane's `size`), or an object parameter (`up`); None when there is none."""
    ps = kind.words().get(word)
    if ps is not None and len(ps) == 1:
        return ps[0]
    for p in kind.params:
        if p.name == word:
            return p
    return OBJECT_PARAMS.get(word)


# --------------------------------------------------------------------------- lookups

KINDS: dict[str, Kind] = {}
_BY_GENERATOR: dict[str, Kind] = {}
_BY_KEYWORD: dict[str, tuple[Kind, ...]] = {}
_DIS_BY_GENERATOR: dict[str, DisplacementKind] = {
    d.generator: d for d in DISPLACEMENTS.values() if d.generator}
_LISTENERS: list[Callable[[], None]] = []
#: counts changes of the table; derived views that cache compare it
generation = 0


def by_name(kind: str) -> Kind:
    k = KINDS.get(kind)
    if k is None:
        raise UnknownKind(f"unknown geometry kind '{kind}' (known: {', '.join(KINDS)})")
    return k


def by_keyword(word: str) -> tuple[Kind, ...]:
    return _BY_KEYWORD.get(word, ())


def by_shape(keyword: str, shape: str) -> Kind | None:
    for k in _BY_KEYWORD.get(keyword, ()):
        if k.shape == shape:
            return k
    return None


def by_generator(gen: str) -> Kind | None:
    return _BY_GENERATOR.get(gen)


def generators() -> dict[str, Kind]:
    """Classic generator -> kind (a read-only view: do not change it)."""
    return _BY_GENERATOR


def displacement_by_generator(gen: str) -> DisplacementKind | None:
    return _DIS_BY_GENERATOR.get(gen)


def displacement_generators() -> dict[str, DisplacementKind]:
    return _DIS_BY_GENERATOR


def build(kind: str, values: Mapping[str, Any]) -> Any:
    """The IR geometry of `kind` from its parameter values (see `Kind.build`)."""
    return by_name(kind).build(values)


def object_keywords() -> tuple[str, ...]:
    """Keywords of object statements with a name and word parameters (`sphere N radius 1`)."""
    return tuple(dict.fromkeys(k.keyword for k in KINDS.values() if not k.curve))


def curve_keywords() -> dict[str, tuple[str, ...]]:
    """Curve statement keyword -> its shapes (`curve` -> hermite, bspline)."""
    out: dict[str, list[str]] = {}
    for k in KINDS.values():
        if k.shape is not None:
            out.setdefault(k.keyword, []).append(k.shape)
    return {w: tuple(s) for w, s in out.items()}


def param_words() -> tuple[str, ...]:
    """Every parameter word of object statements (reserved in the extended language)."""
    return tuple(dict.fromkeys(w for k in KINDS.values() if not k.curve for w in k.words()))


def on_change(fn: Callable[[], None]) -> None:
    """Call `fn` after every register/unregister (derived views refresh themselves)."""
    _LISTENERS.append(fn)


def _validate(kind: Kind) -> None:
    if not (isinstance(kind.ir_class, type) and is_dataclass(kind.ir_class)):
        raise ValueError(f"{kind.name}: the IR class must be a dataclass")
    names = {f.name for f in fields(kind.ir_class)}
    if "kind" not in names or kind.ir_class.__dataclass_fields__["kind"].default != kind.name:
        raise ValueError(f"{kind.name}: {kind.ir_class.__name__}.kind must default to '{kind.name}'")
    missing = {p.name for p in kind.params} - names
    if missing:
        raise ValueError(f"{kind.name}: {kind.ir_class.__name__} has no field {', '.join(sorted(missing))}")
    if isinstance(kind.classic, Positional) and set(kind.classic.names) - {p.name for p in kind.params}:
        raise ValueError(f"{kind.name}: a classic parameter is not a parameter")
    if (kind.generator is None) != (kind.classic is None):
        raise ValueError(f"{kind.name}: a classic generator needs its classic form and the other way")
    if kind.shape is not None and kind.keyword not in ("curve", "chain"):
        raise ValueError(f"{kind.name}: curve kinds are written with the grammar's 'curve' or 'chain'")
    for w, ps in kind.words().items():
        if len(ps) > 1 and w != "size":
            raise ValueError(f"{kind.name}: only 'size' may set two parameters (the grammar's rule)")


def register(kind: Kind) -> None:
    """Add a kind; its keyword, words and generator become part of the language."""
    global generation
    _validate(kind)
    if kind.name in KINDS:
        raise ValueError(f"kind '{kind.name}' is already registered")
    if kind.generator is not None and kind.generator in _BY_GENERATOR:
        raise ValueError(f"generator '{kind.generator}' is already registered")
    if kind.shape is None and _BY_KEYWORD.get(kind.keyword):
        raise ValueError(f"keyword '{kind.keyword}' already declares a kind")
    KINDS[kind.name] = kind
    if kind.generator is not None:
        _BY_GENERATOR[kind.generator] = kind
    _BY_KEYWORD[kind.keyword] = _BY_KEYWORD.get(kind.keyword, ()) + (kind,)
    ir.register_geometry(kind.ir_class, path=kind.path)
    generation += 1
    for fn in _LISTENERS:
        fn()


def unregister(name: str) -> None:
    """Remove a kind added by `register` (the built-in kinds stay)."""
    global generation
    kind = by_name(name)
    del KINDS[name]
    if kind.generator is not None:
        del _BY_GENERATOR[kind.generator]
    rest = tuple(k for k in _BY_KEYWORD[kind.keyword] if k.name != name)
    if rest:
        _BY_KEYWORD[kind.keyword] = rest
    else:
        del _BY_KEYWORD[kind.keyword]
    ir.unregister_geometry(kind.ir_class)
    generation += 1
    for fn in _LISTENERS:
        fn()


for _k in _BUILTIN:
    register(_k)
BUILTIN_KINDS = tuple(k.name for k in _BUILTIN)


# --------------------------------------------------------------------------- docs and editor data


def snippet(kind: Kind) -> str:
    """An LSP snippet for a new object of this kind (`sphere ${1:name} radius ${2:1}`)."""
    if kind.curve:
        tangents = any(p.name == "tangents" for p in kind.params)
        first = "(0, 0, 0) tangent (1, 0, 0)" if tangents else "(0, 0, 0)"
        return f"{kind.keyword} ${{1:name}} {kind.shape} {{\n  {first}\n  $0\n}}"
    parts = [kind.keyword, "${1:name}"]
    n = 2
    if kind.shape is not None and kind.keyword not in ("curve", "chain"):
        raise ValueError(f"{kind.name}: curve kinds are written with the grammar's 'curve' or 'chain'")
    for w, ps in kind.words().items():
        vals = []
        for p in ps:
            vals.append(f"${{{n}:{p.default_text()}}}")
            n += 1
        parts.append(w + " " + " ".join(vals))
    return " ".join(parts)


def _md_cell(s: str) -> str:
    return s.replace("|", "\\|")


def markdown() -> str:
    """The docs tables of kinds, parameters, displacements and textures (docs/language.md)."""
    out = ["| kind | statement | classic generator | parameters | IR | role |", "|---|---|---|---|---|---|"]
    for k in KINDS.values():
        stmt = f"`{k.keyword} N {k.shape}`" if k.curve else f"`{k.keyword} N`"
        gen = "—"
        if k.generator is not None:
            gen = f"`{k.generator}` {' '.join(k.classic_names()) or '(none)'}"
            if isinstance(k.classic, CountedPoints):
                gen += ", then tips × `( x y z )`"
        params = "; ".join(_param_text(p) for p in k.params) or "—"
        roles = ", ".join(r for r in ("path", "drawable", "light", "camera", "key") if getattr(k, r)) or "—"
        ir_name = k.ir_class.__name__
        out.append(f"| `{k.name}` | {stmt} | {gen} | {_md_cell(params)} | `{ir_name}` | {roles} |")
    out += ["", "| displacement | extended | classic generator | parameters | meaning |",
            "|---|---|---|---|---|"]
    for d in DISPLACEMENTS.values():
        sig = ", ".join(p.name for p in d.params)
        params = "; ".join(_param_text(p) for p in d.params)
        gen = f"`{d.generator}`" if d.generator else "—"
        out.append(f"| `{d.name}` | `{d.name}({sig})` | {gen} | {_md_cell(params)} | {_md_cell(d.doc)} |")
    out += ["", "| texture | what it is |", "|---|---|"]
    out += [f"| `{t.name}` | {t.doc} |" for t in TEXTURES.values()]
    return "\n".join(out) + "\n"


def _param_text(p: Param) -> str:
    word = f"`{p.word}` " if p.word and p.word != p.name else ""
    unit = f", {p.unit}" if p.unit else ""
    d = "" if p.default is REQUIRED else f" = {p.default_text()}"
    return f"{word}{p.name} ({p.type}{unit}{d}): {p.doc}"


MARK_BEGIN = "<!-- kinds table: generated by `python -m fdd_lang.kinds_table --write`; do not edit -->"
MARK_END = "<!-- end of kinds table -->"


def with_table(doc: str) -> str:
    """`doc` (docs/language.md) with the text between the markers replaced by `markdown()`."""
    head, sep, rest = doc.partition(MARK_BEGIN)
    _, sep2, tail = rest.partition(MARK_END)
    if not sep or not sep2:
        raise ValueError("the kinds table markers are missing")
    return f"{head}{MARK_BEGIN}\n{markdown()}{MARK_END}{tail}"
