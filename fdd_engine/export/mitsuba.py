"""Export of one evaluated frame to Mitsuba 3: the `load_dict` dict and the scene XML (docs/mitsuba.md).

`build_scene` makes one neutral tree (mitsuba_nodes) that both `frame_to_dict` and `write_xml`
print, together with the notes on whatever could only be approximated. Rendering helpers
(`choose_variant`, `render_dict`) live in mitsuba_runtime and are re-exported here.
"""

from __future__ import annotations

import contextlib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fdd_engine.atomic import write_text
from fdd_engine.export.mitsuba_lights import LIGHT_MODELS, light_scale
from fdd_engine.export.mitsuba_nodes import Node, Point, Rgb, rgb, to_load_dict, to_xml
from fdd_engine.export.mitsuba_resources import Resources, safe_name
from fdd_engine.export.mitsuba_runtime import capture_log, choose_variant, render_dict, render_file
from fdd_engine.export.mitsuba_sensor import sensor_node
from fdd_engine.export.mitsuba_shapes import ShapeBuilder
from fdd_engine.export.mitsuba_surface import ExportError, SurfaceContext
from fdd_engine.frame import FrameState

__all__ = ["DEFAULT_INTEGRATOR", "DEFAULT_RFILTER", "ExportError", "MitsubaExport", "build_scene",
           "capture_log", "choose_variant", "frame_to_dict", "remove_stale_resources", "render_dict",
           "render_file", "write_frame_xml", "write_xml"]

DEFAULT_INTEGRATOR = "direct"
DEFAULT_RFILTER = "box"
_RESERVED = frozenset({"type", "integrator", "sensor", "ambient"})


@dataclass
class MitsubaExport:
    """The neutral scene tree, the files it refers to and what was approximated."""

    scene: Node
    resources: Resources
    notes: list[str] = field(default_factory=list)
    size: tuple[int, int] = (0, 0)
    spp: int = 1


def _integrator(integrator: str | dict[str, Any]) -> Node:
    if isinstance(integrator, dict):
        if "type" not in integrator:
            raise ValueError("an integrator dict needs a 'type'")
        return dict(integrator)
    if not isinstance(integrator, str) or not integrator:
        raise ValueError(f"integrator must be a Mitsuba plugin name, got {integrator!r}")
    return {"type": integrator}


def build_scene(frame: FrameState, *, size: tuple[int, int] | None = None, spp: int | None = None,
                integrator: str | dict[str, Any] = DEFAULT_INTEGRATOR, resources_dir: str | None = None,
                rfilter: str = DEFAULT_RFILTER, ambient: bool = False,
                base_dir: str | os.PathLike[str] | None = None, lights: str = "physical") -> MitsubaExport:
    """The frame as a neutral Mitsuba scene tree (see the module docstring). `lights` is the point-light
    model (mitsuba_lights): "physical" (c·I W/sr, the cross-check's) or "matched" (as bright as in-engine)."""
    if lights not in LIGHT_MODELS:
        raise ValueError(f"unknown light model {lights!r} (one of {', '.join(LIGHT_MODELS)})")
    width, height = size if size is not None else (frame.settings.width, frame.settings.height)
    samples = int(spp if spp is not None else frame.settings.spp)
    resources = Resources(resources_dir)
    notes: list[str] = []
    ctx = SurfaceContext(resources, Path(base_dir) if base_dir is not None else None, notes, "scene")
    scene: Node = {"type": "scene", "integrator": _integrator(integrator),
                   "sensor": sensor_node(frame, int(width), int(height), samples, rfilter)}
    builder = ShapeBuilder(resources, ctx)
    used: set[str] = set(_RESERVED)
    for s in frame.objects:
        if not s.exists or s is frame.camera:
            continue
        for suffix, node in builder.object_nodes(s):
            ident = safe_name(s.obj.name) + suffix
            base, k = ident, 1
            while ident in used:
                k += 1
                ident = f"{base}_{k}"
            used.add(ident)
            if node.get("type") == "point" and lights != "physical":
                position = node["position"]
                assert isinstance(position, Point) and isinstance(node["intensity"], Rgb)
                k = light_scale(frame, np.asarray(position.value), lights)
                node = {**node, "intensity": rgb(np.asarray(node["intensity"].value) * k)}
            scene[ident] = node
    amb = np.clip(np.asarray(frame.ambient, dtype=np.float64), 0.0, None)
    if ambient and float(amb.max()) > 0.0:
        scene["ambient"] = {"type": "constant", "radiance": rgb(amb)}
    elif float(amb.max()) > 0.0:
        notes.append("ambient light is not exported (use ambient=True / --ambient for a constant emitter)")
    return MitsubaExport(scene, resources, notes, (int(width), int(height)), samples)


