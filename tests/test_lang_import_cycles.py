"""fdd_lang's modules import one another one way: no cycle, counting imports inside functions too.

A cycle hidden in a function-level import still ties two modules together (neither can be read,
tested or replaced without the other); the lexer/statements and compiler/parser pairs had one.
"""

from __future__ import annotations

import ast
import glob
import os

PKG = os.path.join(os.path.dirname(__file__), "..", "fdd_lang")


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for path in sorted(glob.glob(os.path.join(PKG, "*.py"))):
        name = os.path.splitext(os.path.basename(path))[0]
        if name == "__init__":
            continue
        with open(path, encoding="utf-8") as f:
            tree = ast.parse(f.read())
        deps: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module == "fdd_lang":
                    deps.update(a.name for a in node.names)
                elif node.module.startswith("fdd_lang."):
                    deps.add(node.module.split(".")[1])
            elif isinstance(node, ast.Import):
                deps.update(a.name.split(".")[1] for a in node.names if a.name.startswith("fdd_lang."))
        graph[name] = deps - {name}
    return graph


def test_fdd_lang_has_no_import_cycle():
    graph = _graph()
    assert {"lexer", "statements", "parser", "compiler"} <= graph.keys()
    done: set[str] = set()

    def visit(m: str, path: list[str]) -> None:
        if m in path:
            raise AssertionError("import cycle: " + " -> ".join(path[path.index(m) :] + [m]))
        if m in done or m not in graph:
            return
        for d in sorted(graph[m]):
            visit(d, path + [m])
        done.add(m)

    for m in sorted(graph):
        visit(m, [])
