"""What may be typed at a cursor: the grammar's view, for the language server's completion.

`expected_at(text, line, character)` feeds the tokens of the statement under the cursor (up to
the cursor, not the word being typed) to the LALR parser and asks which terminals it accepts.
Keywords come back as the words to type, punctuation as itself, and the value kinds as
placeholders (`<name>`, `<number>`, `<string>`, `<interpolation>`); the server adds object names,
constants, textures and generators for the placeholders it knows how to fill. In an object
statement only the parameter words of that kind are offered (the grammar accepts every kind's
words there; the kind table says which belong to this one). `kind_snippets()`, `generators()`,
`displacements()` and `textures()` give the rest of what completion offers, from the kind table.
"""

from __future__ import annotations

from fdd_lang import kinds
from fdd_lang.keywords import OBJECT_WORDS, STATEMENT_WORDS
from fdd_lang.lexer import COMMENT, NUMBER, WORD, normalize, scan_lines
from fdd_lang.parser import _PUNCT_TYPES, convert, lark_parser
from fdd_lang.statements import split, statement_tokens

_PLACEHOLDERS = {
    "NAME": "<name>",
    "NUMBER": "<number>",
    "STRING": "<string>",
    "DOTTED": "<generator>",
    "INTERP": "<interpolation>",
    "HEADER": "<header>",
}
_PUNCT = {v: k for k, v in _PUNCT_TYPES.items()} | {"DOTDOT": ".."}


def _spell(terminal: str) -> str | None:
    if terminal in _PLACEHOLDERS:
        return _PLACEHOLDERS[terminal]
    if terminal in _PUNCT:
        return _PUNCT[terminal]
    if terminal == "$END":
        return None
    return "NEW" if terminal == "NEW" else terminal.lower()


def expected_at(text: str, line: int, character: int) -> list[str]:
    """Sorted words and symbols the grammar accepts at (line, character) (0-based, code points)."""
    lines = normalize(text).split("\n")
    scans = scan_lines(lines)
    if not 0 <= line < len(scans):
        return sorted(STATEMENT_WORDS)
    if any(t.kind is COMMENT and t.col < character <= t.end for t in scans[line].tokens) or (
        scans[line].in_comment_after and not scans[line].tokens
    ):
        return []  # inside a comment
    sp = split(scans)
    cursor = (line, character)
    current = None
    for st in sp.statements:
        first = scans[st.line].tokens[st.index]
        if (st.line, first.col) < cursor:
            current = st
        else:
            break
    if current is None or current.junk:
        return sorted(STATEMENT_WORDS)
    before = []
    for rel, tok in statement_tokens(scans, current):
        ab = (current.line + rel, tok.end)
        if ab < cursor or (ab == cursor and tok.kind not in (WORD, NUMBER)):
            before.append((rel, tok))
    first = next((t for _, t in before if t.kind is not COMMENT), None)
    classic = first is not None and first.kind is WORD and first.text == "NEW"
    tokens, _, _ = convert(before, classic)
    ip = lark_parser().parse_interactive("")
    try:
        for tok in tokens:
            ip.feed_token(tok)
    except Exception:  # noqa: BLE001 - a broken prefix: nothing sensible to offer
        return []
    accepts = ip.accepts()
    out = {w for w in (_spell(t) for t in accepts) if w is not None}
    if "$END" in accepts:
        out |= STATEMENT_WORDS
    if first is not None and first.kind is WORD and first.text in OBJECT_WORDS:
        (kind,) = kinds.by_keyword(first.text)
        out -= set(kinds.param_words()) - set(kind.words())
    return sorted(out)


def kind_snippets() -> dict[str, str]:
    """Kind name -> an LSP snippet declaring an object of it (`sphere ${1:name} radius ${2:1}`)."""
    return {k.name: kinds.snippet(k) for k in kinds.KINDS.values()}


def generators() -> dict[str, str]:
    """Classic `NEW` generator -> a one-line description with its parameters, for `<generator>`."""
    return {g: f"{k.doc} ({' '.join(k.classic_names()) or 'no parameters'})"
            for g, k in kinds.generators().items()}


def displacements() -> dict[str, str]:
    """Displacement function or classic generator -> a signature line (`wheel(axis, frequency)`)."""
    out = {}
    for d in kinds.DISPLACEMENTS.values():
        sig = f"{d.name}({', '.join(p.name for p in d.params)})"
        out[d.name] = f"{sig}: {d.doc}"
        if d.generator:
            out[d.generator] = f"{' '.join(p.name for p in d.params)}: {d.doc}"
    return out


def textures() -> dict[str, str]:
    """Texture name -> its one-line doc."""
    return {t.name: t.doc for t in kinds.TEXTURES.values()}
