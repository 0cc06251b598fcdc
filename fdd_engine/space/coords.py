"""Coordinates that know their CS and whether each row is a point or a direction (thesis 1.27).

A bare triple means nothing without the CS it refers to, so every `Coords` carries one; expressing
it elsewhere is one 4x4 matrix per call, T = T0(in)^-1 T0(own) (1.23, 1.26), applied to all rows at
once. Points take the full affine map; directions (a CS origin plus one coordinate) take
T p - T 0, which is the linear part only: homogeneous w = 1 for points and w = 0 for directions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

__all__ = ["Coords", "Frame", "apply", "as_mask", "as_rows", "express", "transform_between"]


class Frame(Protocol):
    """What expressing coordinates needs from a CS (`fdd_engine.space.cs.CS` provides it)."""

    @property
    def root(self) -> Frame: ...

    @property
    def t0(self) -> Array: ...

    @property
    def t0_inv(self) -> Array: ...

    @property
    def name(self) -> str: ...


def as_rows(values: ArrayLike) -> Array:
    """Validated float64 copy of coordinate rows (N, 3); a single triple becomes one row."""
    a = np.array(values, dtype=np.float64)
    if a.size == 0:
        return np.zeros((0, 3))
    if a.ndim == 1 and a.shape[0] == 3:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"coordinates must be an (N, 3) array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("coordinates must be finite numbers")
    return a


def as_mask(is_direction: ArrayLike, n: int) -> NDArray[np.bool_]:
    """One direction flag per row, from a single bool or an (n,) array."""
    m = np.asarray(is_direction, dtype=bool)
    if m.ndim == 0:
        return np.full(n, bool(m))
    if m.shape != (n,):
        raise ValueError(f"is_direction must be a bool or one flag per coordinate ({n}), got shape {m.shape}")
    return m.copy()


def apply(transform: ArrayLike, values: ArrayLike, is_direction: ArrayLike = False) -> Array:
    """Apply one AT to rows (N, 3): translation only for the point rows."""
    t = np.asarray(transform, dtype=np.float64)
    v = as_rows(values)
    w = (~as_mask(is_direction, len(v))).astype(np.float64)
    return v @ t[:3, :3].T + w[:, None] * t[:3, 3]


def transform_between(src: Frame, dst: Frame) -> Array:
    """T of (1.26): maps coordinates of ``src`` to ``dst``; refuses CS of different trees."""
    if src is dst:
        return np.eye(4)
    if src.root is not dst.root:
        raise ValueError(
            f"cannot express coordinates of CS {src.name!r} in CS {dst.name!r}: they belong to different "
            f"trees (roots {src.root.name!r} and {dst.root.name!r})"
        )
    return dst.t0_inv @ src.t0


@dataclass(frozen=True, eq=False)
class Coords:
    """Rows (N, 3) in CS ``cs``; ``is_direction[i]`` marks direction rows. Immutable (read-only arrays)."""

    values: Array
    cs: Frame
    is_direction: NDArray[np.bool_]

    def __init__(self, values: ArrayLike, cs: Frame, is_direction: ArrayLike = False) -> None:
        v = as_rows(values)
        m = as_mask(is_direction, len(v))
        v.flags.writeable = False
        m.flags.writeable = False
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "cs", cs)
        object.__setattr__(self, "is_direction", m)

    @classmethod
    def points(cls, values: ArrayLike, cs: Frame) -> Coords:
        return cls(values, cs, False)

    @classmethod
    def directions(cls, values: ArrayLike, cs: Frame) -> Coords:
        return cls(values, cs, True)

    def __len__(self) -> int:
        return len(self.values)

    def __array__(self, dtype: object = None, copy: object = None) -> Array:
        return np.asarray(self.values, dtype=dtype)  # type: ignore[call-overload]

    def __repr__(self) -> str:
        flags = self.is_direction.tolist()
        return f"Coords({self.values.tolist()}, cs={self.cs.name!r}, is_direction={flags})"

    def express(self, in_cs: Frame) -> Coords:
        """The same spatial points/directions as coordinates of ``in_cs``."""
        return express(self, in_cs)

    def in_root(self) -> Array:
        """Rows with respect to the root of the CS tree (the vectorspace base, 1.25)."""
        return apply(self.cs.t0, self.values, self.is_direction)


def express(coords: Coords, in_cs: Frame) -> Coords:
    """(1.23) for points and (1.27) for directions with one matrix for all rows; O(n)."""
    t = transform_between(coords.cs, in_cs)
    if coords.cs is in_cs:
        return coords
    return Coords(apply(t, coords.values, coords.is_direction), in_cs, coords.is_direction)
