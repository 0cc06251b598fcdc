"""Writes syntaxes/fdd.tmLanguage.json from the Python front end's own tables, so the colouring can
never drift from what the lexer and parser accept: reserved words (fdd_lang.keywords), generators,
displacements, textures and object kinds (fdd_lang.registry), functions and constants (fdd_lang.expr).

Every keyword the front end knows must land in exactly one scope class below; a new keyword with no
class is an error here (and `--check`, run by the tests, fails when the committed file is stale).

Usage: python scripts/gen_grammar.py [--check]
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from fdd_lang import keywords, kinds, registry
from fdd_lang.expr import BUILTIN_CONSTANTS, FUNCTIONS

OUT = Path(__file__).resolve().parent.parent / "syntaxes" / "fdd.tmLanguage.json"

#: Scope class -> the reserved words it colours. Kinds come from the registry (OBJECT_PARAMS,
#: CURVE_SHAPES), parameter words from the kind table; the rest are the language's keyword groups
#: (docs/language.md §3-4).
KINDS = sorted(set(registry.OBJECT_PARAMS) | set(registry.CURVE_SHAPES))
SETTINGS = ["duration", "fps", "frames", "spp", "ambient", "cyclic", "shading", "size", "title"]
CLASSES: dict[str, list[str]] = {
    "keyword.control.new.fdd": ["NEW"],
    "keyword.declaration.fdd": ["let", "include", "scene", "displacement", "cut"],
    "storage.type.kind.fdd": KINDS,
    "keyword.other.block.fdd": ["track", "surface"],
    "keyword.other.item.fdd": ["p", "l", "d", "va", "vb", "at", "in", "times", "tangent", "degree"],
    "keyword.other.manner.fdd": ["target", "derivative"],
    "keyword.other.setting.fdd": SETTINGS,
    # the kind table's parameter words (a word that is also a setting, `size`, stays a setting)
    "keyword.other.parameter.fdd": [w for w in kinds.param_words() if w not in SETTINGS] + ["rotate"],
    "keyword.other.material.fdd": [
        "diffuse",
        "specular",
        "emission",
        "exponent",
        "scale",
        "texture",
        "picture",
    ],
}
#: `t` is a classic keyword only where a track starts: `t(` (it is a free name elsewhere).
CLASSIC_T = "t"


def _alt(words: list[str] | tuple[str, ...]) -> str:
    return "|".join(re.escape(w) for w in sorted(words, key=lambda w: (-len(w), w)))


def _check_classes() -> None:
    known = set(keywords.STATEMENT_WORDS) | set(keywords.CLASSIC_KEYWORDS) | set(keywords.EXTENDED_KEYWORDS)
    known.discard(CLASSIC_T)
    seen: dict[str, str] = {}
    for scope, words in CLASSES.items():
        for w in words:
            if w in seen:
                raise SystemExit(f"gen_grammar: '{w}' is in both {seen[w]} and {scope}")
            seen[w] = scope
    kinds_only = set(KINDS) - known  # curve shapes (hermite, bspline, parabola) are not reserved words
    missing = known - set(seen)
    extra = set(seen) - known - kinds_only
    if missing:
        raise SystemExit(f"gen_grammar: keywords with no scope class: {', '.join(sorted(missing))}")
    if extra:
        raise SystemExit(
            f"gen_grammar: scope classes name words the front end does not know: {', '.join(sorted(extra))}"
        )


def build() -> dict[str, object]:
    _check_classes()
    generators = sorted(set(registry.PRIMITIVES) | set(registry.CLASSIC_DISPLACEMENTS))
    dis_names = sorted(registry.DISPLACEMENTS)
    dis_no_rotate = [d for d in dis_names if d != "rotate"]
    word_end = r"(?![\w.])"
    # A sign written directly before a digit, after a space or bracket, belongs to the number (classic).
    number = (
        r"(?:(?<=[\s(,])[+-](?=[0-9])|(?<![\w.])|(?<=\.\.))[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?(?![\w])"
    )
    generator = {"name": "support.class.generator.fdd", "match": rf"\b(?:{_alt(generators)}){word_end}"}
    keyword_rules = [
        {"name": scope, "match": rf"\b(?:{_alt(words)}){word_end}"} for scope, words in CLASSES.items()
    ]
    reserved = _alt(sorted(keywords.EXTENDED_KEYWORDS))
    shapes = _alt([s for v in registry.CURVE_SHAPES.values() for s in v])
    repo = {
        "comments": {
            "patterns": [
                {
                    "name": "comment.block.fdd",
                    "begin": r"\(\*",
                    "end": r"\*\)",
                    "beginCaptures": {"0": {"name": "punctuation.definition.comment.begin.fdd"}},
                    "endCaptures": {"0": {"name": "punctuation.definition.comment.end.fdd"}},
                },
                {
                    "name": "comment.line.number-sign.fdd",
                    "match": r"(#).*$",
                    "captures": {"1": {"name": "punctuation.definition.comment.fdd"}},
                },
            ]
        },
        "prose": {
            "name": "meta.prose.fdd",
            "begin": r"~",
            "end": r"(?=x)(?!x)",
            "beginCaptures": {"0": {"name": "keyword.control.end-of-scene.fdd"}},
            "contentName": "comment.block.prose.fdd",
        },
        "strings": {
            "patterns": [
                {
                    "name": "string.quoted.double.fdd",
                    "begin": '"',
                    "end": '"|$',
                    "beginCaptures": {"0": {"name": "punctuation.definition.string.begin.fdd"}},
                    "endCaptures": {"0": {"name": "punctuation.definition.string.end.fdd"}},
                    "patterns": [generator],
                },
            ]
        },
        "header": {
            "match": r"\b(FDDScript)(\.)(\w+)",
            "captures": {
                "1": {"name": "keyword.other.header.fdd"},
                "2": {"name": "punctuation.accessor.fdd"},
                "3": {"name": "entity.name.section.title.fdd"},
            },
        },
        "declarations": {
            "patterns": [
                {
                    "match": rf"\b({_alt(KINDS)})\s+((?!(?:{reserved}){word_end})[^\W\d]\w*)\b"
                    rf"(?:\s+({shapes})\b)?",
                    "captures": {
                        "1": {"name": "storage.type.kind.fdd"},
                        "2": {"name": "entity.name.object.fdd"},
                        "3": {"name": "support.type.curve-shape.fdd"},
                    },
                },
                {
                    "match": r"\b(let|displacement)\s+([^\W\d]\w*)\b",
                    "captures": {
                        "1": {"name": "keyword.declaration.fdd"},
                        "2": {"name": "entity.name.constant.fdd"},
                    },
                },
            ]
        },
        "displacements": {
            "patterns": [
                {
                    "match": rf"\b(d)\s+({_alt(dis_names)})\b(?=\s*\()",
                    "captures": {
                        "1": {"name": "keyword.other.item.fdd"},
                        "2": {"name": "support.function.displacement.fdd"},
                    },
                },
                {
                    "name": "support.function.displacement.fdd",
                    "match": rf"\b(?:{_alt(dis_no_rotate)})\b(?=\s*\()",
                },
                {"name": "support.function.displacement.fdd", "match": r"\brotate(?=\()"},
            ]
        },
        "textures": {
            "match": rf"\b(texture)\s+({_alt(list(registry.TEXTURES))})\b",
            "captures": {
                "1": {"name": "keyword.other.material.fdd"},
                "2": {"name": "support.constant.texture.fdd"},
            },
        },
        "words": {
            "patterns": [
                {"name": "constant.language.interpolation.fdd", "match": r"\bC[0-9]+\b"},
                {"name": "keyword.other.item.fdd", "match": r"\bt(?=\s*\()"},
                *keyword_rules,
                {"name": "constant.language.value.fdd", "match": r"\b(?:true|false|phong|wireframe)\b"},
                {
                    "name": "constant.language.builtin.fdd",
                    "match": rf"\b(?:{_alt(sorted(BUILTIN_CONSTANTS))})\b",
                },
                {
                    "name": "support.function.math.fdd",
                    "match": rf"\b(?:{_alt(sorted(FUNCTIONS))})\b(?=\s*\()",
                },
            ]
        },
        "numbers": {"name": "constant.numeric.fdd", "match": number},
        "operators": {
            "patterns": [
                {"name": "keyword.operator.range.fdd", "match": r"\.\."},
                {"name": "keyword.operator.assignment.fdd", "match": r"="},
                {"name": "keyword.operator.arithmetic.fdd", "match": r"[+\-*/^]"},
                {"name": "punctuation.separator.colon.fdd", "match": r":"},
                {"name": "punctuation.separator.comma.fdd", "match": r","},
                {"name": "punctuation.section.block.begin.fdd", "match": r"\{"},
                {"name": "punctuation.section.block.end.fdd", "match": r"\}"},
                {"name": "punctuation.section.parens.begin.fdd", "match": r"\("},
                {"name": "punctuation.section.parens.end.fdd", "match": r"\)"},
            ]
        },
    }
    order = ["comments", "prose", "strings", "header", "declarations", "displacements", "textures"]
    return {
        "$schema": "https://raw.githubusercontent.com/martinring/tmlanguage/master/tmlanguage.json",
        "name": "FDD",
        "scopeName": "source.fdd",
        "fileTypes": ["fdd"],
        "comment": "Generated by scripts/gen_grammar.py from fdd_lang's tables; do not edit.",
        "patterns": [{"include": f"#{k}"} for k in order]
        + [generator, {"include": "#words"}, {"include": "#numbers"}, {"include": "#operators"}],
        "repository": repo,
    }


def main(argv: list[str]) -> int:
    text = json.dumps(build(), indent=2, ensure_ascii=False) + "\n"
    if "--check" in argv:
        if not OUT.exists() or OUT.read_text(encoding="utf-8") != text:
            print(f"{OUT} is stale: run `npm run grammar:gen` (scripts/gen_grammar.py)", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
