"""IR to text: the scene language can say everything the IR holds (what an editor would save).

`scene_to_text(scene)` writes the extended language (classic `NEW` lines for auto-named classic
objects), already in the canonical layout of `fddc fmt`; compiling the text gives back an equal
IR (spans aside). Limits: strings have no escapes, so a title or picture path containing `"` or a
line end cannot be written; names must be identifiers that are not reserved words.
"""

from __future__ import annotations

from fdd_lang import ir, kinds
from fdd_lang.keywords import EXTENDED_KEYWORDS

_DEFAULT_SETTINGS = ir.Settings()


class UnparseError(ValueError):
    """The scene holds something the language cannot write (see the module's limits)."""


def num(x: float) -> str:
    if x != x or x in (float("inf"), float("-inf")):
        raise UnparseError(f"{x} cannot be written as a number")
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def vec(v: ir.Vec3) -> str:
    return f"({num(v[0])}, {num(v[1])}, {num(v[2])})"


def _value(p: kinds.Param, v: object) -> str:
    """A parameter value as the extended language writes it."""
    if p.type == "number" or p.type == "integer":
        return num(v)  # type: ignore[arg-type]
    if p.type == "vector" or p.type == "color":
        return vec(v)  # type: ignore[arg-type]
    raise UnparseError(f"a {p.type} parameter has no word form")


def _name(n: str) -> str:
    if not n.isidentifier() or n in EXTENDED_KEYWORDS or n in ("NEW", "pi", "deg", "e"):
        raise UnparseError(f"'{n}' cannot be written as a name")
    return n


def _string(s: str) -> str:
    if '"' in s or "\n" in s or "\r" in s:
        raise UnparseError(f"{s!r} cannot be written as a string")
    return f'"{s}"'


def scene_to_text(scene: ir.Scene) -> str:
    out: list[str] = []
    s = scene.settings
    settings: list[str] = []
    if scene.title is not None:
        settings.append(f"title {_string(scene.title)}")
    for key in ("duration", "fps", "frames"):
        v = getattr(s, key)
        if v is not None:
            settings.append(f"{key} {num(v)}")
    if s.cyclic:
        settings.append("cyclic true")
    if (s.width, s.height) != (_DEFAULT_SETTINGS.width, _DEFAULT_SETTINGS.height):
        settings.append(f"size {num(s.width)} {num(s.height)}")
    if s.shading != _DEFAULT_SETTINGS.shading:
        settings.append(f"shading {s.shading}")
    if s.spp != _DEFAULT_SETTINGS.spp:
        settings.append(f"spp {num(s.spp)}")
    if s.ambient is not None:
        settings.append(f"ambient {vec(s.ambient)}")
    for tr in s.param_tracks:
        settings.extend(_param_track(tr))
    if settings:
        out.append("scene {")
        out.extend("  " + x for x in settings)
        out.append("}")
    for o in scene.objects:
        out.extend(_object(o))
    for c in scene.cuts:
        out.append(f"cut {num(c.time)} {_name(c.camera.name)}")
    return "\n".join(out) + "\n" if out else ""


def _object(o: ir.Object) -> list[str]:
    if o.auto_named:
        line = _classic(o)
        if line is None:
            raise UnparseError(f"auto-named object {o.name} cannot be written as a classic NEW statement")
        return [line]
    g = o.geometry
    kind = kinds.by_name(g.kind)
    points: list[str] = []
    tail = ""
    if kind.curve:
        head = f"{kind.keyword} {_name(o.name)} {kind.shape}"
        names = {p.name for p in kind.params}
        if "degree" in names:
            head += f" degree {num(g.degree)}"
        if "tangents" in names:
            points = [f"{vec(p)} tangent {vec(t)}" for p, t in zip(g.points, g.tangents, strict=True)]
        else:
            points = [vec(p) for p in g.points]
        if "times" in names:
            tail = " times (" + ", ".join(num(t) for t in g.times) + ")"
    else:
        parts = [kind.keyword, _name(o.name)]
        for word, params in kind.words().items():
            parts.append(word)
            parts.extend(_value(p, getattr(g, p.name)) for p in params)
        head = " ".join(parts)
    if o.parent is not None:
        head += f" in {_name(o.parent.name)}"
    body: list[str] = ["  " + p for p in points]
    if o.track:
        body.append("  track {")
        body.extend("    " + _at_state(st) for st in o.track)
        body.append("  }")
    if o.surface:
        body.append("  surface {")
        body.extend("    " + _surf_state(st) for st in o.surface)
        body.append("  }")
    for tr in o.param_tracks:
        body.extend("  " + x for x in _param_track(tr))
    if not body and not points and not o.is_path:
        return [head]
    return [head + " {", *body, "}" + tail]


