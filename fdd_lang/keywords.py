"""The language's reserved words, in one place: the lexer's token typing, the statement splitter,
the parser and the classic fast path all read them here."""

from __future__ import annotations

#: Words that start a top-level statement (the splitter cuts the file before them).
STATEMENT_WORDS = frozenset(
    {
        "NEW",
        "let",
        "include",
        "scene",
        "key",
        "sphere",
        "cylinder",
        "plane",
        "light",
        "camera",
        "curve",
        "chain",
        "displacement",
        "cut",
    }
)

#: Keywords of classic FDDScript statements (Table B.2) beyond the statement words.
CLASSIC_KEYWORDS = frozenset({"NEW", "t", "p", "l", "d", "va", "vb", "target", "derivative"})

#: Keywords of the extended language (docs/language.md) beyond the statement words.
EXTENDED_KEYWORDS = frozenset(
    {
        "let",
        "include",
        "cut",
        "scene",
        "duration",
        "fps",
        "frames",
        "spp",
        "ambient",
        "cyclic",
        "shading",
        "size",
        "title",
        "sphere",
        "cylinder",
        "plane",
        "light",
        "camera",
        "key",
        "radius",
        "height",
        "intensity",
        "distance",
        "magnification",
        "color",
        "at",
        "rotate",
        "in",
        "track",
        "surface",
        "diffuse",
        "specular",
        "emission",
        "exponent",
        "scale",
        "texture",
        "picture",
        "curve",
        "degree",
        "chain",
        "times",
        "tangent",
        "displacement",
        "p",
        "l",
        "d",
        "va",
        "vb",
        "target",
        "derivative",
    }
)

#: Words a classic statement cannot use as a name (`p NAME`, `l NAME`).
CLASSIC_RESERVED = CLASSIC_KEYWORDS | STATEMENT_WORDS
