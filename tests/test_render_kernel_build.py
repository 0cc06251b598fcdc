"""The C render kernel is built at install (setup.py) from the sources in the tree, and an extension
built from other sources is refused at import with the command that rebuilds it: no stale machine
code, no fallback and no compiler at run time."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fdd_engine.render import kernel_sources
from fdd_engine.render.kernel import KernelBuildError, check_build, ext


def _copy_sources(root: Path) -> Path:
    for src in kernel_sources.sources():
        dest = root / src.relative_to(kernel_sources.PACKAGE)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dest)
    return root


def test_the_extension_was_built_from_the_sources_in_the_tree() -> None:
    assert ext.SOURCES_SHA256 == kernel_sources.digest()
    check_build(ext.SOURCES_SHA256)
    names = {p.relative_to(kernel_sources.PACKAGE).as_posix() for p in kernel_sources.sources()}
    assert {"render/kernel.c", "render/kernel.h", "render/kernel_module.c", "render/textures.c",
            "shapes/sphere.c", "shapes/cylinder.c", "shapes/plane.c", "shapes/torus.c",
            "shapes/tube.c"} <= names


@pytest.mark.parametrize("change", ["edit", "new file", "removed file"])
def test_sources_other_than_the_build_s_are_refused_naming_make_setup(change: str, tmp_path: Path) -> None:
    root = _copy_sources(tmp_path / "fdd_engine")
    check_build(ext.SOURCES_SHA256, root)  # the copy is what was built
    if change == "edit":
        torus = root / "shapes" / "torus.c"
        torus.write_text(torus.read_text().replace("TORUS_NEWTON_STEPS = 100", "TORUS_NEWTON_STEPS = 99"))
    elif change == "new file":
        (root / "shapes" / "cone.c").write_text("/* a new kind */\n")
    else:
        (root / "render" / "textures.c").unlink()
    with pytest.raises(KernelBuildError, match=r"run `make setup`"):
        check_build(ext.SOURCES_SHA256, root)


_PROBE = """
import json, sys
from fdd_engine.render import kernel_sources
if sys.argv[1] == "stale":
    kernel_sources.digest = lambda root=None: "0" * 64  # as if a C file had changed since the build
try:
    import fdd_engine.render.phong  # noqa: F401
    print(json.dumps({"ok": True, "compilers": [m for m in ("setuptools", "distutils") if m in sys.modules]}))
except ImportError as exc:
    print(json.dumps({"ok": False, "type": type(exc).__name__, "message": str(exc)}))
"""


def _probe(mode: str) -> dict:
    p = subprocess.run([sys.executable, "-c", _PROBE, mode], capture_output=True, text=True, timeout=120)
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_importing_the_renderer_checks_the_build_and_compiles_nothing() -> None:
    fresh = _probe("fresh")
    assert fresh == {"ok": True, "compilers": []}
    stale = _probe("stale")
    assert stale["ok"] is False and stale["type"] == "KernelBuildError"
    assert "make setup" in stale["message"] and "other C sources" in stale["message"]
