"""The compiled render kernel (fdd_engine/render/kernel.c, built by `pip install -e .`, that is
`make setup`): the one implementation of the Phong ray tracer's intersection, shading, textures and
sampling, with its fast and reference variants.

Importing this module checks that the extension was built from the C sources in the tree (their
sha256, compiled in by setup.py): an extension missing or built from other sources is a
KernelBuildError naming `make setup`. Nothing is compiled at run time and there is no fallback.
"""

from __future__ import annotations

from fdd_engine.render import kernel_sources

__all__ = ["KernelBuildError", "check_build", "ext"]


class KernelBuildError(ImportError):
    """The C kernel is not built, or was built from other sources than those in the tree."""


def check_build(built: str, root: object = None) -> None:
    """KernelBuildError unless `built` (an extension's SOURCES_SHA256) is the digest of the sources."""
    here = kernel_sources.digest() if root is None else kernel_sources.digest(root)  # type: ignore[arg-type]
    if built != here:
        raise KernelBuildError(
            "the render kernel (fdd_engine/render/_kernel) was built from other C sources than those in "
            f"{kernel_sources.PACKAGE} (built {built[:12]}, sources {here[:12]}): run `make setup` "
            "(or `.venv/bin/pip install -e .`) to rebuild it")


try:
    from fdd_engine.render import _kernel as ext
except ImportError as exc:  # pragma: no cover - depends on the install
    raise KernelBuildError(f"the render kernel (fdd_engine/render/_kernel) is not built ({exc}): run "
                           "`make setup` (or `.venv/bin/pip install -e .`)") from exc

check_build(ext.SOURCES_SHA256)
