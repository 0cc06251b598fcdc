"""Space: affine transformations, coordinates that know their CS, CS trees with cached invariants,
bounding boxes and space curves (thesis chapter 1, B.1.2-B.1.4, §3.2). See docs/space.md."""

from fdd_engine.space.bbox import Extent
from fdd_engine.space.coords import Coords, express
from fdd_engine.space.cs import CS, CoordArray, CSTree
from fdd_engine.space.curves import BSplinePath, HermitePath, ParabolaPath, Path, path_for, sample

__all__ = [
    "CS",
    "BSplinePath",
    "CSTree",
    "CoordArray",
    "Coords",
    "Extent",
    "HermitePath",
    "ParabolaPath",
    "Path",
    "express",
    "path_for",
    "sample",
]
