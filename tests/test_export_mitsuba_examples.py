"""Every example scene, at its start and at mid-duration, exports both ways (load_dict and XML),
loads and renders in Mitsuba without one warning or error line, and shows something lit."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from fdd_engine.export import mitsuba as mx
from fdd_engine.time import evaluate_frame, scene_duration
from fdd_lang import compile_file, ir

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FILES = sorted(EXAMPLES.glob("*.fdd"))
SIZE, SPP = (32, 24), 4


@functools.cache
def _scene(path: Path) -> ir.Scene:
    result = compile_file(path)
    assert result.ok and result.scene is not None, [d.message for d in result.diagnostics]
    return result.scene


def test_there_are_examples() -> None:
    assert len(FILES) >= 6


@pytest.mark.parametrize("when", ["start", "mid"])
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
@pytest.mark.slow
def test_example_renders_in_mitsuba(mi, tmp_path: Path, path: Path, when: str) -> None:
    scene = _scene(path)
    t = 0.0 if when == "start" else 0.5 * scene_duration(scene)
    frame = evaluate_frame(scene, t)
    xml = tmp_path / "scene.xml"
    with mx.capture_log() as log:
        d = mx.frame_to_dict(frame, size=SIZE, spp=SPP, resources_dir=str(tmp_path / "dict"),
                             base_dir=EXAMPLES)
        img_dict = mx.render_dict(d, "scalar_rgb")
        mx.write_xml(frame, xml, size=SIZE, spp=SPP, base_dir=EXAMPLES)
        img_xml = mx.render_file(str(xml), "scalar_rgb")
    assert log == [], f"Mitsuba logged: {log}"
    for img in (img_dict, img_xml):
        assert img.shape == (SIZE[1], SIZE[0], 3) and np.all(np.isfinite(img))
        assert img.max() > 0.0, "an all-black image although the scene has a light"
    np.testing.assert_allclose(img_dict, img_xml, atol=1e-6)  # one tree, one seed: one image
