"""Every IR geometry class has its place in every engine table that needs one: a drawable kind a shape
module (fdd_engine.shapes) with everything in it, a kernel branch, a wireframe outline and a Mitsuba
export; the others their own handling. An unknown kind raises everywhere, never becomes a default.
Each failure names the missing piece."""

from __future__ import annotations

import sys
import typing
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from fdd_engine.export.mitsuba import frame_to_dict
from fdd_engine.render import handmade as hm
from fdd_engine.render import kernel_sources
from fdd_engine.render.camera import View
from fdd_engine.render.errors import RenderError
from fdd_engine.render.kernel import ext
from fdd_engine.render.lights import point_lights
from fdd_engine.render.packed import flatten
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.render.textures import PictureCache
from fdd_engine.render.wireframe import object_segments
from fdd_engine.shapes import MODULES, NOT_DRAWN, SHAPES, UnknownKind, primitives, shape_of
from fdd_engine.shapes.layout import PI_KIND
from fdd_lang import ir

ANALYTIC = ("params", "bounds")
IN_WORLD = ("build",)
COMMON = ("IR", "KINDS", "KERNEL_ID", "KERNEL_SOURCE", "CONVEX", "EXAMPLES", "outline", "mitsuba_nodes")
#: The translation unit of the C kernel, which includes every shape's C file and dispatches to it.
KERNEL_C = Path(kernel_sources.PACKAGE) / "render" / "kernel.c"


def missing_c_pieces(module: ModuleType) -> list[str]:
    """What of the kind's C math (its KERNEL_SOURCE) the kernel lacks: the file, its ray test and
    surface functions, its include in kernel.c and the dispatch's calls of both, its kind code."""
    name = module.__name__
    stem = name.rsplit(".", 1)[1]
    src = Path(module.KERNEL_SOURCE)
    if not src.is_file():
        return [f"{name}'s C math {src.name} does not exist"]
    if src.parent != Path(kernel_sources.PACKAGE) / "shapes" or src.stem != stem:
        return [f"{name}.KERNEL_SOURCE is not shapes/{stem}.c beside it"]
    text, unit = src.read_text(), KERNEL_C.read_text()
    test = f"{stem}_intersect" if hasattr(module, "params") else f"{stem}_hit"  # a tube is hit in the world
    out = [f"{src.name} lacks {fn}" for fn in (test, f"{stem}_surface") if f"{fn}(" not in text]
    if f'#include "../shapes/{src.name}"' not in unit:
        out.append(f"render/kernel.c does not include shapes/{src.name}")
    out += [f"render/kernel.c's dispatch does not call {fn}" for fn in (test, f"{stem}_surface")
            if unit.count(f"{fn}(") < 1]
    if ext.KIND_CODES.get(stem) != module.KERNEL_ID:
        out.append(f"{name}.KERNEL_ID is not the kernel's kind code for '{stem}'")
    return out


def geometry_classes() -> dict[str, type]:
    """kind -> class of every IR geometry: a dataclass of fdd_lang.ir whose `kind` is one literal."""
    out = {}
    for obj in vars(ir).values():
        fields = getattr(obj, "__dataclass_fields__", {}) if isinstance(obj, type) else {}
        if "kind" in fields:
            args = typing.get_args(typing.get_type_hints(obj).get("kind"))
            if len(args) == 1:
                out[args[0]] = obj
    return out


KINDS = geometry_classes()


def test_the_ir_geometry_union_and_the_scan_agree() -> None:
    assert set(KINDS.values()) == set(typing.get_args(ir.Geometry)), "ir.Geometry and the IR classes differ"


