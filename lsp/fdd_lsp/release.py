"""Freeing a closed document's state a slice at a time.

Dropping the last reference to a large document's state (its parser's caches, the compiled
scene, every span and token) frees all of it in one C call that nothing interrupts: about 90 ms
for a 10,000-line document, during which no analysis of another document can run. `Releaser`
takes such a state apart from the top instead. An object it holds alone (nothing else refers to
it) is *opened* when it lies less than `depth` levels down or refers to `wide` or more objects:
the releaser takes over its references, then drops it, which frees the object itself and
nothing below it. Any other object is dropped whole, which frees only a small subgraph. An
object something else still holds is let go untouched: it is not ours to free.

The work is done in steps of about `budget` seconds; the scheduler runs them on its analysis
thread while no analysis waits (`Scheduler.release`). Opening costs more CPU in all than one
dealloc (about 2.5x), spent while the server is idle. `add` and `step` may be called from two
threads.
"""

from __future__ import annotations

import gc
import sys
import threading
import time
from typing import Any


class Releaser:
    def __init__(self, depth: int = 4, wide: int = 8, budget: float = 0.002) -> None:
        self.depth = depth
        self.wide = wide
        self.budget = budget
        #: the objects still to free, by depth: levels[d] holds what was found d levels below a root
        self.levels: list[list[Any]] = []
        self.steps = 0  # objects looked at, in all (for tests)
        self._lock = threading.Lock()

    def add(self, box: list[Any]) -> None:
        """Take over the objects in `box` (the box is emptied: the caller keeps no reference)."""
        with self._lock:
            if not self.levels:
                self.levels.append([])
            self.levels[0].extend(box)
            box.clear()

    @property
    def pending(self) -> bool:
        return any(self.levels)

    def step(self) -> bool:
        """Free for about `budget` seconds; whether anything is left."""
        with self._lock:
            return self._step()

    def _step(self) -> bool:
        levels, depth, wide = self.levels, self.depth, self.wide
        referents, refcount, clock = gc.get_referents, sys.getrefcount, time.perf_counter
        deadline = clock() + self.budget
        steps = 0
        while levels:
            top = levels[-1]
            if not top:
                levels.pop()
                continue
            d = len(levels) - 1
            opened = None
            for _ in range(256):  # the clock is read every 256 objects (about 0.1 ms)
                if not top:
                    break
                x = top.pop()
                steps += 1
                if refcount(x) > 2:  # `x` and the call's argument: anything more is another holder
                    continue
                refs = referents(x)
                if refs and (d < depth or len(refs) >= wide):
                    opened = refs  # taken before `x` goes, so that dropping it frees only itself
                    x = refs = None
                    break
                x = refs = None  # frees what only `x` held
            x = None
            if opened is not None:
                levels.append(opened)  # depth first: what was just opened is freed next
            if clock() >= deadline:
                break
        self.steps += steps
        return self.pending
