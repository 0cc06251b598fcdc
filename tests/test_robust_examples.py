"""Every bundled example looks like something at every time: rendered as a user renders a film
(`fddc render --frames`), no frame is blank or mostly one colour (issue 14: flight_camera's route
tube once filled a corner as a white wedge; a frame of nothing must not pass either)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_run import EXAMPLES, fddc

from fdd_engine.film.preview import read_frame8
from fdd_engine.time import scene_duration
from fdd_lang import compile_file

EXAMPLE_FILES = sorted(EXAMPLES.glob("*.fdd"))
#: Most of a frame one colour may cover (colours compared at 16 levels a channel): the examples
#: have black skies, so the bound is loose, but a frame of only sky or only ground fails it.
MAX_ONE_COLOUR = 0.97
#: Least share of a frame that is not black.
MIN_LIT = 0.02


def _dominant(frame: np.ndarray) -> float:
    keys = (frame[..., :3] // 16).reshape(-1, 3)
    _, counts = np.unique(keys, axis=0, return_counts=True)
    return float(counts.max() / keys.shape[0])


@pytest.mark.parametrize("scene", EXAMPLE_FILES, ids=[p.stem for p in EXAMPLE_FILES])
def test_every_example_shows_something_at_every_time(scene: Path, tmp_path: Path) -> None:
    ir_scene = compile_file(scene).scene
    duration = float(ir_scene.settings.duration or scene_duration(ir_scene) or 1.0)
    r = fddc("render", scene, "--frames", f"0:{duration:g}:6", "--size", "64x48", "--spp", "1", "-o",
             tmp_path / "%04d.png", "--workers", "1", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "warning" not in r.stderr, r.stderr
    for i in range(6):
        frame = read_frame8(tmp_path / f"{i:04d}.png")
        share = _dominant(frame)
        lit = float((frame[..., :3].max(axis=2) > 8).mean())
        assert share < MAX_ONE_COLOUR and lit > MIN_LIT, (scene.name, i, share, lit)


def test_flight_camera_has_no_wedge_at_four_seconds(tmp_path: Path) -> None:
    """The route tube crossed the flyer's view at t = 4: it lit a third of the top-right quarter, which
    is sky (black) from half a metre above the route."""
    r = fddc("render", EXAMPLES / "flight_camera.fdd", "--time", "4", "--size", "64x48", "-o",
             tmp_path / "a.png")
    assert r.returncode == 0, r.stderr
    frame = read_frame8(tmp_path / "a.png")[..., :3].astype(int)
    corner = frame[:24, 32:]
    assert (corner.mean(axis=2) > 100).mean() < 0.05