def missing_engine_pieces(kind: str) -> list[str]:
    """What of the engine side does not know IR geometry `kind` (empty: everything does), each
    message naming the missing piece."""
    drawn, other = kind in SHAPES, kind in NOT_DRAWN
    if not (drawn or other):
        return [f"IR geometry {KINDS[kind].__name__} (kind '{kind}') has no shape module in "
                f"fdd_engine.shapes (MODULES) and is not listed in fdd_engine.shapes.NOT_DRAWN"]
    if drawn and other:
        return [f"kind '{kind}' is both in SHAPES and NOT_DRAWN"]
    if other:
        return []
    module = SHAPES[kind]
    name = module.__name__
    out = [f"{name} lacks {a}" for a in COMMON if not hasattr(module, a)]
    analytic = any(hasattr(module, a) for a in ANALYTIC if a != "surface")
    kernel = ANALYTIC if analytic else IN_WORLD
    out += [f"{name} lacks {a} (the packing's functions)" for a in kernel if not hasattr(module, a)]
    if out:
        return out
    out += missing_c_pieces(module)
    classes = module.IR if isinstance(module.IR, tuple) else (module.IR,)
    if KINDS[kind] not in classes:
        out.append(f"{name}.IR does not include {KINDS[kind].__name__}")
    if not any(g.kind == kind for g in module.EXAMPLES):
        out.append(f"{name}.EXAMPLES has no '{kind}' geometry")
    if Path(module.KERNEL_SOURCE) not in kernel_sources.sources():
        out.append(f"{Path(module.KERNEL_SOURCE).name} is not among the kernel's sources (stale-build check)")
    return out


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_ir_geometry_is_drawn_by_a_shape_module_or_handled_elsewhere(kind: str) -> None:
    assert missing_engine_pieces(kind) == []


