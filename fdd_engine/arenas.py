"""Python's small-object arenas on transparent huge pages, for the `fddc` and `fdd-lsp` processes.

pymalloc maps its 1 MiB arenas one by one and the kernel faults them in 4 KiB at a time: checking a
10,000-object scene touches ~250 MB, ~68,000 page faults, which cost a tenth of the whole command
(docs/frontend.md, "Arenas"). `use_huge_arenas` has pymalloc take its arenas from 2 MiB-aligned
mappings advised for huge pages (C: fdd_engine/_arenas.c), which the kernel backs with huge pages
where its setting allows (`madvise` or `always`; with `never` nothing changes). It is a process's
choice, so the programs make it (cli.run, the server's main), not the libraries; a library user
may call it too. It is built with the package (`make setup`); without it the programs do not start.
"""

from __future__ import annotations


def use_huge_arenas() -> None:
    """Take pymalloc's arenas from huge-page mappings from now on (once per process)."""
    try:
        from fdd_engine import _arenas
    except ImportError as exc:
        raise ImportError(
            "fdd_engine._arenas (the arena allocator) is not built: run `make setup` or "
            f"`pip install -e .` ({exc})"
        ) from exc
    _arenas.install()


def arena_stats() -> dict[str, int]:
    """installed, arena (bytes), mappings, live (arenas in use), kept and released (free ones)."""
    from fdd_engine import _arenas

    return _arenas.stats()