def _when(ta: float, tb: float) -> str:
    return f"at {num(ta)}" + (f" .. {num(tb)}" if tb != ta else "") + ":"


def _at_state(st: ir.ATState) -> str:
    items: list[str] = []
    p = st.position
    if isinstance(p, ir.PointPosition):
        items.append(f"p {vec(p.point)}")
    elif isinstance(p, ir.RefPosition):
        items.append(f"p {_name(p.target.name)}")
    if st.look_at is not None:
        items.append(f"l {_name(st.look_at.target.name)} {st.look_at.manner}")
    for d in st.displacements:
        if d.generator:
            raise UnparseError(f"a classic displacement ({d.generator}) in a named object")
        a = d.params
        args = f"{vec(a[:3])}" + (f", {num(a[3])}" if len(a) == 4 else "")  # type: ignore[arg-type]
        items.append(f"d {d.kind}({args})")
    return " ".join([_when(st.ta, st.tb), *items, *_motion(st)])


def _motion(st: ir.ATState | ir.ParamState) -> list[str]:
    """The items an AT or parameter state has beside its value: interpolation and velocities
    where they are not the defaults."""
    items = [st.interpolation] if st.interpolation != "C1" else []
    if st.va != 1.0:
        items.append(f"va {num(st.va)}")
    if st.vb != 1.0:
        items.append(f"vb {num(st.vb)}")
    return items


def _param_track(tr: ir.ParamTrack) -> list[str]:
    """`radius {` / `  at 0: 1 C0 va 2` / `}`: a parameter track, named by its parameter."""
    out = [f"{tr.param} {{"]
    for st in tr.states:
        v = vec(st.value) if isinstance(st.value, tuple) else num(st.value)
        items = [_when(st.ta, st.tb), v, *_motion(st)]
        out.append("  " + " ".join(items))
    return [*out, "}"]


def _surf_state(st: ir.SurfaceState) -> str:
    d = ir.SurfaceState(0.0, 0.0)
    items: list[str] = []
    if st.kind == "texture":
        items.append(f"texture {_name(st.texture or '')}")
    elif st.kind == "picture":
        items.append(f"picture {_string(st.picture or '')}")
    else:
        items.append("color")
    for key in ("diffuse", "specular", "emission"):
        if getattr(st, key) != getattr(d, key):
            items.append(f"{key} {vec(getattr(st, key))}")
    for key in ("exponent", "scale"):
        if getattr(st, key) != getattr(d, key):
            items.append(f"{key} {num(getattr(st, key))}")
    if st.kind == "color" and (st.texture is not None or st.picture is not None):
        raise UnparseError("a color surface state with a texture or picture")
    if st.interpolation != "C0":
        items.append(st.interpolation)
    return " ".join([_when(st.ta, st.tb), *items])


def _classic(o: ir.Object) -> str | None:
    """A classic NEW line for an auto-named object, or None when the classic syntax cannot say it."""
    g = o.geometry
    gen = o.generator
    if gen is None or o.parent is not None or o.surface or o.param_tracks:
        return None
    kind = kinds.by_name(g.kind)
    if kind.generator != gen:
        return None
    form = kind.classic
    given: set[str] = set()
    params: list[str] = []
    if isinstance(form, kinds.Positional):
        given = set(form.names)
        params = [num(getattr(g, n)) for n in form.names]
    elif isinstance(form, kinds.CountedPoints):
        pts = getattr(g, form.param)
        given = {form.param}
        params = [str(len(pts))] + ["( " + " ".join(num(c) for c in p) + " )" for p in pts]
    # the classic form says nothing of the other parameters: they must be their defaults
    if kind.build({n: getattr(g, n) for n in given}) != g:
        return None
    states: list[str] = []
    for st in o.track:
        items = [num(st.ta), num(st.tb), st.interpolation]
        p = st.position
        if isinstance(p, ir.PointPosition):
            items.append("p " + " ".join(num(c) for c in p.point))
        elif isinstance(p, ir.RefPosition):
            items.append(f"p {p.target.name}")
        if st.look_at is not None:
            items.append(f"l {st.look_at.target.name} {st.look_at.manner}")
        for d in st.displacements:
            if not d.generator:
                return None
            items.append(f'd "{d.generator}" ' + " ".join(num(x) for x in d.params))
        if st.va != 1.0:
            items.append(f"va {num(st.va)}")
        if st.vb != 1.0:
            items.append(f"vb {num(st.vb)}")
        states.append("( " + " ".join(items) + " )")
    head = " ".join([f'NEW "{gen}"', *params, "t"])
    if not states:
        return head
    return f"{head}{states[0]}" + "".join(" " + s for s in states[1:])