@pytest.mark.parametrize(("piece", "named"), [
    ("SHAPES", "has no shape module"),
    *((a, f"torus lacks {a}") for a in (*COMMON, *ANALYTIC)),
])
def test_taking_a_piece_of_the_torus_away_is_named(piece: str, named: str,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """The torus (a real kind added through one module) shows what each piece is for: without any
    one of them the completeness check fails, naming it."""
    from fdd_engine.shapes import torus

    assert missing_engine_pieces("torus") == []
    if piece == "SHAPES":
        monkeypatch.delitem(SHAPES, "torus")
    else:
        monkeypatch.delattr(torus, piece)
    found = missing_engine_pieces("torus")
    assert any(named in m for m in found), found


@pytest.mark.parametrize(("c_text", "named"), [
    ("", "torus.c lacks torus_intersect"),
    ("static inline double torus_intersect(void) { return 0; }", "torus.c lacks torus_surface"),
])
def test_taking_the_torus_c_math_away_is_named(c_text: str, named: str, tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    from fdd_engine.shapes import torus

    fake = tmp_path / "fdd_engine" / "shapes" / "torus.c"
    fake.parent.mkdir(parents=True)
    fake.write_text(c_text)
    monkeypatch.setattr(kernel_sources, "PACKAGE", tmp_path / "fdd_engine")
    (tmp_path / "fdd_engine" / "render").mkdir()
    (tmp_path / "fdd_engine" / "render" / "kernel.c").write_text(KERNEL_C.read_text())
    monkeypatch.setattr(torus, "KERNEL_SOURCE", fake)
    monkeypatch.setattr(sys.modules[__name__], "KERNEL_C", tmp_path / "fdd_engine" / "render" / "kernel.c")
    assert any(named in m for m in missing_c_pieces(torus)), missing_c_pieces(torus)


def test_kernel_ids_are_distinct() -> None:
    ids = [m.KERNEL_ID for m in MODULES]
    assert len(set(ids)) == len(ids)


@dataclass
class Scene:
    frame: object
    packed: object


def _one(g: ir.Geometry) -> Scene:
    frame = hm.frame([hm.state("o", g), hm.state("l", ir.Light(), position=(0, 0, 5))],
                     hm.camera_state((-6, -1, 2), (0, 0, 0.3)))
    prims = primitives(frame.objects)
    assert len(prims) == 1, f"{g.kind}: primitives() made {len(prims)} primitives"
    view = View.from_state(frame.camera, 8, 6)
    return Scene(frame, flatten(frame, view, prims, PictureCache(), "none", (0, 0, 0)))


@pytest.mark.parametrize("g", [g for m in MODULES for g in m.EXAMPLES], ids=lambda g: g.kind)
def test_every_drawable_reaches_every_consumer(g: ir.Geometry) -> None:
    sc = _one(g)
    p = sc.packed
    # the kernel dispatch: rays toward the outline's points hit it, alike in both variants
    a, _ = object_segments(sc.frame.objects[0], sc.frame)
    assert len(a) > 0, f"{g.kind}: empty wireframe outline"
    o = np.repeat(np.array([[-6.0, -1.0, 2.0]]), len(a), axis=0)
    d = np.ascontiguousarray((a - o) / np.linalg.norm(a - o, axis=1, keepdims=True))
    hits = []
    for reference in (False, True):
        t, k, aux = np.empty(len(a)), np.empty(len(a), np.int64), np.empty(len(a), np.int64)
        ext.closest_hits(p.prim_i, p.prim_f, p.seg, p.chunk, o, d, reference, t, k, aux)
        seen = k >= 0
        out = np.empty((int(seen.sum()), 8))
        at_hit = np.ascontiguousarray(o[seen] + t[seen, None] * d[seen])
        ext.surfaces(p.prim_i, p.prim_f, p.seg, k[seen], aux[seen], at_hit, out)
        assert np.allclose(np.linalg.norm(out[:, :3], axis=1), 1.0), f"{g.kind}: normals not unit"
        hits.append(k)
    assert np.array_equal(hits[0], hits[1]), f"{g.kind}: the variants disagree on which rays hit"
    assert hits[0].max() == 0, f"{g.kind}: no ray toward its outline hit it"
    # the whole render, and the Mitsuba export
    assert render_phong(sc.frame, 160, 120, PhongOptions(spp=4)).max() > 0.0, f"{g.kind}: nothing rendered"
    tree = frame_to_dict(sc.frame, size=(16, 12), spp=1)
    assert any(isinstance(v, dict) and "bsdf" in v for v in tree.values()), f"{g.kind}: no Mitsuba shape"


def test_an_unknown_kernel_id_raises_in_the_kernel() -> None:
    p = _one(ir.Sphere(1.0)).packed
    p.prim_i[:, PI_KIND] = 1 + max(m.KERNEL_ID for m in MODULES)
    t, k, aux = np.empty(1), np.empty(1, np.int64), np.empty(1, np.int64)
    with pytest.raises(ValueError, match="unknown primitive kernel id"):
        ext.closest_hits(p.prim_i, p.prim_f, p.seg, p.chunk, np.array([[-6.0, 0, 0]]),
                         np.array([[1.0, 0, 0]]), True, t, k, aux)


@pytest.mark.parametrize("code", [-1, 1 + max(m.KERNEL_ID for m in MODULES)])
def test_a_render_with_an_unknown_kind_code_is_a_render_error(code: int,
                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """The kernel's dispatch has no default: a code it does not know comes back to Python."""
    from fdd_engine.shapes import sphere

    frame = _one(ir.Sphere(1.0)).frame
    monkeypatch.setattr(sphere, "KERNEL_ID", code)
    for variant in ("fast", "reference"):
        with pytest.raises(RenderError, match="unknown primitive kernel id"):
            render_phong(frame, 16, 12, PhongOptions(variant=variant))


def test_the_kinds_not_drawn_have_their_own_handling() -> None:
    light = hm.state("l", ir.Light((1, 0.5, 0.2), 2.0), position=(1, 2, 3))
    key = hm.state("k", ir.Key())
    cam = hm.camera_state((-6, -1, 2), (0, 0, 0.3))
    frame = hm.frame([light, key], cam)
    assert primitives(frame.objects) == []
    assert [lt.name for lt in point_lights(frame)] == ["l"]
    assert len(object_segments(key, frame)[0]) > 0
    View.from_state(cam, 8, 6)
    for kind in NOT_DRAWN:
        with pytest.raises(UnknownKind, match=f"'{kind}' is not drawn"):
            shape_of(kind)


@dataclass(frozen=True)
class Blob:
    """A geometry the engine does not know."""

    kind: str = "blob"


def test_an_unknown_kind_raises_everywhere_and_never_becomes_a_default() -> None:
    s = hm.state("t", Blob())  # type: ignore[arg-type]
    frame = hm.frame([s], hm.camera_state((-6, -1, 2), (0, 0, 0.3)))
    with pytest.raises(UnknownKind, match="'blob' has no shape module"):
        primitives(frame.objects)
    with pytest.raises(UnknownKind, match="'blob'"):
        object_segments(s, frame)
    with pytest.raises(UnknownKind, match="'blob'"):
        frame_to_dict(frame, size=(16, 12), spp=1)
