"""`add_film_arguments` / `run_film`: what `fddc render --frames` will run."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from fdd_engine.cli import UsageError
from fdd_engine.cli.film_arguments import add_film_arguments, parse_frames, run_film
from fdd_engine.film.preview import read_frame8
from fdd_engine.film.synthetic import moving_square


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--workers", type=int, default=None)  # already defined by the host command
    add_film_arguments(p)
    return p


def test_parse_frames() -> None:
    assert parse_frames("0:10:250") == (0.0, 10.0, 250)
    assert parse_frames("-1.5:2:1") == (-1.5, 2.0, 1)
    for bad in ("0:10", "a:1:2", "0:1:x", "0:1:0", "2:1:5", "0:inf:3"):
        with pytest.raises(UsageError, match="--frames"):
            parse_frames(bad)


@pytest.mark.slow
def test_run_film_writes_frames_preview_and_sheet(tmp_path: Path) -> None:
    args = _parser().parse_args(["--frames", "0:6:4", "--cyclic", "-o", str(tmp_path / "f" / "%02d.png"),
                                 "--workers", "1", "--preview", str(tmp_path / "p.gif"),
                                 "--contact-sheet", str(tmp_path / "s.png"), "--fps", "5"])
    assert run_film(args, None, moving_square, size=(32, 24)) == 0
    frames = sorted((tmp_path / "f").iterdir())
    assert [p.name for p in frames] == ["00.png", "01.png", "02.png", "03.png"]
    # cyclic: t = 0, 1.5, 3, 4.5 -> the square's x is round(2t) = 0, 3, 6, 9
    red = [int((read_frame8(p)[12, :, 0] > 200).argmax()) for p in frames]
    assert red == [0, 3, 6, 9]
    assert (tmp_path / "p.gif").stat().st_size > 0
    assert read_frame8(tmp_path / "s.png").shape[1] <= 1024


def test_run_film_usage_errors(tmp_path: Path) -> None:
    p = _parser()
    with pytest.raises(UsageError, match="--frames"):
        run_film(p.parse_args(["--frames", "0:1", "-o", str(tmp_path)]), None, moving_square)
    with pytest.raises(UsageError, match="frame pattern"):
        run_film(p.parse_args(["--frames", "0:1:2", "-o", str(tmp_path / "one.png")]), None, moving_square)
    with pytest.raises(UsageError, match="--workers"):
        run_film(p.parse_args(["--frames", "0:1:2", "-o", str(tmp_path), "--workers", "0"]), None,
                 moving_square)
