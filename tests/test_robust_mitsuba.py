"""`fddc mitsuba` as a user runs it: the default export is as bright as the in-engine image, the raw
model is `--physical`, and bad options are refused before anything is written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_run import EXAMPLES, assert_clean_failure, fddc

from fdd_engine.render.image import read_image

SIZE = "64x48"


def _means(mi, tmp_path: Path, scene: Path, t: str, *extra: str) -> tuple[float, float]:
    xml = tmp_path / f"{scene.stem}.xml"
    r = fddc("mitsuba", scene, "--time", t, "--size", SIZE, "--spp", "4", "-o", xml, *extra)
    assert r.returncode == 0, r.stderr
    r = fddc("render", scene, "--time", t, "--size", SIZE, "--spp", "4", "-o", tmp_path / "engine.exr")
    assert r.returncode == 0, r.stderr
    theirs = np.asarray(mi.render(mi.load_file(str(xml))))
    ours = read_image(tmp_path / "engine.exr", linear=True)[..., :3]
    return float(theirs.mean()), float(ours.mean())


@pytest.mark.parametrize(("name", "t"), [("flight_camera.fdd", "4"), ("bouncing_ball.fdd", "1")])
def test_default_export_is_as_bright_as_the_engine(mi, tmp_path: Path, name: str, t: str) -> None:
    theirs, ours = _means(mi, tmp_path, EXAMPLES / name, t)
    assert ours > 0.02
    assert 0.6 < theirs / ours < 1.5, (theirs, ours)
    physical, _ = _means(mi, tmp_path, EXAMPLES / name, t, "--physical")
    assert physical < theirs / 5  # the raw model: 1/pi and inverse-square, far darker


def test_unknown_integrator_is_refused_before_writing(tmp_path: Path) -> None:
    r = fddc("mitsuba", EXAMPLES / "bouncing_ball.fdd", "--integrator", "foo", "-o", tmp_path / "o.xml")
    assert_clean_failure(r, 2)
    assert "invalid choice" in r.stderr and list(tmp_path.iterdir()) == []


def test_output_onto_a_folder_or_unwritable_folder(tmp_path: Path) -> None:
    (tmp_path / "dir.xml").mkdir()
    r = fddc("mitsuba", EXAMPLES / "bouncing_ball.fdd", "-o", tmp_path / "dir.xml")
    assert_clean_failure(r, 2)
    assert "is a folder" in r.stderr
