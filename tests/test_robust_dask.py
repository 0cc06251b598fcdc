"""Dask faults as a user meets them: a worker killed mid-film, and a scheduler address that is not one."""

from __future__ import annotations

import functools
from pathlib import Path

import distributed  # a hard dependency (dask[distributed]): no skip
import pytest
from cli_run import EXAMPLES, assert_clean_failure, fddc

from fdd_engine.film import FilmError, frame_is_complete, render_film
from fdd_engine.film.synthetic import dies_at


def test_a_scheduler_that_is_not_an_address_is_refused_at_once(tmp_path: Path) -> None:
    r = fddc("render", EXAMPLES / "thesis_demo.fdd", "--frames", "0:2:3", "--size", "32x24", "-o",
             tmp_path / "f/%04d.png", "--scheduler", "not a url", "--no-progress", timeout=20)
    assert_clean_failure(r, 2)
    assert "not a scheduler address" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "f").exists()


def test_a_killed_worker_stops_the_film_clearly_and_keeps_its_frames(tmp_path: Path) -> None:
    import dask

    times = [0.0, 1.0, 2.0, 3.0]
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                     dashboard_address=None) as cluster:
        with pytest.raises(FilmError, match="kept: rerun with --resume") as err:
            render_film(None, times, tmp_path, functools.partial(dies_at, bad_time=3.0),
                        scheduler=cluster.scheduler_address, progress=False)
    assert "the Dask film stopped" in str(err.value)  # lost workers, or a frame that killed them
    done = [i for i in range(4) if frame_is_complete(tmp_path / f"frame_{i:04d}.png")]
    assert 3 not in done and str(len(done)) in str(err.value)
