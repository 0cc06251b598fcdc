"""What every `fddc` command that reads a scene shares: loading it, and the --size/--frames options.

One place for these so that `fddc render`, `eval`, `mitsuba` and films agree on what FILE may be, how
its errors look (the compiler format of `fddc check`) and which option values are refused (exit 2).
"""

from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path

from fdd_engine.cli import UsageError
from fdd_engine.cli.check import print_human
from fdd_lang import compile_file, ir
from fdd_lang.parser import freeze_until_exit

__all__ = ["MAX_FRAMES", "MAX_PIXELS", "MAX_SIDE", "MAX_SPP", "check_image", "check_output_file",
           "check_output_folder", "finite_number", "load_scene", "parse_frames", "parse_size"]

#: Largest image side `--size` (or a scene's `size`) may have.
MAX_SIDE = 16384
#: Most pixels one image may have: 4096 x 4096 (the renderers hold several float64 planes of the
#: whole image, about 0.5 GiB at this size; 16384 x 16384 would need ~8 GiB and more).
MAX_PIXELS = 4096 * 4096
#: Most samples per pixel, and most samples per image (pixels x spp: about 20 minutes at the
#: measured ~40 M samples/s of the JIT renderer on 2 cores).
MAX_SPP = 4096
MAX_SAMPLES = 50_000_000_000
#: Above this many samples per image a render says how long it may take before starting.
NOTE_SAMPLES = 2_000_000_000
#: Most frames one --frames range may have.
MAX_FRAMES = 100_000

