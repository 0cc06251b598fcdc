"""The JIT modules' Numba cache is dropped as a whole when any of their sources changes."""

from __future__ import annotations

import shutil
from pathlib import Path

from fdd_engine.render import jit_cache


def _copy_modules(tmp_path: Path) -> Path:
    root = Path(jit_cache.__file__).parent.parent
    for name in jit_cache.JIT_MODULES:
        (tmp_path / name).parent.mkdir(exist_ok=True)
        shutil.copy(root / f"{name}.py", tmp_path / f"{name}.py")
    return tmp_path


def _cached(folder: Path) -> set[str]:
    return {p.name for sub in ("render", "shapes") for p in (folder / sub / "__pycache__").iterdir()
            if p.suffix in (".nbi", ".nbc")}


def test_an_edit_to_any_jit_module_drops_every_cached_kernel(tmp_path: Path) -> None:
    folder = _copy_modules(tmp_path)
    assert jit_cache.ensure_fresh(folder)  # no stamp yet
    files = {"render/jit_kernels.render_kernel-246.py311.nbi",
             "render/jit_kernels.render_kernel-246.py311.1.nbc",
             "shapes/sphere.intersect-70.py311.nbi", "render/other_module.f-1.py311.nbi"}
    for name in files:
        sub, base = name.split("/")
        (folder / sub / "__pycache__" / base).write_bytes(b"x")
    assert not jit_cache.ensure_fresh(folder)  # same sources: the cache stays
    assert _cached(folder) == {name.split("/")[1] for name in files}
    source = folder / "shapes" / "layout.py"  # no kernel of its own: its constants are inlined
    source.write_text(source.read_text() + "\n# edited\n")
    assert jit_cache.ensure_fresh(folder)
    assert _cached(folder) == {"other_module.f-1.py311.nbi"}  # only the JIT modules' entries go
    assert not jit_cache.ensure_fresh(folder)


def test_an_unwritable_cache_is_left_alone(tmp_path: Path) -> None:
    folder = _copy_modules(tmp_path)
    (folder / "render" / "__pycache__").write_text("not a folder")
    assert not jit_cache.ensure_fresh(folder)
