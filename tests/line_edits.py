"""Random edits of a list of lines, for the tests that compare incremental updates with a compile
from scratch (test_parse_splice, test_incremental_equivalence): one generator, each test naming
the kinds of edit it draws from and how it changes a line."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

#: lines `top` inserts at the start of the file
TOP = ["", "(* moved *)", 'NEW "FDDObj.ReadSphere" 1 t( 0 1 C1 p 0 0 0 )']


def random_edit(rnd: random.Random, lines: list[str], pool: Sequence[str], ops: Sequence[str],
                change: Callable[[random.Random, str], str]) -> None:
    """One edit of `lines`, in place, of a kind drawn from `ops` (repeat a kind to weigh it):
    insert / paste lines of `pool`, delete / cut lines, `change` a line, duplicate, swap or join
    neighbours, insert a line at the `top`, move a `block` elsewhere."""
    op = rnd.choice(ops)
    i = rnd.randrange(len(lines) + 1)
    j = min(i, len(lines) - 1)
    if op == "insert" or not lines:
        lines.insert(i, rnd.choice(pool))
    elif op == "delete":
        del lines[j]
    elif op == "change":
        lines[j] = change(rnd, lines[j])
    elif op == "paste":
        lines[i:i] = rnd.sample(pool, 4)
    elif op == "cut":
        del lines[j : j + rnd.randrange(1, 5)]
    elif op == "duplicate":
        lines.insert(i, lines[j])
    elif op == "swap" and j + 1 < len(lines):
        lines[j], lines[j + 1] = lines[j + 1], lines[j]
    elif op == "top":
        lines.insert(0, rnd.choice(TOP))
    elif op == "block":
        k = min(len(lines), j + rnd.randrange(1, 6))
        block = lines[j:k]
        del lines[j:k]
        at = rnd.randrange(len(lines) + 1)
        lines[at:at] = block
    elif op == "join" and j + 1 < len(lines):
        lines[j : j + 2] = [lines[j] + " " + lines[j + 1]]
    elif op not in ("swap", "join"):
        raise ValueError(f"unknown edit {op!r}")
