"""`fddc film pack|unpack|info|encode`: the .fddfilm store, and videos, from the command line (docs/film.md).

Exit codes: 0 ok; 1 a damaged or foreign film file, or frames that cannot form a film (the message
names the file and, for a film, the byte offset); 2 usage or I/O errors.
"""

from __future__ import annotations

import argparse
import json
import sys

from fdd_engine.cli import UsageError

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("film", help="pack, unpack and inspect .fddfilm films",
                       description="The FDD film store: lossless frames as run-length pictures or deltas.")
    films = p.add_subparsers(dest="film_command", required=True, metavar="ACTION")

    pk = films.add_parser("pack", help="store PNG frames in a .fddfilm",
                          description="Store 8-bit PNG frames (files, folders, %04d patterns) in one film.")
    pk.add_argument("frames", nargs="+", metavar="FRAMES", help="frame files, folders or printf patterns")
    pk.add_argument("-o", "--output", required=True, metavar="FILM.fddfilm")
    pk.add_argument("--method", choices=("delta", "runlength", "auto"), default="auto",
                    help="frame records: run-length pictures, deltas after a run-length first frame, "
                         "or per frame the smaller (default)")
    pk.add_argument("--fps", type=float, default=25.0, help="frame i is at time i/FPS (default 25)")
    pk.add_argument("--times", default=None, metavar="A:B",
                    help="frame times from A to B as `fddc render --frames` samples them (D.1)/(D.2)")
    pk.add_argument("--cyclic", action="store_true", help="with --times: cyclic sampling (D.1)")
    pk.set_defaults(func=_pack)

    up = films.add_parser("unpack", help="write a film's frames as PNG files")
    up.add_argument("film", metavar="FILM")
    up.add_argument("-o", "--output", required=True, metavar="OUTDIR",
                    help="folder (frames OUTDIR/frame_%%04d.png) or a pattern like out/%%04d.png")
    up.set_defaults(func=_unpack)

    enc = films.add_parser("encode", help="encode PNG frames as an H.264 MP4 (or an animated GIF)",
                           description="Encode 8-bit PNG frames (files, folders, %04d patterns) as a video "
                                       "that any player shows: H.264, yuv420p, even sides (an odd side is "
                                       "padded by one pixel). The frames stay the lossless record.")
    enc.add_argument("frames", nargs="+", metavar="FRAMES", help="frame files, folders or printf patterns")
    enc.add_argument("-o", "--output", required=True, metavar="FILM.mp4", help=".mp4 (H.264) or .gif")
    enc.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    enc.set_defaults(func=_encode)

    inf = films.add_parser("info", help="describe a film without decoding it")
    inf.add_argument("film", metavar="FILM")
    inf.add_argument("--json", action="store_true", help="print the description as JSON")
    inf.set_defaults(func=_info)


def _times(text: str, n: int, cyclic: bool) -> list[float]:
    from fdd_engine.time import frame_times

    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        a, b = float(parts[0]), float(parts[1])
    except ValueError:
        raise UsageError(f"--times: expected START:END such as 0:10, got '{text}'") from None
    return [float(t) for t in frame_times(a, b, n, cyclic)]


def _pack(args: argparse.Namespace) -> int:
    from fdd_engine.film import OutputError, collect_frames, pack

    if not args.fps > 0:
        raise UsageError(f"--fps must be positive, got {args.fps}")
    from fdd_engine.cli.common import check_output_file

    check_output_file(args.output)
    try:
        files = collect_frames(args.frames)
    except OutputError as exc:
        raise UsageError(str(exc)) from None
    times = (_times(args.times, len(files), args.cyclic) if args.times
             else [i / args.fps for i in range(len(files))])
    try:
        info = pack(files, args.output, args.method, times)
    except OutputError as exc:  # an unreadable or non-8-bit frame
        print(f"fddc film pack: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:  # frames of different sizes
        print(f"fddc film pack: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        raise UsageError(f"{args.output}: cannot write: {exc.strerror or exc}") from None
    raw = info.width * info.height * info.channels * info.frames
    print(f"{info.path}: {info.frames} frames {info.width}x{info.height}, {info.file_size} bytes "
          f"({raw / max(1, info.file_size):.1f}:1), records {_kinds(info.kinds)}", file=sys.stderr)
    return 0


def _encode(args: argparse.Namespace) -> int:
    from pathlib import Path

    from fdd_engine.cli.common import check_output_file
    from fdd_engine.film import OutputError, collect_frames
    from fdd_engine.film.preview import read_frame8, write_gif
    from fdd_engine.film.video import MAX_FPS, write_mp4

    ext = Path(args.output).suffix.lower()
    if ext not in (".mp4", ".gif"):
        raise UsageError(f"-o {args.output}: the video is an .mp4 or a .gif file")
    if not (0 < args.fps <= (MAX_FPS if ext == ".mp4" else 100)):
        raise UsageError(f"--fps must be in (0, {MAX_FPS if ext == '.mp4' else 100:g}], got {args.fps:g}")
    check_output_file(args.output)
    try:
        files = collect_frames(args.frames)
    except OutputError as exc:
        raise UsageError(str(exc)) from None
    try:
        frames = [read_frame8(f) for f in files]
        (write_mp4 if ext == ".mp4" else write_gif)(args.output, frames, fps=args.fps)
    except OutputError as exc:  # an unreadable frame, frames of different sizes, ffmpeg's refusal
        print(f"fddc film encode: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        raise UsageError(f"{args.output}: cannot write: {exc.strerror or exc}") from None
    h, w = frames[0].shape[:2]
    print(f"{args.output}: {len(frames)} frames {w}x{h} at {args.fps:g} fps", file=sys.stderr)
    return 0


def _kinds(kinds: tuple[str, ...]) -> str:
    return f"{kinds.count('R')} run-length, {kinds.count('D')} delta"


def _unpack(args: argparse.Namespace) -> int:
    from fdd_engine.film import FilmFormatError, OutputError, unpack

    try:
        paths = unpack(args.film, args.output)
    except FilmFormatError as exc:
        print(f"fddc film: {exc}", file=sys.stderr)
        return 1
    except OutputError as exc:
        raise UsageError(str(exc)) from None
    except OSError as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote {len(paths)} frames: {paths[0]} .. {paths[-1]}", file=sys.stderr)
    return 0


def _info(args: argparse.Namespace) -> int:
    from fdd_engine.film import FilmFormatError, read_info

    try:
        info = read_info(args.film)
    except FilmFormatError as exc:
        print(f"fddc film: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        raise UsageError(str(exc)) from None
    if args.json:
        print(json.dumps({"version": info.version, "width": info.width, "height": info.height,
                          "channels": info.channels, "frames": info.frames, "method": info.method,
                          "times": list(info.times), "kinds": "".join(info.kinds),
                          "record_bytes": list(info.record_sizes), "file_bytes": info.file_size}))
        return 0
    t = info.times
    print(f"{info.path}: .fddfilm version {info.version}")
    print(f"  size      {info.width}x{info.height}, {info.channels} channel(s), 8 bit")
    print(f"  frames    {info.frames}, times {t[0]:g} .. {t[-1]:g}")
    print(f"  method    {info.method}: {_kinds(info.kinds)}")
    print(f"  bytes     {info.file_size} (frames {sum(info.record_sizes)})")
    return 0
