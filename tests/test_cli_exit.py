"""`fddc` leaves without the interpreter's teardown (fdd_engine.cli.run), but only after what the
teardown is for: every byte of output delivered, the atexit handlers run, other threads finished."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCENE = "sphere ball radius 1\ncamera cam distance 2 { track { at 0: p (-5, 0, 1) l ball target } }\n"


def _run(code: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)


def test_atexit_handlers_run_and_the_exit_code_stands(tmp_path: Path) -> None:
    good = tmp_path / "good.fdd"
    good.write_text(SCENE)
    bad = tmp_path / "bad.fdd"
    bad.write_text("sphere ball radius\n")
    code = ("import atexit, sys\n"
            "atexit.register(lambda: print('handler ran', flush=True))\n"
            "from fdd_engine.cli import run\n"
            "sys.argv = ['fddc', 'check', sys.argv[1]]\n"
            "run()\n")
    ok = _run(code, str(good))
    assert ok.returncode == 0 and "handler ran" in ok.stdout, ok
    failed = _run(code, str(bad))
    assert failed.returncode == 1 and "handler ran" in failed.stdout
    assert "bad.fdd:1" in failed.stdout + failed.stderr


def test_a_thread_still_running_is_waited_for(tmp_path: Path) -> None:
    scene = tmp_path / "s.fdd"
    scene.write_text(SCENE)
    code = ("import sys, threading, time\n"
            "def late():\n"
            "    time.sleep(0.3)\n"
            "    print('late line', flush=True)\n"
            "threading.Thread(target=late).start()\n"
            "from fdd_engine.cli import run\n"
            "sys.argv = ['fddc', 'check', sys.argv[1]]\n"
            "run()\n")
    r = _run(code, str(scene))
    assert r.returncode == 0 and "late line" in r.stdout, r


def test_a_large_output_through_a_pipe_arrives_whole(tmp_path: Path) -> None:
    scene = tmp_path / "big.fdd"
    scene.write_text(SCENE + "".join(f"sphere s{i} radius 0.5 at ({i}, 0, 0)\n" for i in range(2000)))
    fddc = Path(sys.executable).with_name("fddc")
    r = subprocess.run([str(fddc), "compile", str(scene)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    ir = json.loads(r.stdout)  # every byte: a cut-off document would not parse
    assert len(ir["objects"]) == 2002
