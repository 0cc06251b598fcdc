"""Coordinate-system trees with the cached invariants of thesis §1.6 / B.1.4.2.

A `CS` is an affine transformation (its local AT, columns = basis and origin in the parent) with a
parent; a `CSTree` holds a forest of them. Each CS refers to a `CoordArray` (the thesis's "c"
indirection), so one geometry can be placed by several CS (figure 1.6). Every CS keeps:

    A  its coordinates in its own CS (the referenced array's rows)
    B  its root, the last member of the parent chain (O(1) same-tree test)
    C  T0, its total transform to the root
    D  its coordinates in the root CS
    E  its local extent (own coordinates, own CS)
    F  its compound extent (own + children's compound boxes, own CS)

and restores them after each change with exactly the work Table 1.2 names (see docs/space.md):

    change               locally     subtree    ancestors  CS sharing the array
    parent               B C D       B C D      F          -
    AT                   C D         C D        F          -
    coordinate ref       D E F       -          F          -
    coordinates          A D E F     -          F          A D E F (+ their ancestors' F)

Each recomputation is counted per CS and invariant (`CS.recomputed`, `CSTree.counters`) so tests can
check that a change touches only its subtree and ancestors.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Iterator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fdd_engine.space import at as _at
from fdd_engine.space.bbox import Extent, extent_of, transform_extent, union
from fdd_engine.space.coords import Coords, apply, as_mask, as_rows, express, transform_between

Array = NDArray[np.float64]

INVARIANTS = ("A", "B", "C", "D", "E", "F")

__all__ = ["CS", "INVARIANTS", "CSTree", "CoordArray", "Coords", "express", "transform_between"]


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _check_at(at: ArrayLike, who: str) -> Array:
    m = np.array(at, dtype=np.float64)
    if m.shape == (3, 4):
        m = np.vstack([m, [0.0, 0.0, 0.0, 1.0]])
    if m.shape != (4, 4):
        raise ValueError(f"AT of CS {who!r} must be a 4x4 (or 3x4) matrix, got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError(f"AT of CS {who!r} must be finite numbers")
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0]):
        raise ValueError(f"AT of CS {who!r} must have last row (0, 0, 0, 1), got {m[3].tolist()}")
    if abs(np.linalg.det(m[:3, :3])) < 1e-12:
        raise ValueError(f"AT of CS {who!r} is singular: its basis vectors are linearly dependent")
    return _readonly(m)


class CoordArray:
    """A shared array of coordinates; every CS referring to it interprets the rows in its own CS."""

    def __init__(self, values: ArrayLike = (), is_direction: ArrayLike = False, name: str = "") -> None:
        self.name = name
        self._values, self._mask = self._validated(values, is_direction)
        self._users: list[CS] = []

    @staticmethod
    def _validated(values: ArrayLike, is_direction: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
        v = as_rows(values)
        return _readonly(v), _readonly(as_mask(is_direction, len(v)))

    @property
    def values(self) -> Array:
        return self._values

    @property
    def is_direction(self) -> NDArray[np.bool_]:
        return self._mask

    @property
    def users(self) -> tuple[CS, ...]:
        """The CS whose coordinate reference is this array (the thesis's "crefs")."""
        return tuple(self._users)

    def __len__(self) -> int:
        return len(self._values)

    def set(self, values: ArrayLike, is_direction: ArrayLike | None = None) -> None:
        """Replace the coordinates; every CS using the array restores {A,D,E,F} and its ancestors {F}."""
        v = as_rows(values)
        if is_direction is None:  # keep the flags when the row count allows it
            is_direction = self._mask if len(self._mask) == len(v) else False
        self._values, self._mask = self._validated(v, is_direction)
        for u in self._users:
            u._count("A")
            u._recompute_d()
            u._recompute_e()
        _recompute_f_bottom_up(self._users, include_self=True)


class CS:
    """A node of a `CSTree`; create it with `CSTree.add`."""

    def __init__(self, tree: CSTree, name: str, at: Array, coords: CoordArray) -> None:
        self.tree = tree
        self.name = name
        self._at = at
        self._parent: CS | None = None
        self._children: list[CS] = []
        self._array = coords
        coords._users.append(self)
        self.recomputed: Counter[str] = Counter()
        # invariants, filled by _init
        self._root: CS = self
        self._depth = 0
        self._t0: Array = at
        self._t0_inv: Array | None = None
        self._root_coords: Array = np.zeros((0, 3))
        self._local_extent: Extent | None = None
        self._compound_extent: Extent | None = None

    def __repr__(self) -> str:
        parent = self._parent.name if self._parent else None
        return f"CS({self.name!r}, parent={parent!r})"

    # ------------------------------------------------------------------ structure

    @property
    def parent(self) -> CS | None:
        return self._parent

    @property
    def children(self) -> tuple[CS, ...]:
        return tuple(self._children)

    @property
    def depth(self) -> int:
        """Number of parents above this CS (kept with invariant B)."""
        return self._depth

    def ancestors(self) -> Iterator[CS]:
        """Parent, grandparent, ..., root."""
        p = self._parent
        while p is not None:
            yield p
            p = p._parent

    def subtree(self) -> Iterator[CS]:
        """This CS and all its direct and indirect children, parents before children."""
        stack = [self]
        while stack:
            n = stack.pop()
            yield n
            stack.extend(reversed(n._children))

    # ------------------------------------------------------------------ cached invariants

    @property
    def at(self) -> Array:
        """Local AT (read-only): basis and origin of this CS in its parent."""
        return self._at

    @property
    def coord_array(self) -> CoordArray:
        """The referenced coordinate array (the "c" indirection)."""
        return self._array

    @property
    def local(self) -> Coords:
        """A: the coordinates with respect to this CS."""
        return Coords(self._array.values, self, self._array.is_direction)

    @property
    def root(self) -> CS:
        """B: the last member of the parent chain."""
        return self._root

    @property
    def t0(self) -> Array:
        """C: total AT to the root (read-only)."""
        return self._t0

    @property
    def t0_inv(self) -> Array:
        """Inverse of T0: by transpose (1.17) for rigid chains, else a general inverse; computed lazily."""
        if self._t0_inv is None:
            inv = _at.invert(self._t0) if bool(_at.is_rigid(self._t0)) else _at.invert_general(self._t0)
            self._t0_inv = _readonly(inv)
        return self._t0_inv

    @property
    def root_coords(self) -> Array:
        """D: the coordinates with respect to the root CS (read-only)."""
        return self._root_coords

    @property
    def local_extent(self) -> Extent | None:
        """E: box of the point coordinates in this CS (None if there are none)."""
        return self._local_extent

    @property
    def compound_extent(self) -> Extent | None:
        """F: box of this CS's and all descendants' extents, in this CS."""
        return self._compound_extent

    def compound_extent_in_parent(self) -> Extent | None:
        """F carried into the parent by its 8 corners (what the parent's F is built from)."""
        return transform_extent(self._compound_extent, self._at)

    def express(self, in_cs: CS) -> Coords:
        """This CS's coordinates expressed in ``in_cs`` (the thesis's ``Express``)."""
        return express(self.local, in_cs)

    def compute_local_extent(self) -> Extent | None:
        """E's definition; subclasses with analytic geometry (spheres, ...) may override it."""
        pts = self._array.values[~self._array.is_direction]
        return extent_of(pts)

    # ------------------------------------------------------------------ changes (Table 1.2)

    def set_at(self, at: ArrayLike) -> None:
        """Change the local AT: {C,D} here and in the subtree, {F} for the ancestors."""
        self._at = _check_at(at, self.name)
        for n in self.subtree():
            n._recompute_c()
            n._recompute_d()
        _recompute_f_bottom_up(self.ancestors())

    def set_parent(self, parent: CS | None) -> None:
        """Move this CS (with its subtree) under ``parent`` (None: make it a root).

        {B,C,D} here and in the subtree, {F} for old and new ancestors. Refuses cycles.
        """
        if parent is self._parent:
            return
        if parent is not None:
            if parent.tree is not self.tree:
                raise ValueError(f"cannot make {parent.name!r} the parent of {self.name!r}: different CSTree")
            if parent is self or any(a is self for a in parent.ancestors()):
                raise ValueError(
                    f"cannot make {parent.name!r} the parent of {self.name!r}: {self.name!r} is "
                    f"{'the same CS' if parent is self else 'an ancestor of ' + repr(parent.name)}, "
                    "which would create a cycle"
                )
        old_ancestors = list(self.ancestors())
        if self._parent is not None:
            self._parent._children.remove(self)
        self._parent = parent
        if parent is not None:
            parent._children.append(self)
        for n in self.subtree():
            n._recompute_b()
            n._recompute_c()
            n._recompute_d()
        _recompute_f_bottom_up([*old_ancestors, *self.ancestors()])

    def set_coords(self, coords: CoordArray) -> None:
        """Change the coordinate reference: {D,E,F} here, {F} for the ancestors."""
        if coords is self._array:
            return
        self._array._users.remove(self)
        self._array = coords
        coords._users.append(self)
        self._recompute_d()
        self._recompute_e()
        _recompute_f_bottom_up([self], include_self=True)

    def share_coords(self, other: CS) -> None:
        """Use ``other``'s coordinate array (the thesis's ``SetObj``: clones and shared objects)."""
        self.set_coords(other._array)

    # ------------------------------------------------------------------ recomputation

    def _count(self, inv: str) -> None:
        self.recomputed[inv] += 1
        self.tree.counters[inv] += 1

    def _recompute_b(self) -> None:
        p = self._parent
        self._root = self if p is None else p._root
        self._depth = 0 if p is None else p._depth + 1
        self._count("B")

    def _recompute_c(self) -> None:
        p = self._parent
        self._t0 = self._at if p is None else _readonly(p._t0 @ self._at)
        self._t0_inv = None
        self._count("C")

    def _recompute_d(self) -> None:
        self._root_coords = _readonly(apply(self._t0, self._array.values, self._array.is_direction))
        self._count("D")

    def _recompute_e(self) -> None:
        self._local_extent = self.compute_local_extent()
        self._count("E")

    def _recompute_f(self) -> None:
        boxes = [transform_extent(c._compound_extent, c._at) for c in self._children]
        self._compound_extent = union(self._local_extent, *boxes)
        self._count("F")


def _recompute_f_bottom_up(nodes: Iterable[CS], include_self: bool = False) -> None:
    """Recompute F once for each given node (and, for include_self, starting with the nodes themselves)
    plus all their ancestors, deepest first so children's boxes are fresh before parents read them."""
    todo: dict[int, CS] = {}
    for n in nodes:
        chain: Iterable[CS] = [n, *n.ancestors()] if include_self else [n]
        for m in chain:
            todo[id(m)] = m
    for m in sorted(todo.values(), key=lambda c: -c.depth):
        m._recompute_f()


class CSTree:
    """A forest of CS sharing counters and a name space."""

    def __init__(self) -> None:
        self.counters: Counter[str] = Counter()
        self._nodes: dict[str, CS] = {}

    def add(
        self,
        name: str,
        parent: CS | str | None = None,
        at: ArrayLike | None = None,
        coords: CoordArray | ArrayLike | None = None,
        is_direction: ArrayLike = False,
        cls: type[CS] = CS,
    ) -> CS:
        """Create a CS under ``parent`` with local AT ``at`` (identity by default) and coordinates
        (a `CoordArray` to share, or rows to wrap in a new one)."""
        if name in self._nodes:
            raise ValueError(f"a CS named {name!r} already exists in this tree")
        p = self[parent] if isinstance(parent, str) else parent
        if p is not None and p.tree is not self:
            raise ValueError(f"parent {p.name!r} of {name!r} belongs to another CSTree")
        m = _check_at(np.eye(4) if at is None else at, name)
        if isinstance(coords, CoordArray):
            arr = coords
        else:
            arr = CoordArray(() if coords is None else coords, is_direction)
        cs = cls(self, name, m, arr)
        self._nodes[name] = cs
        cs._parent = p
        if p is not None:
            p._children.append(cs)
        cs._recompute_b()
        cs._recompute_c()
        cs._recompute_d()
        cs._recompute_e()
        _recompute_f_bottom_up([cs], include_self=True)
        return cs

    def __getitem__(self, name: str) -> CS:
        try:
            return self._nodes[name]
        except KeyError:
            raise KeyError(f"no CS named {name!r} in this tree") from None

    def __contains__(self, name: object) -> bool:
        return name in self._nodes

    def __iter__(self) -> Iterator[CS]:
        return iter(self._nodes.values())

    def __len__(self) -> int:
        return len(self._nodes)

    @property
    def roots(self) -> tuple[CS, ...]:
        return tuple(n for n in self._nodes.values() if n.parent is None)

    def remove(self, cs: CS) -> None:
        """Take ``cs`` and its subtree out of the tree (detached from the parent, arrays released)."""
        cs.set_parent(None)
        for n in list(cs.subtree()):
            n._array._users.remove(n)
            del self._nodes[n.name]

    def reset_counters(self) -> None:
        self.counters.clear()
        for n in self._nodes.values():
            n.recomputed.clear()
