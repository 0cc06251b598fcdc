"""Pool workers forked from a process that has rendered on several threads and used OpenEXR's thread
pool still render, with the phong kernel, the same bytes as a serial run; the other start methods too."""

from __future__ import annotations

import importlib
import threading
from pathlib import Path

import pytest

from fdd_engine.film import render_film, scene_renderer
from fdd_engine.film.output import encode_frame
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.time import evaluate_frame, frame_times
from fdd_lang import compile_text

SCENE = """scene { duration 2 size 320 240 }
light sun at (-4, 2, 6)
sphere ball radius 1 { track { at 0: p (0, -1, 1)  at 2: p (0, 1, 1) } }
plane floor size 6 6 { surface { at 0: texture chessboard scale 2 } }
camera cam distance 2 magnification 1 { track { at 0 .. 2: p (-6, 0, 3) l floor target } }
"""
#: The module (fdd_engine.film's `render_film` attribute is the function of that name).
render_film_module = importlib.import_module("fdd_engine.film.render_film")
W, H, SPP = 320, 240, 16
#: A deadlocked child must fail the test, not hang the suite.
TIMEOUT_S = 120.0


@pytest.fixture(scope="module")
def scene():
    result = compile_text(SCENE, "fork.fdd")
    assert result.ok, result.diagnostics
    return result.scene


def _film(scene, out: Path, workers: int) -> list[bytes]:
    """render_film on a daemon thread, so that a hang becomes a failure."""
    render_one = scene_renderer(shading="phong", width=W, height=H, spp=SPP)
    done: list[list[Path]] = []
    runner = threading.Thread(target=lambda: done.append(
        render_film(scene, frame_times(0.0, 2.0, 5, False), out, render_one, workers=workers,
                    progress=False)), daemon=True)
    runner.start()
    runner.join(TIMEOUT_S)
    assert done, f"the film with workers={workers} did not finish in {TIMEOUT_S:.0f} s"
    return [p.read_bytes() for p in done[0]]


@pytest.mark.parametrize("ext", [".png", ".exr"])
@pytest.mark.slow
def test_workers_after_the_parent_used_render_threads_and_openexr(scene, tmp_path: Path, ext: str) -> None:
    """PNG films fork their workers, EXR films start them from a forkserver (render_film._start_method)."""
    expected = "forkserver" if ext == ".exr" else render_film_module.START_METHOD
    assert render_film_module._start_method(ext) == expected
    # what could make a forked child hang if a runtime kept threads: a render on every core, and an
    # EXR encoded, in this (the parent) process first
    frame = evaluate_frame(scene, 0.3)
    image = render_phong(frame, W, H, PhongOptions(spp=SPP))
    encode_frame(image, ".exr")
    serial = _film(scene, tmp_path / f"serial%02d{ext}", workers=1)
    pooled = _film(scene, tmp_path / f"pool%02d{ext}", workers=3)
    assert len(set(serial)) == len(serial)  # the ball moves: equal lists would prove little
    assert pooled == serial


@pytest.mark.parametrize("method", ["forkserver", "spawn"])
@pytest.mark.slow
def test_other_start_methods_give_the_same_bytes(scene, tmp_path: Path, method: str,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    serial = _film(scene, tmp_path / "serial%02d.png", workers=1)
    monkeypatch.setattr(render_film_module, "START_METHOD", method)
    assert _film(scene, tmp_path / "pool%02d.png", workers=2) == serial


@pytest.mark.slow
def test_the_parent_thread_keeps_its_render_threads(scene, tmp_path: Path) -> None:
    from fdd_engine.render import threads

    before = threads.threads()
    _film(scene, tmp_path / "%02d.png", workers=2)
    assert threads.threads() == before
