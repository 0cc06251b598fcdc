"""Films: frame sampling to files (serial, process pool, Dask), previews, and the .fddfilm store.

    paths = render_film(scene, frame_times(0, 10, 250, cyclic=False), "out/%04d.png", render_one)
    pack(["out/%04d.png"], "film.fddfilm", method="auto"); unpack("film.fddfilm", "frames/")

docs/film.md describes the file naming, the atomic-write and resume rules and the film format.
"""

from typing import TYPE_CHECKING, Any

from fdd_engine.film.jobs import render_scene_frame, scene_renderer
from fdd_engine.film.output import OutputError, frame_is_complete, frame_paths, resolve_pattern
from fdd_engine.film.progress import Progress

if TYPE_CHECKING:
    from fdd_engine.film.packing import collect_frames, pack, unpack
    from fdd_engine.film.preview import PreviewError, contact_sheet, nxny, write_contact_sheet, write_gif
    from fdd_engine.film.render_film import FilmError, render_film
    from fdd_engine.film.store import METHODS, FilmFormatError, FilmInfo, iter_frames, read_info, write_film

# Imported on first use: a render worker needs only render_film and jobs, and one image (`fddc render`
# without --frames) not even render_film and its process pools. (The `fddc render` film
# options live in fdd_engine.cli.film_arguments: the CLI sits above this package.)
# No submodule is named like one of the names it exports: importing a submodule binds its name in
# this package, which would then shadow the function (`pack` was once both).
_LAZY = {
    "packing": ("collect_frames", "pack", "unpack"),
    "preview": ("PreviewError", "contact_sheet", "nxny", "write_contact_sheet", "write_gif"),
    "render_film": ("FilmError", "render_film"),
    "store": ("METHODS", "FilmFormatError", "FilmInfo", "iter_frames", "read_info", "write_film"),
}
_WHERE = {name: module for module, names in _LAZY.items() for name in names}


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'fdd_engine.film' has no attribute {name!r}")
    import importlib

    loaded = importlib.import_module(f"fdd_engine.film.{module}")
    for other in _LAZY[module]:
        globals()[other] = getattr(loaded, other)
    return globals()[name]


__all__ = [
    "METHODS",
    "FilmError",
    "FilmFormatError",
    "FilmInfo",
    "OutputError",
    "PreviewError",
    "Progress",
    "collect_frames",
    "contact_sheet",
    "frame_is_complete",
    "frame_paths",
    "iter_frames",
    "nxny",
    "pack",
    "read_info",
    "render_film",
    "render_scene_frame",
    "resolve_pattern",
    "scene_renderer",
    "unpack",
    "write_contact_sheet",
    "write_film",
    "write_gif",
]
