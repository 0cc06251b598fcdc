"""The hover's Markdown and the pictures it wants, for whatever `locate` found under the cursor.

`hover_content` is cheap (text and tables only); each picture comes as a `Picture` whose `render`
draws it, so that the server can render it off the request path and cache it by (document
version, picture key). docs/lsp.md, "Hover", shows what each hover holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

import numpy as np

from fdd_engine.render.image import linear_to_srgb
from fdd_engine.render.textures import evaluate_texture
from fdd_engine.time import EvalError, evaluate_objects
from fdd_engine.time.rotations import log
from fdd_lang import ir
from fdd_lang.span import Pos, Span
from fdd_lsp import pathview, snapshot, timeline
from fdd_lsp import vocabulary as V
from fdd_lsp.locate import (
    CutHit,
    DisplacementHit,
    Hit,
    NumberHit,
    ObjectHit,
    ParamTrackHit,
    StackHit,
    StateHit,
    TextureHit,
    locate,
)

SWATCH = 96


@dataclass(frozen=True)
class PictureSizes:
    """(width, height) in pixels of the object pictures (the `fdd.hover.*` settings)."""

    timeline: tuple[int, int] = (timeline.WIDTH, timeline.HEIGHT)
    path: tuple[int, int] = (pathview.WIDTH, pathview.HEIGHT)


@dataclass(frozen=True)
class Picture:
    key: tuple  # what it shows, within one document version
    alt: str
    size: tuple[int, int]  # width, height
    render: Callable[[], np.ndarray]  # the display-space image (height, width, 3)


@dataclass(frozen=True)
class HoverContent:
    markdown: str
    pictures: tuple[Picture, ...]
    span: tuple[Pos, Pos] | None  # the text the hover is about
    caption: str = ""  # a line under the pictures


def _n(x: float) -> str:
    return f"{x:.4g}" if x == x else "—"


def _vec(v) -> str:
    return "(" + ", ".join(_n(float(c)) for c in v) + ")"


def _geometry(o: ir.Object) -> str:
    g = o.geometry
    parts = []
    for f in fields(g):
        if f.name == "kind":
            continue
        v = getattr(g, f.name)
        if isinstance(v, tuple) and v and isinstance(v[0], tuple):
            parts.append(f"{len(v)} {f.name}")
        elif isinstance(v, tuple):
            parts.append(f"{f.name} {_vec(v)}")
        else:
            parts.append(f"{f.name} {_n(float(v))}")
    return ", ".join(parts)


def _parents(scene: ir.Scene, o: ir.Object) -> str:
    chain = [f"`{o.name}`"]
    seen = {o.name}
    cur = o
    while cur.parent is not None:
        name = cur.parent.name
        if name in seen:
            chain.append(f"`{name}` (cycle)")
            break
        seen.add(name)
        chain.append(f"`{name}`")
        nxt = scene.object(name)
        if nxt is None:
            break
        cur = nxt
    return " → ".join([*chain, "world"])


def _position(st: ir.ATState) -> str:
    p = st.position
    if isinstance(p, ir.PointPosition):
        return _vec(p.point)
    if isinstance(p, ir.RefPosition):
        return f"`{p.target.name}`"
    return "—"


def _displacements(st: ir.ATState) -> str:
    return ", ".join(f"{d.kind}{_vec(d.params)}" for d in st.displacements) or "—"


def track_table(o: ir.Object, highlight: int | None = None) -> str:
    rows = ["| # | ta | tb | interp. | position | look at | displacements | va | vb |",
            "|---|---|---|---|---|---|---|---|---|"]
    for i, st in enumerate(o.track):
        look = f"`{st.look_at.target.name}` {st.look_at.manner}" if st.look_at else "—"
        mark = f"**{i + 1}**" if i == highlight else str(i + 1)
        rows.append(f"| {mark} | {_n(st.ta)} | {_n(st.tb)} | {st.interpolation} | {_position(st)} | {look} "
                    f"| {_displacements(st)} | {_n(st.va)} | {_n(st.vb)} |")
    return "\n".join(rows)


def _surface_what(st: ir.SurfaceState) -> str:
    if st.kind == "texture":
        return f"texture `{st.texture}` scale {_n(st.scale)}"
    if st.kind == "picture":
        return f"picture `{st.picture}`"
    return f"diffuse {_vec(st.diffuse)}"


def surface_table(o: ir.Object, highlight: int | None = None) -> str:
    rows = ["| # | ta | tb | interp. | surface |", "|---|---|---|---|---|"]
    for i, st in enumerate(o.surface):
        mark = f"**{i + 1}**" if i == highlight else str(i + 1)
        rows.append(f"| {mark} | {_n(st.ta)} | {_n(st.tb)} | {st.interpolation} | {_surface_what(st)} |")
    return "\n".join(rows)


def _value(v: float | tuple) -> str:
    return _vec(v) if isinstance(v, tuple) else _n(float(v))


def param_table(tr: ir.ParamTrack, highlight: int | None = None) -> str:
    """A parameter track (`radius { at 0: 1  at 2 .. 3: 2 C0 }`) as a Markdown table."""
    rows = [f"| # | ta | tb | interp. | {tr.param} | va | vb |", "|---|---|---|---|---|---|---|"]
    for i, st in enumerate(tr.states):
        mark = f"**{i + 1}**" if i == highlight else str(i + 1)
        rows.append(f"| {mark} | {_n(st.ta)} | {_n(st.tb)} | {st.interpolation} | {_value(st.value)} "
                    f"| {_n(st.va)} | {_n(st.vb)} |")
    return "\n".join(rows)


def _param_heading(tr: ir.ParamTrack) -> str:
    n = len(tr.states)
    return f"**`{tr.param}`** track · {n} state{'s' if n != 1 else ''}"


# --------------------------------------------------------------------------- pictures


def object_pictures(scene: ir.Scene, name: str, duration: float, highlight: tuple[str, int] | None = None,
                    sizes: PictureSizes = PictureSizes()) -> tuple[Picture, ...]:
    """The timeline strip and the path view of object `name` (`highlight`: ('at' | 'surface' |
    'param:K', i)); the strip is taller by a row per parameter track (timeline.height_for)."""
    obj = scene.object(name)
    assert obj is not None
    hl_at = highlight[1] if highlight is not None and highlight[0] == "at" else None
    (tw, th), (pw, ph) = sizes.timeline, sizes.path
    return (
        Picture(("timeline", name, highlight, tw, th), f"timeline of {name}",
                (tw, timeline.height_for(th, len(obj.param_tracks))),
                lambda: timeline.strip(obj, scene.cuts, duration, highlight, width=tw, height=th)),
        Picture(("path", name, hl_at, pw, ph), f"path of {name}", (pw, ph),
                lambda: pathview.path_view(scene, name, duration, hl_at, width=pw, height=ph).image),
    )


def scene_picture(scene: ir.Scene, t: float, highlight: str | None, camera: str | None = None) -> Picture:
    size = (snapshot.WIDTH, snapshot.HEIGHT)
    return Picture(("scene", t, highlight, camera), f"scene at t = {_n(t)}", size,
                   lambda: snapshot.scene_at(scene, t, highlight, camera)[0])


def texture_swatch(name: str, scale: float, size: int = SWATCH) -> np.ndarray:
    """The texture over one repeat of (u, v) (2D textures) or over a 1 m square of the object's
    z = 0 plane (3D textures), in display space."""
    k = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(k, 1.0 - k)
    uv = np.stack([u.ravel(), v.ravel()], -1)
    local = np.stack([u.ravel() - 0.5, v.ravel() - 0.5, np.zeros(u.size)], -1)
    rgb = evaluate_texture(name, uv, local, scale)
    return linear_to_srgb(np.clip(rgb, 0.0, 1.0)).reshape(size, size, 3).astype(np.float32)


def texture_picture(name: str, scale: float) -> Picture:
    return Picture(("texture", name, scale), f"texture {name}", (SWATCH, SWATCH),
                   lambda: texture_swatch(name, scale))


# --------------------------------------------------------------------------- the hovers


def _md(parts: list[str]) -> str:
    """Paragraphs (a table is one part)."""
    return "\n\n".join(x for x in parts if x)


def _span(s: Span) -> tuple[Pos, Pos]:
    return s.start, s.end


def _object(scene: ir.Scene, hit: ObjectHit, duration: float, sizes: PictureSizes) -> HoverContent:
    o = hit.obj
    head = f"**`{o.name}`** · {o.kind}"
    geo = _geometry(o)
    if geo:
        head += f" ({geo})"
    lines = [head]
    entry = V.generator(o.generator) if o.generator else None
    kind = V.kind(o.kind)
    if entry is not None:
        lines.append(f"classic `{o.generator}`{', auto-named' if o.auto_named else ''}: {entry.doc}")
    elif kind is not None:
        lines.append(kind.doc[0].upper() + kind.doc[1:])
    lines.append(f"CS: {_parents(scene, o)}")
    lines.append("")
    lines.append(track_table(o) if o.track else "_no AT states: rests at its parent's origin_")
    if o.surface:
        lines += ["", surface_table(o)]
    for tr in o.param_tracks:
        lines += ["", _param_heading(tr), "", param_table(tr)]
    span = hit.word.span if hit.word is not None else None
    params = ", parameter tracks (violet, in this order)" if o.param_tracks else ""
    caption = ("timeline 0–" + _n(duration) + f" s: AT states (top), surface states{params}, cuts (red) · "
               "path: keys numbered, parent's axes x/y/z red/green/blue")
    return HoverContent(_md(lines), object_pictures(scene, o.name, duration, sizes=sizes), span, caption)


def _world_rows(scene: ir.Scene, o: ir.Object, times: list[float]) -> str:
    try:
        arr = evaluate_objects(scene, [o.name], np.array(times))
    except EvalError as exc:
        return f"_cannot evaluate: {exc}_"
    rows = ["| t | world position | orientation |", "|---|---|---|"]
    rv = log(arr.world[:, 0, :3, :3])
    for k, t in enumerate(times):
        if not arr.exists[k, 0]:
            rows.append(f"| {_n(t)} | _does not exist_ | |")
            continue
        ang = float(np.linalg.norm(rv[k]))
        orient = "identity" if ang < 1e-9 else f"{np.degrees(ang):.4g}° about {_vec(rv[k] / ang)}"
        rows.append(f"| {_n(t)} | {_vec(arr.world[k, 0, :3, 3])} | {orient} |")
    return "\n".join(rows)


def _state(scene: ir.Scene, hit: StateHit, duration: float, sizes: PictureSizes) -> HoverContent:
    o, st = hit.obj, hit.state
    span = _span(st.span)
    times = [st.ta] if st.tb == st.ta else [st.ta, st.tb]
    if isinstance(st, ir.ParamState):
        tr = o.param_tracks[int(hit.track[6:])]
        what = f"state {hit.index + 1} of the `{tr.param}` track of `{o.name}`"
    else:
        what = f"{'state' if hit.track == 'at' else 'surface state'} {hit.index + 1} of `{o.name}`"
    head = f"**{what}** · [{_n(st.ta)}, {_n(st.tb)}] · {st.interpolation}"
    lines = [head]
    if isinstance(st, ir.ATState):
        lines.append(f"position {_position(st)} · displacements {_displacements(st)} · "
                     f"va {_n(st.va)} · vb {_n(st.vb)}")
    elif isinstance(st, ir.ParamState):
        lines.append(f"{tr.param} {_value(st.value)} · va {_n(st.va)} · vb {_n(st.vb)}")
    else:
        lines.append(_surface_what(st))
    lines += ["", _world_rows(scene, o, times)]
    pics = [scene_picture(scene, t, o.name) for t in times]
    pics.append(object_pictures(scene, o.name, duration, (hit.track, hit.index), sizes)[0])
    caption = f"`{o.name}` highlighted, from the active camera · timeline: this state highlighted"
    return HoverContent(_md(lines), tuple(pics), span, caption)


def _param_track(scene: ir.Scene, hit: ParamTrackHit, duration: float, sizes: PictureSizes) -> HoverContent:
    """A parameter track's name: the track as a table; an object's also its timeline strip (the
    track's row among the others)."""
    tr, o = hit.track, hit.obj
    owner = f"of `{o.name}`" if o is not None else "of the scene"
    lines = [f"{_param_heading(tr)} {owner}",
             "The parameter holds each state's value inside it and is interpolated between states.",
             "", param_table(tr, hit.state)]
    pics: tuple[Picture, ...] = ()
    caption = ""
    if o is not None:
        pics = (object_pictures(scene, o.name, duration, None, sizes)[0],)
        caption = f"timeline 0–{_n(duration)} s: the `{tr.param}` track is violet row {hit.index + 1}"
    span = tr.states[hit.state].span if hit.state is not None else tr.name_span
    return HoverContent(_md(lines), pics, _span(span), caption)


def _cut(scene: ir.Scene, hit: CutHit) -> HoverContent:
    c = hit.cut
    lines = [f"**cut** at t = {_n(c.time)} → camera `{c.camera.name}`",
             "From this time on the film is seen through this camera (the cut list)."]
    pics: tuple[Picture, ...] = ()
    cam = scene.object(c.camera.name)
    if cam is not None and cam.kind == "camera":
        pics = (scene_picture(scene, c.time, None, c.camera.name),)
    caption = f"the view of `{c.camera.name}` at {_n(c.time)} s"
    return HoverContent(_md(lines), pics, _span(c.span), caption)


def _displacement(hit: DisplacementHit) -> HoverContent:
    e = hit.entry
    lines = [f"**{e.name}** · {e.what}", e.doc[0].upper() + e.doc[1:], "",
             "Parameters: " + ", ".join(f"`{p}`" for p in e.names)]
    d = hit.displacement
    if d is not None:
        names = V.displacement_params(d.generator or d.kind) or ()
        lines.append("Here: " + ", ".join(f"{n} = {_n(v)}" for n, v in zip(names, d.params, strict=False)))
    return HoverContent(_md(lines), (), hit.word.span)


def _stack(hit: StackHit) -> HoverContent:
    terms = ", ".join(f"{d.kind}{_vec(d.params)}" for d in hit.displacements)
    lines = [f"**{hit.name}** · named displacement", f"Inlined here: {terms}",
             "The last-written displacement acts first on a point."]
    return HoverContent(_md(lines), (), hit.word.span)


def _texture(hit: TextureHit) -> HoverContent:
    e = hit.entry
    lines = [f"**{e.name}** · {e.what}", e.doc, "", f"Parameter: `scale` (here {_n(hit.scale)})"]
    return HoverContent(_md(lines), (texture_picture(e.name, hit.scale),), hit.word.span)


def _number(hit: NumberHit) -> HoverContent:
    return HoverContent(f"**{hit.role}** — {hit.where}", (), hit.word.span)


def hover_content(scene: ir.Scene, file: str, lines: list[str], pos: Pos, duration: float,
                  sizes: PictureSizes = PictureSizes()) -> HoverContent | None:
    """What a hover at `pos` shows; `sizes` are the object pictures' sizes (the server's settings)."""
    hit: Hit | None = locate(scene, file, lines, pos)
    if hit is None:
        return None
    if isinstance(hit, ObjectHit):
        return _object(scene, hit, duration, sizes)
    if isinstance(hit, StateHit):
        return _state(scene, hit, duration, sizes)
    if isinstance(hit, ParamTrackHit):
        return _param_track(scene, hit, duration, sizes)
    if isinstance(hit, CutHit):
        return _cut(scene, hit)
    if isinstance(hit, DisplacementHit):
        return _displacement(hit)
    if isinstance(hit, StackHit):
        return _stack(hit)
    if isinstance(hit, TextureHit):
        return _texture(hit)
    if isinstance(hit, NumberHit):
        return _number(hit)
    raise TypeError(f"unknown hover target {hit!r}")
