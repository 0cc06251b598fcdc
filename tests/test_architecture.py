"""ARCHITECTURE.md's layering invariants, checked on the import statements of every module.

The modules are read with `ast`, never imported, so a violation is found even in code no test runs
(an import inside a function, a branch taken only on one platform). An import counts wherever it is
written - at module level, inside a function, or under `if TYPE_CHECKING:` (a module that needs
another's types to be understood depends on it as much as one that calls it; the report says which).
`from package import name` is an edge to the submodule `package.name` when that is a module, else to
the package itself; the implicit import of a module's parent packages is not an edge (otherwise every
package whose `__init__` re-exports its modules would form a cycle with them).
"""

from __future__ import annotations

import ast
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Top-level package -> its folder.
PACKAGES = {"fdd_lang": ROOT / "fdd_lang", "fdd_engine": ROOT / "fdd_engine",
            "fdd_lsp": ROOT / "lsp" / "fdd_lsp"}
CLI = "fdd_engine.cli"

#: Import cycles that exist today, each with who removes it. The list may only shrink: a cycle not
#: listed here fails the test, and so does a listed one that no longer exists (delete its entry).
KNOWN_CYCLES: dict[frozenset[str], str] = {
}


@dataclass(frozen=True)
class Import:
    importer: str
    imported: str
    line: int
    type_only: bool

    def __str__(self) -> str:
        where = " under TYPE_CHECKING" if self.type_only else ""
        return f"{self.importer} (line {self.line}) imports {self.imported}{where}"


def _module_name(package: str, path: Path) -> str:
    parts = [package, *path.relative_to(PACKAGES[package]).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of the three packages, by dotted name."""
    return {_module_name(pkg, f): f for pkg, folder in PACKAGES.items() for f in sorted(folder.rglob("*.py"))}


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _resolve(dotted: str, known: dict[str, Path]) -> str | None:
    """The longest known module that `dotted` names or lies in; None outside our packages."""
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        name = ".".join(parts[:n])
        if name in known:
            return name
    return None


def imports_of(name: str, path: Path, known: dict[str, Path]) -> list[Import]:
    """The imports of one module that land in one of our packages."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: list[Import] = []

    def add(target: str | None, node: ast.stmt, type_only: bool) -> None:
        if target is not None:
            out.append(Import(name, target, node.lineno, type_only))

    def visit(node: ast.AST, type_only: bool) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.body:
                visit(child, True)
            for child in node.orelse:
                visit(child, type_only)
            return
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(_resolve(alias.name, known), node, type_only)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base_parts = package.split(".")
                base_parts = base_parts[: len(base_parts) - (node.level - 1)]
                base = ".".join([*base_parts, *([node.module] if node.module else [])])
            else:
                base = node.module or ""
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                add(sub if sub in known else _resolve(base, known), node, type_only)
        for child in ast.iter_child_nodes(node):
            visit(child, type_only)

    visit(tree, False)
    return out


def all_imports() -> list[Import]:
    known = modules()
    return [imp for name, path in known.items() for imp in imports_of(name, path, known)]


def _inside(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def cycles(edges: list[Import]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan), as sets of modules."""
    graph: dict[str, set[str]] = defaultdict(set)
    for e in edges:
        if e.importer != e.imported:
            graph[e.importer].add(e.imported)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []

    def strongconnect(v: str) -> None:  # recursive; the graph is a hundred modules deep at most
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(frozenset(comp))

    for v in sorted(graph):
        if v not in index:
            strongconnect(v)
    return found


def _report(bad: list[Import]) -> str:
    return "\n".join(str(b) for b in bad)


# --------------------------------------------------------------------------- the reader itself


def test_every_module_of_every_package_is_read():
    known = modules()
    for pkg in PACKAGES:
        assert pkg in known, f"{pkg}/__init__.py not found: is PACKAGES still right?"
    assert "fdd_engine.time.positioning" in known and "fdd_lsp.server" in known and "fdd_lang.ir" in known
    edges = all_imports()
    assert any(e.importer == "fdd_engine.time.scene" and e.imported == "fdd_lang.ir" for e in edges)


def test_the_reader_resolves_relative_submodule_and_type_only_imports(tmp_path: Path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from pkg.sub import b\n")
    (pkg / "a.py").write_text("from . import sub\nfrom .sub.b import X\nimport json\n"
                              "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import c\n"
                              "def f():\n    import pkg.c as c\n    return c\n")
    (pkg / "c.py").write_text("from pkg.a import f\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("X = 1\n")
    known = {"pkg": pkg / "__init__.py", "pkg.a": pkg / "a.py", "pkg.c": pkg / "c.py",
             "pkg.sub": pkg / "sub" / "__init__.py", "pkg.sub.b": pkg / "sub" / "b.py"}
    got = {(i.imported, i.type_only) for i in imports_of("pkg.a", known["pkg.a"], known)}
    assert got == {("pkg.sub", False), ("pkg.sub.b", False), ("pkg.c", True), ("pkg.c", False)}
    assert [i.imported for i in imports_of("pkg", known["pkg"], known)] == ["pkg.sub.b"]
    edges = [i for name, p in known.items() for i in imports_of(name, p, known)]
    assert cycles(edges) == [frozenset({"pkg.a", "pkg.c"})]  # through the import inside f
    (pkg / "a.py").write_text("X = 1\n")
    edges = [i for name, p in known.items() for i in imports_of(name, p, known)]
    assert cycles(edges) == []


# --------------------------------------------------------------------------- the invariants


def test_fdd_lang_imports_nothing_of_the_engine_or_the_language_server():
    bad = [e for e in all_imports() if _inside(e.importer, "fdd_lang")
           and (_inside(e.imported, "fdd_engine") or _inside(e.imported, "fdd_lsp"))]
    assert not bad, "fdd_lang must not depend on the engine or the language server:\n" + _report(bad)


def test_nothing_imports_the_language_server():
    bad = [e for e in all_imports() if not _inside(e.importer, "fdd_lsp") and _inside(e.imported, "fdd_lsp")]
    assert not bad, "the language server is a leaf: nothing imports it:\n" + _report(bad)


def test_nothing_below_the_cli_imports_it():
    bad = [e for e in all_imports() if not _inside(e.importer, CLI) and _inside(e.imported, CLI)]
    assert not bad, f"{CLI} sits above both libraries; nothing else imports it:\n" + _report(bad)


def test_imports_are_one_way():
    edges = all_imports()
    found = set(cycles(edges))
    new = [sorted(c) for c in found - set(KNOWN_CYCLES)]
    gone = [sorted(c) for c in set(KNOWN_CYCLES) - found]
    why = "\n".join(str(e) for e in edges if any({e.importer, e.imported} <= set(c) for c in new))
    assert not new, f"import cycles (make the dependency one-way): {new}\n{why}"
    assert not gone, f"these cycles are gone: delete them from KNOWN_CYCLES: {gone}"
