"""The compiled parts of fdd (everything else is in pyproject.toml): built by `pip install -e .`,
which `make setup` runs, so nothing is compiled when a render runs (docs/render.md, "Kernels").

EXTENSIONS is the list to extend with another C extension."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from setuptools import Extension, setup

_HERE = Path(__file__).resolve().parent
_SOURCES = _HERE / "fdd_engine" / "render" / "kernel_sources.py"
_spec = importlib.util.spec_from_file_location("kernel_sources", _SOURCES)
assert _spec is not None and _spec.loader is not None
kernel_sources = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(kernel_sources)

#: -O3; no -ffast-math (the kernel relies on inf and NaN comparisons), no -march=native (CI machines
#: differ); -fno-math-errno only drops errno writes (sqrt inlines), it changes no value.
C_FLAGS = ["-O3", "-std=gnu11", "-fno-math-errno", "-Wall", "-Wextra", "-Wno-unused-parameter", "-pthread"]

EXTENSIONS = [
    Extension(
        "fdd_engine.render._kernel",
        sources=["fdd_engine/render/kernel.c"],
        depends=[p.relative_to(_HERE).as_posix() for p in kernel_sources.sources(_HERE / "fdd_engine")],
        define_macros=[("FDD_KERNEL_SOURCES", f'"{kernel_sources.digest(_HERE / "fdd_engine")}"')],
        extra_compile_args=C_FLAGS,
        extra_link_args=["-pthread"],
        libraries=["m"],
    ),
]

setup(ext_modules=EXTENSIONS)
