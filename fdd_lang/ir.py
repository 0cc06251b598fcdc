"""The typed intermediate representation of an FDD scene.

Everything downstream (engine, renderers, exporters, language server) consumes this model and
nothing else: the IR never holds a Lark tree, never holds an unevaluated expression, and is
immutable. Spans are carried for diagnostics and editor features but take no part in equality, so
two scenes that mean the same are equal whatever their layout.

References between objects are by name (`Ref`); a checked scene guarantees every name resolves
(`Scene.object(name)`), to an object of the right kind, without cycles.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any, Literal

from fdd_lang.span import NO_SPAN, Span, fast_init

IR_VERSION = 1

Vec3 = tuple[float, float, float]
Interpolation = Literal["C0", "C1"]


def _span() -> Any:
    return field(default=NO_SPAN, compare=False, repr=False)


# The classes a large scene has many of (states, positions, references, objects) are slotted and
# built by `span.fast_init`: a 10,000-line classic scene has about 100,000 of them.


# --------------------------------------------------------------------------- references


@fast_init
@dataclass(frozen=True, slots=True)
class Ref:
    """A use of an object's name; resolved through `Scene.object`."""

    name: str
    span: Span = _span()


# --------------------------------------------------------------------------- geometry
# Each primitive is expressed in its own coordinate system (the object's CS).


@dataclass(frozen=True)
class Sphere:
    """Centred on the CS origin."""

    radius: float
    kind: Literal["sphere"] = "sphere"


@dataclass(frozen=True)
class Cylinder:
    """Axis +z, base disc at z = 0, top disc at z = height; capped."""

    radius: float
    height: float
    kind: Literal["cylinder"] = "cylinder"


@dataclass(frozen=True)
class Plane:
    """A bounded rectangle in the CS's xy-plane, centred on the origin, normal +z."""

    width: float = 2.0
    depth: float = 2.0
    kind: Literal["plane"] = "plane"


@dataclass(frozen=True)
class Torus:
    """A ring torus around the CS's z axis, centred on the origin: the circle of radius `radius` in the
    xy-plane swept by a tube of radius `tube` (0 < tube < radius)."""

    radius: float = 1.0
    tube: float = 0.25
    kind: Literal["torus"] = "torus"


@dataclass(frozen=True)
class Light:
    """A point light at the CS origin."""

    color: Vec3 = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    kind: Literal["light"] = "light"


@dataclass(frozen=True)
class Camera:
    """Eye at (-distance, 0, 0) in the camera's CS, looking along +x, +z up (thesis §3.1)."""

    distance: float = 1.0
    magnification: float = 1.0
    kind: Literal["camera"] = "camera"


@dataclass(frozen=True)
class Key:
    """A named coordinate system with no geometry: a position (and orientation) to refer to."""

    kind: Literal["key"] = "key"


@dataclass(frozen=True)
class HermiteCurve:
    """A C1 space curve through `points` with the given tangents, one cubic segment per pair."""

    points: tuple[Vec3, ...]
    tangents: tuple[Vec3, ...]
    kind: Literal["hermite"] = "hermite"


@dataclass(frozen=True)
class BSplineCurve:
    """A B-spline of `degree` over `points` with a uniform endpoint-interpolating knot vector."""

    points: tuple[Vec3, ...]
    degree: int = 3
    kind: Literal["bspline"] = "bspline"


@dataclass(frozen=True)
class ParabolaChain:
    """Ballistic arcs under gravity (0, 0, -9.81) from points[i] to points[i+1] in times[i] seconds."""

    points: tuple[Vec3, ...]
    times: tuple[float, ...]
    kind: Literal["parabola"] = "parabola"


Geometry = (Sphere | Cylinder | Plane | Torus | Light | Camera | Key | HermiteCurve | BSplineCurve
            | ParabolaChain)
#: Geometry kinds that are paths (curves `p NAME` follows): filled from the kind table
#: (fdd_lang.kinds), which also registers every geometry class for JSON decoding.
PATH_KINDS: set[str] = set()


# --------------------------------------------------------------------------- tracks


@fast_init
@dataclass(frozen=True, slots=True)
class PointPosition:
    """`p x y z`: an implicit key at a point of the parent CS."""

    point: Vec3
    span: Span = _span()


@fast_init
@dataclass(frozen=True, slots=True)
class RefPosition:
    """`p NAME`: a key's transform, a curve followed over the state, or another object's origin."""

    target: Ref
    span: Span = _span()


Position = PointPosition | RefPosition


@fast_init
@dataclass(frozen=True, slots=True)
class LookAt:
    """`l NAME target|derivative`: orientation toward NAME, or along NAME's path derivative."""

    target: Ref
    manner: Literal["target", "derivative"] = "target"
    span: Span = _span()


@fast_init
@dataclass(frozen=True, slots=True)
class Displacement:
    """One entry of a displacement stack.

    kinds and params (docs/engine.md defines each exactly):
      wheel       (ax, ay, az, frequency)   rotation about the axis, `frequency` turns per second
      salto       (ax, ay, az, turns)       `turns` eased full turns over the state's interval
      translation (dx, dy, dz)              offset growing linearly from 0 at ta to d at tb
      rotate      (ax, ay, az, degrees)     a constant rotation (extended language)
    """

    kind: Literal["wheel", "salto", "translation", "rotate"]
    params: tuple[float, ...]
    generator: str = ""
    span: Span = _span()


@fast_init
@dataclass(frozen=True, slots=True)
class ATState:
    """A state [ta, tb] of an object's track (thesis §2.2, B.2.3.2)."""

    ta: float
    tb: float
    interpolation: Interpolation = "C1"
    position: Position | None = None
    look_at: LookAt | None = None
    displacements: tuple[Displacement, ...] = ()
    va: float = 1.0
    vb: float = 1.0
    span: Span = _span()