def frame_to_dict(frame: FrameState, *, size: tuple[int, int] | None = None, spp: int | None = None,
                  integrator: str | dict[str, Any] = DEFAULT_INTEGRATOR, resources_dir: str | None = None,
                  rfilter: str = DEFAULT_RFILTER, ambient: bool = False,
                  base_dir: str | os.PathLike[str] | None = None, lights: str = "physical") -> dict[str, Any]:
    """The frame as a dict for `mitsuba.load_dict` (any variant).

    Resource files (baked textures, curve points, meshes) go to `resources_dir`, or to a temporary
    folder removed when the process exits. Imports Mitsuba, setting scalar_rgb if no variant is set."""
    export = build_scene(frame, size=size, spp=spp, integrator=integrator, resources_dir=resources_dir,
                         rfilter=rfilter, ambient=ambient, base_dir=base_dir, lights=lights)
    return to_load_dict(export.scene)


def write_xml(frame: FrameState, path: str | os.PathLike[str], *, size: tuple[int, int] | None = None,
              spp: int | None = None, integrator: str | dict[str, Any] = DEFAULT_INTEGRATOR,
              rfilter: str = DEFAULT_RFILTER, ambient: bool = False,
              base_dir: str | os.PathLike[str] | None = None, lights: str = "physical") -> MitsubaExport:
    """Write the frame as Mitsuba 3 XML at `path`, resources in `<stem>_files/` beside it.

    The XML names its resources relative to its own folder, so the pair can be moved together.
    Every file is written to a temporary name and renamed, the XML last."""
    out = Path(path).absolute()
    res_dir = out.parent / f"{out.stem}_files"
    export = write_frame_xml(frame, out, res_dir, size=size, spp=spp, integrator=integrator, rfilter=rfilter,
                             ambient=ambient, base_dir=base_dir, lights=lights)
    remove_stale_resources(res_dir, set(export.resources.written))
    return export


def write_frame_xml(frame: FrameState, path: str | os.PathLike[str], resources_dir: str | os.PathLike[str], *,
                    size: tuple[int, int] | None = None, spp: int | None = None,
                    integrator: str | dict[str, Any] = DEFAULT_INTEGRATOR, rfilter: str = DEFAULT_RFILTER,
                    ambient: bool = False, base_dir: str | os.PathLike[str] | None = None,
                    lights: str = "physical") -> MitsubaExport:
    """`write_xml` with the resource folder given, and nothing removed from it.

    A film shares one folder among all its frames (content-hashed names: a file the frames have
    in common is written once), so only the caller knows when a file has become stale."""
    out = Path(path).absolute()
    export = build_scene(frame, size=size, spp=spp, integrator=integrator,
                         resources_dir=os.fspath(Path(resources_dir).absolute()),
                         rfilter=rfilter, ambient=ambient, base_dir=base_dir, lights=lights)
    text = to_xml(export.scene, os.fspath(out.parent))
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, text)
    return export


_RESOURCE_NAME = re.compile(r"^.+-[0-9a-f]{12}\.(pfm|txt|ply)$")


def remove_stale_resources(res_dir: str | os.PathLike[str], keep: set[str]) -> None:
    """Drop resource files of earlier exports from `res_dir` that are not in `keep` (absolute paths);
    only names of the form this exporter makes are touched."""
    res_dir = Path(res_dir)
    if not res_dir.is_dir():
        return
    for p in res_dir.iterdir():
        if _RESOURCE_NAME.match(p.name) and os.fspath(p) not in keep:
            with contextlib.suppress(OSError):
                p.unlink()
