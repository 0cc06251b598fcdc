"""`fddc` leaves without the interpreter's teardown (fdd_engine.cli.run), but only after what the
teardown is for: every byte of output delivered, the atexit handlers run, other threads finished."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCENE = "sphere ball radius 1\ncamera cam distance 2 { track { at 0: p (-5, 0, 1) l ball target } }\n"


def _check(prelude: str, scene: Path) -> subprocess.CompletedProcess[str]:
    """`fddc check scene` through fdd_engine.cli.run, in a child that first runs `prelude`."""
    code = prelude + "from fdd_engine.cli import run\nsys.argv = ['fddc', 'check', sys.argv[1]]\nrun()\n"
    argv = [sys.executable, "-c", code, str(scene)]
    return subprocess.run(argv, capture_output=True, text=True, timeout=120)


def test_atexit_handlers_run_and_the_exit_code_stands(tmp_path: Path) -> None:
    good = tmp_path / "good.fdd"
    good.write_text(SCENE)
    bad = tmp_path / "bad.fdd"
    bad.write_text("sphere ball radius\n")
    prelude = "import atexit, sys\natexit.register(lambda: print('handler ran', flush=True))\n"
    ok = _check(prelude, good)
    assert ok.returncode == 0 and "handler ran" in ok.stdout, ok
    failed = _check(prelude, bad)
    assert failed.returncode == 1 and "handler ran" in failed.stdout
    assert "bad.fdd:1" in failed.stdout + failed.stderr


def test_a_thread_still_running_is_waited_for(tmp_path: Path) -> None:
    scene = tmp_path / "s.fdd"
    scene.write_text(SCENE)
    prelude = ("import sys, threading, time\n"
               "def late():\n"
               "    time.sleep(0.3)\n"
               "    print('late line', flush=True)\n"
               "threading.Thread(target=late).start()\n")
    r = _check(prelude, scene)
    assert r.returncode == 0 and "late line" in r.stdout, r


def test_a_large_output_through_a_pipe_arrives_whole(tmp_path: Path) -> None:
    scene = tmp_path / "big.fdd"
    scene.write_text(SCENE + "".join(f"sphere s{i} radius 0.5 at ({i}, 0, 0)\n" for i in range(2000)))
    fddc = Path(sys.executable).with_name("fddc")
    r = subprocess.run([str(fddc), "compile", str(scene)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    ir = json.loads(r.stdout)  # every byte: a cut-off document would not parse
    assert len(ir["objects"]) == 2002
