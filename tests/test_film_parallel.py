"""Serial, process-pool and Dask renders of one film give the same bytes; errors come back."""

from __future__ import annotations

import functools
from collections.abc import Iterator
from pathlib import Path

import distributed
import pytest

from fdd_engine.film import FilmError, render_film
from fdd_engine.film.synthetic import fails_at, moving_square

TIMES = [0.0, 0.7, 1.4, 2.1, 2.8, 3.5, 4.2, 4.9]
RENDER = functools.partial(moving_square, width=40, height=30, side=7)


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A real Dask scheduler with two worker processes, on loopback only."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as c:
        yield c.scheduler_address


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> list[bytes]:
    out = tmp_path_factory.mktemp("serial")
    return [p.read_bytes() for p in render_film(None, TIMES, out, RENDER, workers=1, progress=False)]


def test_serial_frames_differ(serial: list[bytes]) -> None:
    assert len(set(serial)) == len(TIMES)  # else "same bytes" below would prove little


def test_process_pool_same_bytes(tmp_path: Path, serial: list[bytes]) -> None:
    paths = render_film(None, TIMES, tmp_path / "%02d.png", RENDER, workers=2, progress=False)
    assert [p.read_bytes() for p in paths] == serial


@pytest.mark.slow
def test_dask_same_bytes(tmp_path: Path, serial: list[bytes], cluster: str) -> None:
    assert cluster.startswith("tcp://127.0.0.1:")
    paths = render_film(None, TIMES, tmp_path, RENDER, scheduler=cluster, progress=False)
    assert [p.read_bytes() for p in paths] == serial


@pytest.mark.slow
def test_dask_resume_renders_only_missing(tmp_path: Path, serial: list[bytes], cluster: str) -> None:
    paths = render_film(None, TIMES, tmp_path, RENDER, workers=1, progress=False)
    paths[3].unlink()
    paths[6].write_bytes(serial[6][:40])
    kept = paths[0].stat().st_mtime_ns
    render_film(None, TIMES, tmp_path, RENDER, scheduler=cluster, resume=True, progress=False)
    assert [p.read_bytes() for p in paths] == serial
    assert paths[0].stat().st_mtime_ns == kept


@pytest.mark.slow
def test_worker_error_propagates(tmp_path: Path, cluster: str) -> None:
    bad = functools.partial(fails_at, bad_time=2.0)
    with pytest.raises(ValueError, match="t=2.0"):
        render_film(None, [0.0, 1.0, 2.0, 3.0], tmp_path / "p", bad, workers=2, progress=False)
    with pytest.raises(ValueError, match="t=2.0"):
        render_film(None, [0.0, 1.0, 2.0, 3.0], tmp_path / "d", bad, scheduler=cluster, progress=False)
    assert not (tmp_path / "d" / "frame_0002.png").exists()


def test_frames_of_different_sizes_are_refused(tmp_path: Path) -> None:
    with pytest.raises(FilmError, match="frame 0 is 40x30, but the film is 32x24"):
        render_film(None, [0.0], tmp_path, RENDER, workers=1, progress=False, size=(32, 24))


@pytest.mark.slow
def test_unreachable_scheduler_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    monkeypatch.setattr(importlib.import_module("fdd_engine.film.render_film"), "DASK_CONNECT_TIMEOUT", 0.5)
    with pytest.raises(FilmError, match="cannot connect to the Dask scheduler at tcp://127.0.0.1:9"):
        render_film(None, [0.0], tmp_path, RENDER, scheduler="tcp://127.0.0.1:9", progress=False)