@fast_init
@dataclass(frozen=True, slots=True)
class SurfaceState:
    """A state of a time-variate surface (thesis §2.3, B.2.3.5)."""

    ta: float
    tb: float
    interpolation: Interpolation = "C0"
    kind: Literal["color", "texture", "picture"] = "color"
    diffuse: Vec3 = (0.8, 0.8, 0.8)
    specular: Vec3 = (0.0, 0.0, 0.0)
    emission: Vec3 = (0.0, 0.0, 0.0)
    exponent: float = 20.0
    texture: str | None = None
    picture: str | None = None
    scale: float = 1.0
    span: Span = _span()


DEFAULT_SURFACE = SurfaceState(0.0, 0.0)


@fast_init
@dataclass(frozen=True, slots=True)
class ParamState:
    """A state [ta, tb] of a parameter track: the parameter holds `value` inside it; between two
    states it is interpolated (C0 linear, C1 Hermite) with the AT states' time warp va/vb."""

    ta: float
    tb: float
    value: float | Vec3
    interpolation: Interpolation = "C1"
    va: float = 1.0
    vb: float = 1.0
    span: Span = _span()


@fast_init
@dataclass(frozen=True, slots=True)
class ParamTrack:
    """A time-variate parameter (thesis §2.1, figure 2.2): `param` names a parameter of the
    object's kind (fdd_lang.kinds), an object parameter (`up`) or a scene setting (`ambient`)."""

    param: str
    states: tuple[ParamState, ...]
    span: Span = _span()
    name_span: Span = _span()


# --------------------------------------------------------------------------- objects and scene


@fast_init
@dataclass(frozen=True, slots=True)
class Object:
    name: str
    geometry: Geometry
    parent: Ref | None = None
    track: tuple[ATState, ...] = ()
    surface: tuple[SurfaceState, ...] = ()
    generator: str | None = None
    auto_named: bool = False
    span: Span = _span()
    name_span: Span = _span()
    param_tracks: tuple[ParamTrack, ...] = ()

    @property
    def kind(self) -> str:
        return self.geometry.kind

    @property
    def is_path(self) -> bool:
        return self.geometry.kind in PATH_KINDS


@dataclass(frozen=True)
class Cut:
    """From `time` on, `camera` is the active camera (the cut list, thesis fig. 2.1)."""

    time: float
    camera: Ref
    span: Span = _span()


@dataclass(frozen=True)
class Settings:
    duration: float | None = None
    fps: float | None = None
    frames: int | None = None
    cyclic: bool = False
    width: int = 320
    height: int = 240
    shading: Literal["phong", "wireframe"] = "phong"
    spp: int = 1
    ambient: Vec3 | None = None
    span: Span = _span()
    param_tracks: tuple[ParamTrack, ...] = ()


@dataclass(frozen=True)
class Scene:
    objects: tuple[Object, ...] = ()
    cuts: tuple[Cut, ...] = ()
    settings: Settings = Settings()
    title: str | None = None
    source: str = field(default="", compare=False)
    version: int = IR_VERSION

    def object(self, name: str) -> Object | None:
        return self._index().get(name)

    def _index(self) -> dict[str, Object]:
        idx = self.__dict__.get("_idx")
        if idx is None:
            idx = {}
            for o in self.objects:  # a name means its first declaration (later ones are E211)
                idx.setdefault(o.name, o)
            object.__setattr__(self, "_idx", idx)
        return idx

    # ----------------------------------------------------------------- JSON

    def to_json(self) -> dict:
        return _encode(self)

    def dumps(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_json(), indent=indent)

    @staticmethod
    def from_json(d: dict) -> Scene:
        if d.get("version") != IR_VERSION:
            raise ValueError(f"unsupported IR version {d.get('version')!r} (this build reads {IR_VERSION})")
        scene = _decode(d)
        assert isinstance(scene, Scene)
        return scene

    @staticmethod
    def loads(text: str) -> Scene:
        return Scene.from_json(json.loads(text))


# --------------------------------------------------------------------------- (de)serialisation

_CLASSES: dict[str, type] = {c.__name__: c for c in (
    Ref, PointPosition, RefPosition, LookAt, Displacement, ATState, SurfaceState, ParamState, ParamTrack,
    Object, Cut, Settings, Scene)}


def register_geometry(cls: type, *, path: bool) -> None:
    """A geometry class the JSON form may name (called by fdd_lang.kinds for each kind)."""
    _CLASSES[cls.__name__] = cls
    kind = cls.__dataclass_fields__["kind"].default  # type: ignore[attr-defined]
    if path:
        PATH_KINDS.add(kind)


def unregister_geometry(cls: type) -> None:
    del _CLASSES[cls.__name__]
    PATH_KINDS.discard(cls.__dataclass_fields__["kind"].default)  # type: ignore[attr-defined]


def _encode(v: Any) -> Any:
    if isinstance(v, Span):
        return v.to_json()
    if is_dataclass(v):
        out: dict[str, Any] = {"type": type(v).__name__}
        for f in fields(v):
            if f.name.startswith("_"):
                continue
            out[f.name] = _encode(getattr(v, f.name))
        return out
    if isinstance(v, tuple | list):
        return [_encode(x) for x in v]
    return v


def _decode(v: Any) -> Any:
    if isinstance(v, dict) and "type" in v:
        cls = _CLASSES[v["type"]]
        kwargs = {}
        for f in fields(cls):
            if f.name in v:
                kwargs[f.name] = _decode(v[f.name])
        return cls(**kwargs)
    if isinstance(v, dict) and "start" in v and "file" in v:
        return Span.from_json(v)
    if isinstance(v, list):
        return tuple(_decode(x) for x in v)
    return v
