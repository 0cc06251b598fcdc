"""`python -m fdd_lang.kinds_table`: the tables of kinds, parameters, displacements and textures.

Prints them (the markdown of `fdd_lang.kinds.markdown()`); with `--write` it puts them into
docs/language.md between its markers instead, and fills the grammar file's generated rules
(`parser.fill_grammar`). tests/test_kinds.py fails while either file and the kind table disagree.
"""

from __future__ import annotations

import sys
from pathlib import Path

from fdd_lang import kinds, parser

DOC = Path(__file__).resolve().parent.parent / "docs" / "language.md"
GRAMMAR = Path(__file__).resolve().parent / "grammars" / "fdd.lark"


def main(argv: list[str]) -> int:
    if argv == []:
        print(kinds.markdown(), end="")
        return 0
    if argv == ["--write"]:
        text = DOC.read_text(encoding="utf-8")
        DOC.write_text(kinds.with_table(text), encoding="utf-8")
        print(f"{DOC}: kinds table written")
        GRAMMAR.write_text(parser.fill_grammar(GRAMMAR.read_text(encoding="utf-8")), encoding="utf-8")
        print(f"{GRAMMAR}: object and parameter rules written")
        return 0
    print("usage: python -m fdd_lang.kinds_table [--write]", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
