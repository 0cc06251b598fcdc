"""Hostile structure and injected faults, as a user meets them (docs/robustness.md): deep and cyclic
includes, names that look like code, a film killed mid-way and resumed, a disk that fills up."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

from cli_run import EXAMPLES, assert_clean_failure, fddc

from fdd_engine.film import frame_is_complete

LIGHT = "light lamp intensity 1 at (0, 0, 5)\n"


def _chain(folder: Path, depth: int) -> Path:
    for i in range(depth):
        nxt = f'include "c{i + 1}.fdd"\n' if i < depth - 1 else LIGHT + "sphere s radius 1\n"
        (folder / f"c{i}.fdd").write_text(nxt)
    return folder / "c0.fdd"


def test_include_chains_deep_and_cyclic(tmp_path: Path) -> None:
    (tmp_path / "ok").mkdir()
    r = fddc("check", _chain(tmp_path / "ok", 100))
    assert r.returncode == 0, r.stdout
    (tmp_path / "deep").mkdir()
    r = fddc("check", _chain(tmp_path / "deep", 2000), timeout=120)
    assert_clean_failure(r, 1)
    assert "E406" in r.stdout and "more than 128 includes deep" in r.stdout and "Recursion" not in r.stdout
    (tmp_path / "a.fdd").write_text('include "b.fdd"\n')
    (tmp_path / "b.fdd").write_text('include "a.fdd"\n')
    r = fddc("check", tmp_path / "a.fdd")
    assert_clean_failure(r, 1)
    assert "E402" in r.stdout


def test_names_that_look_like_code_import_and_run_nothing(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    code = f"__import__('os').system('touch {marker}')"
    scenes = [
        LIGHT + 'sphere s radius 1 { surface { at 0: texture "os.system" } }\n',
        LIGHT + f'sphere s radius 1 {{ surface {{ at 0: texture "{code}" }} }}\n',
        LIGHT + "sphere s radius 1 { track { at 0: d os.system((0, 0, 1), 1) } }\n",
        LIGHT + "sphere s radius 1 { track { at 0: d __import__((0, 0, 1), 1) } }\n",
        LIGHT + f"let x = {code}\nsphere s radius 1\n",
    ]
    for i, text in enumerate(scenes):
        (tmp_path / f"s{i}.fdd").write_text(text)
        for command in (("check",), ("render", "-o", tmp_path / f"s{i}.png", "--size", "8x6")):
            r = fddc(command[0], tmp_path / f"s{i}.fdd", *command[1:])
            assert_clean_failure(r, 1)
    assert not marker.exists()


def _film_argv(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "fdd_engine.cli", "render", str(EXAMPLES / "thesis_demo.fdd"), "--frames",
            "0:10:24", "--size", "48x36", "-o", str(out / "%04d.png"), "--workers", "1", "--no-progress",
            *extra]


def test_a_film_killed_mid_way_resumes_to_the_clean_film(tmp_path: Path) -> None:
    clean = tmp_path / "clean"
    subprocess.run(_film_argv(clean), check=True, capture_output=True)
    killed = tmp_path / "killed"
    proc = subprocess.Popen(_film_argv(killed), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(killed.glob("*.png"))) < 6:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = sorted(p.name for p in killed.glob("*.png"))
    assert 0 < len(before) < 24  # really killed mid-film
    r = subprocess.run(_film_argv(killed, "--resume"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for i in range(24):
        name = f"{i:04d}.png"
        assert frame_is_complete(killed / name)
        assert (killed / name).read_bytes() == (clean / name).read_bytes()
    assert [p.name for p in killed.iterdir() if p.name.startswith(".")] == []


def _small_disk() -> None:
    """In the child: files may not grow beyond 1 KiB (a full disk, as far as the writer can tell)."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (1024, 1024))


def test_a_full_disk_is_a_clear_error_and_leaves_no_partial_file(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "FDD_DEBUG"}
    for argv, target in (
        (["render", str(EXAMPLES / "thesis_demo.fdd"), "--time", "2", "--size", "160x120", "-o",
          str(tmp_path / "a.png")], tmp_path / "a.png"),
        (["render", str(EXAMPLES / "thesis_demo.fdd"), "--frames", "0:2:2", "--size", "160x120", "-o",
          str(tmp_path / "film" / "%04d.png"), "--workers", "1", "--no-progress"],
         tmp_path / "film" / "0000.png"),
        (["compile", str(EXAMPLES / "thesis_demo.fdd"), "-o", str(tmp_path / "ir.json")],
         tmp_path / "ir.json"),
    ):
        r = subprocess.run([sys.executable, "-m", "fdd_engine.cli", *argv], capture_output=True, text=True,
                           env=env, preexec_fn=_small_disk, timeout=120)
        assert_clean_failure(r, 2)
        assert "too large" in r.stderr.lower() or "space" in r.stderr.lower(), r.stderr
        assert not target.exists()
        folder = target.parent
        assert [p.name for p in folder.iterdir() if p.name.startswith(".")] == [] if folder.exists() else True


def test_two_renders_into_one_folder_at_once_leave_only_complete_frames(tmp_path: Path) -> None:
    out = tmp_path / "same"
    procs = [subprocess.Popen(_film_argv(out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    errors = [p.communicate(timeout=300)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errors
    for i in range(24):
        assert frame_is_complete(out / f"{i:04d}.png", (48, 36))
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []
