"""The compiled parts of the package (everything else is in pyproject.toml).

Each C extension is one entry of EXTENSIONS; `pip install -e .` (and `make setup`) builds them with
the machine's C compiler. -O2 and no -march=native: the modules must run on any machine of the
architecture they were built for.
"""

from setuptools import Extension, setup

_FLAGS = ["-O2", "-std=c11", "-Wall", "-Wno-missing-field-initializers"]

EXTENSIONS = [
    # fdd_lang/parser.py: token conversion and the plain LALR pass (docs/frontend.md)
    Extension("fdd_lang.native._cparse", ["fdd_lang/native/_cparse.c"], extra_compile_args=_FLAGS),
]

setup(ext_modules=EXTENSIONS)
