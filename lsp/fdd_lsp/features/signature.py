"""Signature help: the parameters of a displacement call (`d wheel((0, 0, 1), 2)`, classic
`d "FDDDis.NewWheel" 0 0 1 2`), of a classic generator (`NEW "FDDObj.ReadCylinder" 1 2`) and of a
classic state head (`( ta tb C1 …`), with the parameter at the cursor active."""

from __future__ import annotations

from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lang.lexer import DOTTED, NUMBER, PUNCT, STRING, WORD, LineTok, normalize
from fdd_lang.span import Pos
from fdd_lsp import vocabulary as V
from fdd_lsp.cursor import cursor_at
from fdd_lsp.positions import from_client_position

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer


def _gen(tok: LineTok) -> str:
    return tok.text[1:-1] if tok.kind is STRING else tok.text


def _signature(
    label: str, e: V.Entry | None, params: tuple[V.Param, ...], sep: str
) -> types.SignatureInformation:
    names = sep.join(p.name for p in params)
    return types.SignatureInformation(
        f"{label}({names})" if sep == ", " else f"{label} {names}",
        documentation=e.doc if e is not None else None,
        parameters=[types.ParameterInformation(p.name, documentation=p.doc) for p in params],
    )


def signature_at(lines: list[str], pos: Pos) -> tuple[types.SignatureInformation, int] | None:
    """The signature around `pos` and the index of the active parameter, or None."""
    cur = cursor_at(lines, pos)
    toks = [t for _, t in cur.before]
    if cur.word:
        toks = toks + [LineTok(WORD, cur.word, pos.character - len(cur.word), pos.character)]
    if not toks:
        return None
    classic = toks[0].text == "NEW"
    # the innermost unclosed bracket
    depth = 0
    open_at = -1
    for i in range(len(toks) - 1, -1, -1):
        t = toks[i]
        if t.kind is PUNCT and t.text in ")}":
            depth += 1
        elif t.kind is PUNCT and t.text in "({":
            if depth == 0:
                open_at = i
                break
            depth -= 1
    if not classic:
        if open_at >= 1 and toks[open_at].text == "(":
            name = toks[open_at - 1]
            e = V.entry("displacement", name.text)
            if e is not None:  # after `d`, or a term of a `displacement NAME = …`
                commas = 0
                d = 0
                for t in toks[open_at + 1 :]:
                    if t.kind is PUNCT and t.text in "({":
                        d += 1
                    elif t.kind is PUNCT and t.text in ")}":
                        d -= 1
                    elif t.kind is PUNCT and t.text == "," and d == 0:
                        commas += 1
                return _signature(e.word, e, e.params, ", "), min(commas, len(e.params) - 1)
        return None
    # classic: a displacement's numbers, a generator's parameters, or a state head
    for i in range(len(toks) - 1, 0, -1):
        t = toks[i]
        if t.kind in (STRING, DOTTED) and toks[i - 1].text == "d":
            e = V.entry("classic-displacement", _gen(t))
            if e is None:
                return None
            n = sum(1 for x in toks[i + 1 :] if x.kind is NUMBER)
            if any(x.kind is not NUMBER and x.text != "-" for x in toks[i + 1 :]):
                return None
            return _signature(f'd "{e.word}"', e, e.params, " "), min(n, len(e.params) - 1)
    if open_at >= 0 and any(t.text == "t" and t.kind is WORD for t in toks[:open_at]):
        after = toks[open_at + 1 :]
        if len(after) <= 2 and all(x.kind is NUMBER for x in after):
            return _signature("(", None, V.CLASSIC_STATE_PARAMS, " "), len(after)
        return None
    if len(toks) >= 2 and toks[1].kind in (STRING, DOTTED) and not any(t.text == "t" for t in toks[2:]):
        e = V.entry("generator", _gen(toks[1]))
        if e is None or not e.params:
            return None
        n = sum(1 for x in toks[2:] if x.kind is NUMBER)
        return _signature(f'NEW "{e.word}"', e, e.params, " "), min(n, len(e.params) - 1)
    return None


def register(server: FddServer) -> None:
    @server.feature(
        types.TEXT_DOCUMENT_SIGNATURE_HELP,
        types.SignatureHelpOptions(trigger_characters=["(", ",", " "]),
    )
    def signature_help(ls: FddServer, params: types.SignatureHelpParams):
        doc = ls.workspace.get_text_document(params.text_document.uri)
        lines = normalize(doc.source).split("\n")
        pos = from_client_position(lines, params.position, ls.workspace.position_codec)
        got = signature_at(lines, pos)
        if got is None:
            return None
        sig, active = got
        return types.SignatureHelp([sig], active_signature=0, active_parameter=active)
