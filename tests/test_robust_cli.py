"""Regression tests for what a user tripped over, each run as the user runs it (`fddc …` in a
subprocess): issue 14's numbered bugs and the adversarial pass (docs/robustness.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from cli_run import EXAMPLES, assert_clean_failure, fddc

from fdd_engine.film.output import encode_image

LIGHT = "light lamp intensity 1 at (0, 0, 5)\n"


def _frames(folder: Path, n: int = 3) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        a = np.zeros((6, 8, 3), np.uint8)
        a[:, i] = 200
        p = folder / f"{i:04d}.png"
        p.write_bytes(encode_image(a, ".png"))
        out.append(p)
    return out


def test_film_pack_unpack_info_from_the_command_line(tmp_path: Path) -> None:
    frames = _frames(tmp_path / "frames")
    r = fddc("film", "pack", *frames, "-o", tmp_path / "x.fddfilm")
    assert r.returncode == 0, r.stderr
    r = fddc("film", "info", tmp_path / "x.fddfilm", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["frames"] == 3
    r = fddc("film", "unpack", tmp_path / "x.fddfilm", "-o", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert [p.read_bytes() for p in sorted((tmp_path / "out").iterdir())] == [p.read_bytes() for p in frames]
