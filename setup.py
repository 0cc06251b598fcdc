"""The compiled parts of fdd (everything else is in pyproject.toml): built by `pip install -e .`,
which `make setup` runs, so nothing is compiled when a scene is parsed or rendered
(docs/render.md "Kernels", docs/frontend.md).

Each C extension is one entry of EXTENSIONS, with its own flags. No -march=native anywhere: the
modules must run on any machine of the architecture they were built for."""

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

#: The render kernel: -O3; no -ffast-math (the kernel relies on inf and NaN comparisons);
#: -fno-math-errno only drops errno writes (sqrt inlines), it changes no value.
KERNEL_FLAGS = ["-O3", "-std=gnu11", "-fno-math-errno", "-Wall", "-Wextra", "-Wno-unused-parameter",
                "-pthread"]

#: The front end's token loop (docs/frontend.md).
PARSER_FLAGS = ["-O2", "-std=c11", "-Wall", "-Wno-missing-field-initializers"]

EXTENSIONS = [
    # fdd_engine/render/phong.py: the ray tracer, one file per kind in fdd_engine/shapes/*.c
    Extension(
        "fdd_engine.render._kernel",
        sources=["fdd_engine/render/kernel.c"],
        depends=[p.relative_to(_HERE).as_posix() for p in kernel_sources.sources(_HERE / "fdd_engine")],
        define_macros=[("FDD_KERNEL_SOURCES", f'"{kernel_sources.digest(_HERE / "fdd_engine")}"')],
        extra_compile_args=KERNEL_FLAGS,
        extra_link_args=["-pthread"],
        libraries=["m"],
    ),
    # fdd_lang/parser.py: token conversion and the plain LALR pass
    Extension("fdd_lang.native._cparse", ["fdd_lang/native/_cparse.c"], extra_compile_args=PARSER_FLAGS),
]

setup(ext_modules=EXTENSIONS)
