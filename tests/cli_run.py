"""Run `fddc` the way a user does: a subprocess of this interpreter's console script."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def fddc(*args: str | os.PathLike[str], cwd: str | os.PathLike[str] | None = None, timeout: float = 120,
         env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """`fddc ARGS…` in a subprocess; stdout and stderr captured as text. FDD_DEBUG is cleared so the
    user's view (no traceback) is what the test sees."""
    full = {k: v for k, v in os.environ.items() if k != "FDD_DEBUG"}
    full.update(env or {})
    return subprocess.run([sys.executable, "-m", "fdd_engine.cli", *map(os.fspath, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout, env=full)


def assert_clean_failure(r: subprocess.CompletedProcess[str], code: int | tuple[int, ...] = (1, 2)) -> None:
    """A refusal as the house rules want it: the expected exit status, a message, no traceback."""
    codes = (code,) if isinstance(code, int) else code
    assert r.returncode in codes, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr
    assert r.stderr.strip() or r.stdout.strip()
