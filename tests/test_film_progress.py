"""The progress bar draws on a terminal only, with rate and ETA."""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from fdd_engine.film import Progress
from fdd_engine.film.progress import format_duration


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_silent_when_not_a_tty() -> None:
    stream = io.StringIO()
    with Progress(10, stream=stream) as bar:
        for _ in range(10):
            bar.update()
    assert stream.getvalue() == ""


def test_bar_rate_and_eta_on_a_tty() -> None:
    stream, clock = _Tty(), _Clock()
    bar = Progress(100, stream=stream, clock=clock, min_interval=0.0, skipped=3)
    clock.t += 10.0
    bar.update(25)  # 2.5 frames/s, 75 left -> 30 s
    line = stream.getvalue().split("\r")[-1]
    assert re.search(r"\[#{8}\.{22}\] 25/100 frames", line)
    assert "(3 kept)" in line and "2.5/s" in line and "ETA 0:30" in line
    clock.t += 30.0
    bar.update(75)
    bar.close()
    assert stream.getvalue().rstrip("\n").split("\r")[-1].startswith("[" + "#" * 30 + "] 100/100")
    assert "in 0:40" in stream.getvalue() and stream.getvalue().endswith("\n")


def test_redraws_are_throttled() -> None:
    stream, clock = _Tty(), _Clock()
    bar = Progress(1000, stream=stream, clock=clock, min_interval=1.0)
    for _ in range(500):
        bar.update()
    assert stream.getvalue().count("\r") <= 2
    clock.t += 1.5
    bar.update()
    assert "501/1000" in stream.getvalue()


def test_format_duration() -> None:
    assert format_duration(59.4) == "0:59"
    assert format_duration(3 * 3600 + 62) == "3:01:02"


def test_render_film_is_silent_off_a_terminal(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fdd_engine.film import render_film
    from fdd_engine.film.synthetic import moving_square

    render_film(None, [0.0, 1.0], tmp_path, moving_square, workers=1, progress=True)
    assert capsys.readouterr().err == ""
