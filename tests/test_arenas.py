"""fdd_engine.arenas: pymalloc's arenas from huge-page mappings (the fddc and fdd-lsp processes).

Each case runs in a child process: the allocator is a process's choice, made once."""

from __future__ import annotations

import json
import subprocess
import sys

_CHILD = r"""
import json, sys
from fdd_engine.arenas import arena_stats, use_huge_arenas

def rss_kb():
    return next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmRSS:"))

use_huge_arenas()
use_huge_arenas()  # a second call changes nothing
base = rss_kb()
rows = [(i, float(i), str(i)) for i in range(1_500_000)]  # ~250 MB of small objects
peak = arena_stats()
peak_rss = rss_kb()
assert all(r[0] == i and r[1] == i and r[2] == str(i) for i, r in enumerate(rows))
del rows
after = arena_stats()
print(json.dumps({"peak": peak, "after": after, "base": base, "peak_rss": peak_rss, "after_rss": rss_kb()}))
"""


def _child(code: str) -> dict:
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_arenas_come_from_the_mappings_and_go_back_when_freed():
    r = _child(_CHILD)
    peak, after = r["peak"], r["after"]
    assert peak["installed"] == 1 and peak["arena"] == 1 << 20
    assert peak["live"] >= 150 and peak["mappings"] >= 3  # 64 arenas a mapping
    # freed: at most max(64, half of those still in use) stay resident, the rest are handed back
    assert after["live"] < 40
    assert after["kept"] <= 64 and after["released"] >= peak["live"] - after["live"] - 64
    assert r["after_rss"] < r["peak_rss"] - 100_000  # KB: the released arenas left the process


def test_fddc_takes_its_arenas_from_the_mappings(tmp_path):
    scene = tmp_path / "s.fdd"
    scene.write_text("".join(f"sphere s{i} radius 1 at ({i}, 0, 0)\n" for i in range(3000)))
    code = (
        "import sys, runpy, atexit\n"
        "from fdd_engine.arenas import arena_stats\n"
        "atexit.register(lambda: print(arena_stats()['live'] > 0, arena_stats()['mappings'] >= 1))\n"
        f"sys.argv = ['fddc', 'check', {str(scene)!r}]\n"
        "runpy.run_module('fdd_engine.cli', run_name='__main__')\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[-2:] == ["True", "True"]
