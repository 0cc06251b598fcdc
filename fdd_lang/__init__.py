"""fdd_lang: the FDD scene language — text in, a typed immutable IR (`fdd_lang.ir.Scene`) and diagnostics out.

    result = compile_text(text, "scene.fdd")
    if result.ok: use(result.scene)
    for d in result.diagnostics: print(d.code, d.message, d.span)

`IncrementalParser` is the same pipeline for an editor: `update(text)` re-parses only the
statements whose text changed; `scene_to_text(scene)` writes an IR back as text. The language is
described in docs/language.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

# The kind table first: it registers every geometry class with the IR (JSON decoding, path kinds),
# so any import of the package sees a complete IR; fdd_lang.ir itself does not import the table.
from fdd_lang import kinds as _kinds  # noqa: F401
from fdd_lang.diagnostics import CODES, Diagnostic, Severity

if TYPE_CHECKING:
    from fdd_lang.compiler import CompileResult, IncrementalParser, ParseStats, compile_file, compile_text

#: Imported on first use: what only reads an IR (a film worker unpickling a scene) needs neither the
#: parser nor the checks.
_COMPILER = ("CompileResult", "IncrementalParser", "ParseStats", "compile_file", "compile_text")


def __getattr__(name: str) -> Any:
    if name not in _COMPILER:
        raise AttributeError(f"module 'fdd_lang' has no attribute {name!r}")
    from fdd_lang import compiler

    for other in _COMPILER:
        globals()[other] = getattr(compiler, other)
    return globals()[name]

__all__ = [
    "CODES",
    "CompileResult",
    "Diagnostic",
    "IncrementalParser",
    "ParseStats",
    "Severity",
    "compile_file",
    "compile_text",
]
