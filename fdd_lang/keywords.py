"""The language's reserved words, in one place: the lexer's token typing, the statement splitter,
the parser and the classic fast path all read them here.

The words of object kinds and their parameters come from the kind table (fdd_lang.kinds); the
sets below are refreshed in place when a kind is registered, so a module that imported one of
them sees the change. Treat them as read-only.
"""

from __future__ import annotations

from fdd_lang import kinds

#: `FDDScript.Name`, the classic header: one token, a statement of its own.
HEADER_PREFIX = "FDDScript."

#: Statement words that are not object kinds.
_BASE_STATEMENT_WORDS = ("NEW", "let", "include", "scene", "displacement", "cut")

#: Keywords of the extended language that are not kind or parameter words.
_BASE_EXTENDED = (
    "let", "include", "cut", "scene", "duration", "fps", "frames", "spp", "ambient", "cyclic", "shading",
    "size", "title", "at", "rotate", "in", "track", "surface", "diffuse", "specular", "emission",
    "exponent", "scale", "texture", "picture", "degree", "times", "tangent", "displacement",
    "p", "l", "d", "va", "vb", "target", "derivative",
)

#: Words that start a top-level statement (the splitter cuts the file before them).
STATEMENT_WORDS: set[str] = set()

#: Keywords of classic FDDScript statements (Table B.2) beyond the statement words.
CLASSIC_KEYWORDS = frozenset({"NEW", "t", "p", "l", "d", "va", "vb", "target", "derivative"})

#: Keywords of the extended language (docs/language.md) beyond the statement words.
EXTENDED_KEYWORDS: set[str] = set()

#: Keywords of object statements with word parameters (`sphere`, ..., `key`).
OBJECT_WORDS: set[str] = set()

#: Words a classic statement cannot use as a name (`p NAME`, `l NAME`).
CLASSIC_RESERVED: set[str] = set()


def statement_list() -> str:
    """'a statement (NEW, let, ...)': what may start a statement, for messages."""
    words = ["NEW", "let", "include", "scene", *kinds.object_keywords(), *kinds.curve_keywords()]
    words += ["displacement", "cut"]
    return f"a statement ({', '.join(words)})"


def _refresh() -> None:
    objects = kinds.object_keywords()
    curves = tuple(kinds.curve_keywords())
    statement = {*_BASE_STATEMENT_WORDS, *objects, *curves}
    extended = {*_BASE_EXTENDED, *objects, *curves, *kinds.param_words()}
    for target, value in (
        (STATEMENT_WORDS, statement),
        (EXTENDED_KEYWORDS, extended),
        (OBJECT_WORDS, set(objects)),
        (CLASSIC_RESERVED, CLASSIC_KEYWORDS | statement),
    ):
        target.clear()
        target.update(value)


_refresh()
kinds.on_change(_refresh)