_SIZE = re.compile(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$")


def load_scene(path: str | os.PathLike[str], allow_roots: tuple[str, ...] = ()) -> ir.Scene | None:
    """The checked scene in `path`: FDD source, or the IR JSON of `fddc compile` (a `.json` file).

    Diagnostics (warnings too, as `fddc check` shows them) go to stderr; None when there are errors or
    the IR is invalid (the caller exits 1). A missing, non-regular, oversized or undecodable file
    raises UsageError (exit 2). IR input gets the same semantic checks as text, every JSON field's
    type checked first, and its pictures the same project rule as text (fdd_lang/sources.py)."""
    from fdd_lang.sources import SourceError, read_source

    p = Path(path)
    if p.suffix.lower() == ".json":
        try:
            text = read_source(p, limit=MAX_IR_BYTES)
        except SourceError as exc:
            raise UsageError(f"cannot read {exc}") from None
        return _load_ir(p, text, allow_roots)
    try:
        result = compile_file(p, allow_roots=allow_roots)
    except SourceError as exc:
        raise UsageError(f"cannot read {exc}") from None
    except OSError as exc:
        raise UsageError(f"cannot read {p}: {exc.strerror or exc}") from None
    print_human(result.diagnostics, sys.stderr)
    if not result.ok or result.scene is None:
        return None
    # The compile made acyclic trees with the collector paused; left to it, the collector's next full
    # pass (early in evaluation) would walk all of them and free nothing: 0.3-0.4 s of a
    # 10,000-object render. The scene lives as long as the command.
    freeze_until_exit()
    big = picture_size_errors(result.scene, p.resolve().parent)
    print_human(big, sys.stderr)
    return None if big else result.scene


#: Most pixels a picture texture may have (4096 x 4096: the renderer holds it as float64 RGB, 384 MiB).
MAX_PICTURE_PIXELS = 4096 * 4096


def picture_size_errors(scene: ir.Scene, base_dir: Path) -> list:
    """E406 for each picture (that exists) larger than MAX_PICTURE_PIXELS, read from its header only,
    so a 16000 x 16000 texture is refused before anything decodes it."""
    import OpenImageIO as oiio

    from fdd_lang.diagnostics import Diagnostic, Severity

    out: list[Diagnostic] = []
    seen: set[str] = set()
    for obj in scene.objects:
        for st in obj.surface:
            if st.kind != "picture" or not st.picture:
                continue
            path = os.path.join(base_dir, st.picture)
            if path in seen or not os.path.isfile(path):
                continue
            seen.add(path)
            inp = oiio.ImageInput.open(path)
            if inp is None:
                oiio.geterror()
                continue  # unreadable: the renderer reports it with its reason
            try:
                spec = inp.spec()
                w, h = spec.width, spec.height
            finally:
                inp.close()
            if w * h > MAX_PICTURE_PIXELS:
                out.append(Diagnostic(Severity.ERROR, "E406",
                                      f"picture refused: '{st.picture}' is {w}x{h}, more than the "
                                      f"{MAX_PICTURE_PIXELS:,} pixels a picture may have (e.g. 4096x4096)",
                                      st.span))
    return out


#: Largest IR JSON file read (64 MiB).
MAX_IR_BYTES = 64 * 1024 * 1024


def _load_ir(p: Path, text: str, allow_roots: tuple[str, ...]) -> ir.Scene | None:
    from fdd_lang.checks import check_scene
    from fdd_lang.diagnostics import Diagnostic, Severity
    from fdd_lang.ir_input import IRInputError, load_ir
    from fdd_lang.sources import Project, SourceError
    from fdd_lang.span import Pos, Span

    try:
        scene = load_ir(text)
    except IRInputError as exc:
        print(f"{p}: not a valid compiled scene: {exc}", file=sys.stderr)
        return None
    diags = list(check_scene(scene))
    project = Project.around(p.resolve().parent, allow_roots)
    for obj in scene.objects:
        for st in obj.surface:
            if st.kind == "picture" and st.picture:
                full = os.path.join(p.resolve().parent, st.picture)
                try:
                    project.picture(os.path.abspath(full))
                except SourceError as exc:
                    if exc.refused:
                        diags.append(Diagnostic(Severity.ERROR, "E406",
                                                f"picture refused: '{st.picture}' {exc.reason}", st.span))
    diags.extend(picture_size_errors(scene, p.resolve().parent))
    # a scene built by hand has no source positions: name the JSON file instead
    here = Span(str(p), Pos(0, 0), Pos(0, 0))
    diags = [d if d.span.file else Diagnostic(d.severity, d.code, d.message, here) for d in diags]
    print_human(diags, sys.stderr)
    return None if any(d.severity is Severity.ERROR for d in diags) else scene


def _nearest_existing(folder: Path) -> Path:
    folder = folder.absolute()
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder


def check_output_folder(folder: str | os.PathLike[str], flag: str = "-o") -> None:
    """Refuse, before any work, a folder that cannot be made or written (exit 2, never after a render)."""
    f = Path(folder) if str(folder) else Path(".")
    if f.exists() and not f.is_dir():
        raise UsageError(f"{flag} {f}: not a folder")
    base = _nearest_existing(f)
    if not base.is_dir():
        raise UsageError(f"{flag} {f}: {base} is not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise UsageError(f"{flag} {f}: the folder {base} is not writable")


def check_output_file(path: str | os.PathLike[str], flag: str = "-o") -> None:
    """Refuse, before any work, an output that is a folder or lies in a folder we cannot write."""
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{flag} {p}: is a folder; give a file name")
    if p.exists() and not os.access(p, os.W_OK):
        raise UsageError(f"{flag} {p}: the file is not writable")
    check_output_folder(p.parent if str(p.parent) else Path("."), flag)


def parse_size(text: str) -> tuple[int, int]:
    """'WxH' -> (width, height), each in 1..MAX_SIDE."""
    m = _SIZE.match(text)
    if not m:
        raise UsageError(f"--size: expected WxH such as 640x480, got '{text}'")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise UsageError(f"--size: width and height must be in 1..{MAX_SIDE}, got {w}x{h}")
    check_image(w, h, None, "--size")
    return w, h


def check_image(width: int, height: int, spp: int | None, where: str) -> None:
    """Refuse an image too large to render in bounded memory and time (`where`: the option or the
    scene setting that asked for it), before anything is rendered; note a long render on stderr."""
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE) or width * height > MAX_PIXELS:
        raise UsageError(f"{where}: {width}x{height} is too large (at most {MAX_PIXELS:,} pixels, "
                         f"e.g. 4096x4096, and sides up to {MAX_SIDE}); give a smaller --size")
    if spp is None:
        return
    if not 1 <= spp <= MAX_SPP:
        raise UsageError(f"{where}: samples per pixel must be in 1..{MAX_SPP}, got {spp}")
    samples = width * height * spp
    if samples > MAX_SAMPLES:
        raise UsageError(f"{where}: {width}x{height} at {spp} samples per pixel is {samples:.3g} samples, "
                         f"more than the {MAX_SAMPLES:.3g} one image may take; lower --spp or --size")
    if samples > NOTE_SAMPLES:
        print(f"fddc: note: {samples:.3g} samples ({width}x{height} at {spp} spp): this may take "
              f"{samples / 40e6 / 60:.0f} minutes or more", file=sys.stderr)


def finite_number(text: str, what: str) -> float:
    """`text` as a finite float; `what` (the option) names it in the error."""
    try:
        v = float(text)
    except ValueError:
        raise UsageError(f"{what} must be a number, got {text!r}") from None
    if not math.isfinite(v):
        raise UsageError(f"{what} must be a finite number, got {text!r}")
    return v


def parse_frames(text: str) -> tuple[float, float, int]:
    """'A:B:N' -> (A, B, N): N >= 1 frames from time A to B >= A (sampled as docs/engine.md says)."""
    parts = text.split(":")
    if len(parts) != 3:
        raise UsageError(f"--frames wants START:END:COUNT (for example 0:10:25), got {text!r}")
    a = finite_number(parts[0], "--frames START")
    b = finite_number(parts[1], "--frames END")
    try:
        n = int(parts[2])
    except ValueError:
        raise UsageError(f"--frames COUNT must be a whole number, got {parts[2]!r}") from None
    if n < 1:
        raise UsageError(f"--frames COUNT must be at least 1, got {n}")
    if n > MAX_FRAMES:
        raise UsageError(f"--frames COUNT must be at most {MAX_FRAMES:,}, got {n:,}")
    if b < a:
        raise UsageError(f"--frames END ({parts[1]}) is before START ({parts[0]})")
    return a, b, n
