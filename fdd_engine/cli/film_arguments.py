"""The film options of `fddc render` (`--frames A:B:N`, `--workers`, `--scheduler`, `--resume`,
`--cyclic`, previews) and the code that runs them on `fdd_engine.film`, so cli/render.py only has
to delegate. Part of the CLI (it raises UsageError): the film package below knows nothing of it."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fdd_engine.cli import UsageError
from fdd_engine.cli.common import check_output_file, check_output_folder, parse_frames
from fdd_engine.film.output import OutputError, resolve_pattern

if TYPE_CHECKING:  # imported by run_film: one image needs none of the film's process pools
    from fdd_engine.film.render_film import RenderOne

__all__ = ["PREVIEW_EXTS", "add_film_arguments", "parse_frames", "run_film"]

#: What `--preview` may write: an animated GIF (OpenImageIO) or an H.264 MP4 (film/video.py).
PREVIEW_EXTS = (".gif", ".mp4")


def _add(parser: argparse.ArgumentParser, *flags: str, **kw: Any) -> None:
    """Add an option unless the parser already has it (so the render command may define some)."""
    if any(f in parser._option_string_actions for f in flags):
        return
    parser.add_argument(*flags, **kw)


def add_film_arguments(parser: argparse.ArgumentParser) -> None:
    """Options for rendering a film; `run_film` reads them."""
    _add(parser, "--frames", default=None, metavar="A:B:N",
         help="render a film: N frames from time A to B (OUT then holds %%04d or is a folder)")
    _add(parser, "--cyclic", action="store_true", default=None,
         help="cyclic film: frames at A + i(B-A)/N, so the last frame leads back to the first (D.1)")
    _add(parser, "--workers", type=int, default=None, metavar="N",
         help="processes rendering frames (default: all cores; 1 = no extra processes)")
    _add(parser, "--scheduler", default=None, metavar="ADDR",
         help="send the frames to this Dask distributed scheduler (e.g. tcp://host:8786)")
    _add(parser, "--resume", action="store_true", help="keep frames already written completely")
    _add(parser, "--preview", default=None, metavar="FILE.gif|FILE.mp4",
         help="also write an animated preview: a GIF, or an H.264 MP4")
    _add(parser, "--contact-sheet", default=None, metavar="FILE.png", help="also write a contact sheet")
    _add(parser, "--fps", type=float, default=None, metavar="F",
         help="preview rate in frames per second (default: the scene's fps, else 25)")
    _add(parser, "--no-progress", action="store_true", help="no progress bar even on a terminal")


def _warn_empty_frames(scene: Any, times: Any) -> None:
    """Say which frames will show no object at all (before their existence, after it), so a film of
    black frames is never silent (cli/blank.py does the same for one image)."""
    import numpy as np

    from fdd_engine.cli.blank import SHAPES
    from fdd_engine.time import evaluate_frames

    names = [o.name for o in getattr(scene, "objects", ()) if isinstance(o.geometry, SHAPES)]
    if not names:
        return
    with np.errstate(over="ignore", invalid="ignore"):
        arrays = evaluate_frames(scene, np.asarray(times, dtype=np.float64))
    cols = [j for j, name in enumerate(arrays.names) if name in set(names)]
    empty = np.nonzero(~np.asarray(arrays.exists)[:, cols].any(axis=1))[0]
    if empty.size:
        first, last = int(empty[0]), int(empty[-1])
        print(f"fddc render: warning: {empty.size} of {len(times)} frames show no object (no object exists "
              f"at their times; frames {first}..{last}, t = {times[first]:g} .. {times[last]:g})",
              file=sys.stderr)


def run_film(args: argparse.Namespace, scene: Any, render_one: RenderOne, *,
             size: tuple[int, int] | None = None) -> int:
    """Render the film `args` asks for with `render_one`; 0 on success. Bad options raise the CLI's
    UsageError (exit 2); errors from render_one (RenderError, EvalError) propagate to the caller."""
    from fdd_engine.film.render_film import FilmError, check_scheduler_address, render_film
    from fdd_engine.time import frame_times

    start, end, n = parse_frames(args.frames)
    settings = getattr(scene, "settings", None)
    cyclic = bool(args.cyclic) if args.cyclic is not None else bool(getattr(settings, "cyclic", False))
    workers = getattr(args, "workers", None)
    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be at least 1, got {workers}")
    preview, sheet = getattr(args, "preview", None), getattr(args, "contact_sheet", None)
    fps = getattr(args, "fps", None)
    if fps is not None and not (0 < fps <= 240):  # refused before rendering, never replaced by 25
        raise UsageError(f"--fps must be in (0, 240], got {fps:g}")
    if preview and Path(preview).suffix.lower() not in PREVIEW_EXTS:
        raise UsageError(f"--preview {preview}: the preview is a .gif or an .mp4 file")
    if sheet and Path(sheet).suffix.lower() != ".png":
        raise UsageError(f"--contact-sheet {sheet}: the contact sheet is a .png file")
    try:
        pattern = resolve_pattern(args.output)
    except OutputError as exc:
        raise UsageError(str(exc)) from None
    check_output_folder(Path(pattern).parent, "-o")
    if (preview or sheet) and not pattern.lower().endswith(".png"):
        raise UsageError("--preview/--contact-sheet need .png frames")
    for extra, flag in ((preview, "--preview"), (sheet, "--contact-sheet")):
        if extra:
            check_output_file(extra, flag)
    if getattr(args, "scheduler", None):
        try:
            check_scheduler_address(args.scheduler)
        except FilmError as exc:
            raise UsageError(str(exc)) from None
    times = frame_times(start, end, n, cyclic)
    _warn_empty_frames(scene, times)
    try:
        paths = render_film(scene, times, args.output, render_one, workers=workers,
                            scheduler=getattr(args, "scheduler", None),
                            resume=bool(getattr(args, "resume", False)),
                            progress=not getattr(args, "no_progress", False), size=size)
    except (OutputError, FilmError) as exc:
        raise UsageError(str(exc)) from None
    except OSError as exc:
        raise UsageError(f"cannot write the film: {exc}") from None
    if preview or sheet:
        from fdd_engine.film.preview import read_frame8, write_contact_sheet, write_gif
        from fdd_engine.film.video import write_mp4

        rate = fps if fps is not None else (getattr(settings, "fps", None) or 25.0)
        try:
            frames = [read_frame8(p) for p in paths]
            if preview and Path(preview).suffix.lower() == ".mp4":
                write_mp4(preview, frames, fps=float(rate))
            elif preview:
                write_gif(preview, frames, fps=float(rate))
            if sheet:
                write_contact_sheet(sheet, frames)
        except (OutputError, OSError) as exc:
            raise UsageError(str(exc)) from None
    print(f"wrote {len(paths)} frames: {paths[0]} .. {paths[-1]}", file=sys.stderr)
    return 0
