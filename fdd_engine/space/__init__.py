"""Space: affine transformations (`at`) and space curves (`curves`) (thesis chapter 1, B.1.2, §3.2).
See docs/space.md."""

from fdd_engine.space.curves import BSplinePath, HermitePath, ParabolaPath, Path, path_for, sample

__all__ = [
    "BSplinePath",
    "HermitePath",
    "ParabolaPath",
    "Path",
    "path_for",
    "sample",
]
