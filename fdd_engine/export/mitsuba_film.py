"""A film as Mitsuba 3 scenes: one XML per frame, every frame sharing one resource folder.

Frame files are named as the film renderer names its images (fdd_engine/film/output.py): OUT is a
printf pattern with one integer field (`out/%04d.xml`, frame i -> `out/0007.xml`) or a folder (then
`OUT/frame_%04d.xml`); i is the 0-based sample index. The pattern's rules (one field, in the file
name, `%%` for a percent sign) are checked by the film's own `resolve_pattern`, so the two commands
cannot drift apart. Resource names carry a hash of their content (mitsuba_resources), so a texture,
curve or mesh that several frames share is one file, written once. docs/mitsuba.md, "Films".
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fdd_engine.export.mitsuba import (
    DEFAULT_INTEGRATOR,
    DEFAULT_RFILTER,
    ExportError,
    remove_stale_resources,
    write_frame_xml,
)
from fdd_engine.film.output import OutputError, remove_stale_temps, resolve_pattern
from fdd_engine.frame import FrameState

__all__ = ["FOLDER_PATTERN", "FilmExport", "OutputError", "film_paths", "resources_folder", "write_film",
           "xml_pattern"]

#: Frame file pattern inside a folder given as OUT (the film renderer's, with .xml).
FOLDER_PATTERN = "frame_%04d.xml"

_FIELD = re.compile(r"%0?\d*d")


def xml_pattern(out: str | os.PathLike[str]) -> str:
    """The printf pattern for OUT: the film's naming rules (fdd_engine.film.output) for .xml frames."""
    return resolve_pattern(out, exts=(".xml",), folder_pattern=FOLDER_PATTERN)


def film_paths(pattern: str, n: int) -> list[Path]:
    """The n frame files of a pattern from `xml_pattern` (frame i from the pattern filled with i)."""
    if n < 1:
        raise OutputError(f"a film needs at least one frame, got {n}")
    return [Path(pattern % i) for i in range(n)]


def resources_folder(pattern: str) -> Path:
    """The one folder of a film's resource files, beside its frames: the pattern's file name without
    the number field and extension, plus `_files` (`out/shot_%04d.xml` -> `out/shot_files/`,
    `out/%04d.xml` -> `out/files/`)."""
    p = Path(pattern)
    stem = _FIELD.sub("", p.name[: len(p.name) - len(p.suffix)]).replace("%%", "%").strip("_-. ")
    return p.parent / (f"{stem}_files" if stem else "files")


@dataclass
class FilmExport:
    """What `write_film` wrote: the frame XMLs in order, the shared resource folder and its files."""

    paths: list[Path]
    resources_dir: Path
    resources: list[Path] = field(default_factory=list)
    """The distinct resource files the frames name (each written at most once)."""
    notes: list[str] = field(default_factory=list)
    """What was approximated, each note once for the whole film."""


def write_film(frames: Sequence[FrameState], out: str | os.PathLike[str], *,
               size: tuple[int, int] | None = None, spp: int | None = None,
               integrator: str | dict[str, Any] = DEFAULT_INTEGRATOR, rfilter: str = DEFAULT_RFILTER,
               ambient: bool = False, base_dir: str | os.PathLike[str] | None = None,
               lights: str = "physical") -> FilmExport:
    """Write frame i of `frames` as the XML of OUT's pattern filled with i, each with its own sensor
    (the FrameState's active camera, so the cut list chooses it), all naming one resource folder.

    Every XML is written atomically; after the last one, resource files of earlier exports that no
    frame names any more are removed. OutputError for a bad OUT or an uncreatable folder; an
    ExportError names the frame it happened in."""
    pattern = xml_pattern(out)
    paths = film_paths(pattern, len(frames))
    folder = paths[0].parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create the frame folder: {exc.strerror or exc}") from None
    remove_stale_temps(paths)  # strays of a killed earlier export of these frames
    res_dir = resources_folder(pattern).absolute()
    result = FilmExport(paths, res_dir)
    seen: dict[str, None] = {}
    for i, (frame, path) in enumerate(zip(frames, paths, strict=True)):
        try:
            export = write_frame_xml(frame, path, res_dir, size=size, spp=spp, integrator=integrator,
                                     rfilter=rfilter, ambient=ambient, base_dir=base_dir, lights=lights)
        except ExportError as exc:
            raise ExportError(f"{exc} (frame {i}, t = {frame.time:g})") from None
        for r in export.resources.written:
            seen.setdefault(r, None)
        for note in export.notes:
            if note not in result.notes:
                result.notes.append(note)
    result.resources = [Path(r) for r in seen]
    remove_stale_resources(res_dir, set(seen))
    return result
