"""Completion from the grammar (`fdd_lang.complete.expected_at`), filled with what fits the place,
and `completionItem/resolve` with documentation.

The grammar says which terminals may come next; the words before the cursor say which names fit
a `<name>`: objects after `in`, `p` and `l` (never the object itself nor one that depends on it,
which would be a cycle), cameras only in a cut, displacements after `d`, textures after
`texture`, constants and functions in expressions, nothing where a new name is declared.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from lsprotocol import types

from fdd_lang import graph, ir
from fdd_lang.complete import expected_at
from fdd_lang.lexer import normalize
from fdd_lang.span import Pos
from fdd_lsp import vocabulary as V
from fdd_lsp.analysis import Analysis
from fdd_lsp.cursor import Cursor, cursor_at
from fdd_lsp.positions import from_client_position

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer

K = types.CompletionItemKind
_DECLARES = frozenset({"sphere", "cylinder", "plane", "light", "camera", "key", "let", "displacement",
                       "curve", "chain"})
_OBJECT_SNIPPETS = {
    "sphere": (
        "sphere ${1:name} radius ${2:1} {\n  track {\n    at ${3:0}: p (${4:0}, ${5:0}, ${6:0})\n  }\n}"
    ),
    "cylinder": "cylinder ${1:name} radius ${2:1} height ${3:1}",
    "plane": "plane ${1:name} size ${2:2} ${3:2}",
    "light": "light ${1:name} at (${2:0}, ${3:-5}, ${4:5})",
    "camera": "camera ${1:name} distance ${2:1} at (${3:0}, ${4:-8}, ${5:2})",
    "key": "key ${1:name} at (${2:0}, ${3:0}, ${4:0})",
}


def _placeholder(i: int, p: V.Param) -> str:
    return f"${{{i}:({p.name})}}" if p.vector else f"${{{i}:{p.name}}}"


def displacement_snippet(e: V.Entry) -> str:
    if e.category == "classic-displacement":
        return f'"{e.word}" ' + " ".join(f"${{{i}:{p.name}}}" for i, p in enumerate(e.params, 1))
    return f"{e.word}(" + ", ".join(_placeholder(i, p) for i, p in enumerate(e.params, 1)) + ")"


def generator_snippet(e: V.Entry) -> str:
    params = " ".join(f"${{{i}:{p.name}}}" for i, p in enumerate(e.params, 1))
    n = len(e.params)
    head = f'"{e.word}"' + (f" {params}" if params else "")
    return f"{head} t( ${{{n + 1}:0}} ${{{n + 2}:0}} C1 p ${{{n + 3}:0}} ${{{n + 4}:0}} ${{{n + 5}:0}} )"


def _item(label: str, kind: K, *, detail: str | None = None, snippet: str | None = None,
          data: dict | None = None, sort: str | None = None) -> types.CompletionItem:
    return types.CompletionItem(
        label,
        kind=kind,
        detail=detail,
        insert_text=snippet,
        insert_text_format=types.InsertTextFormat.Snippet if snippet is not None else None,
        data=data,
        sort_text=sort,
    )


def _self_object(a: Analysis | None, cur: Cursor) -> ir.Object | None:
    """The object whose statement the cursor is in (in the last analysis)."""
    if a is None or a.scene is None:
        return None
    for o in a.scene.objects:
        s = o.span
        if s.file == a.path and s.start.line == cur.start_line:
            return o
    return None


def _objects(a: Analysis | None, cur: Cursor, cameras_only: bool = False) -> list[types.CompletionItem]:
    if a is None or a.scene is None:
        return []
    me = _self_object(a, cur)
    banned = graph.transitive_dependents(a.scene, [me.name]) if me is not None else set()
    out = []
    seen: set[str] = set()
    for o in a.scene.objects:
        if o.name in banned or o.name in seen or (cameras_only and o.kind != "camera"):
            continue
        seen.add(o.name)
        out.append(_item(o.name, K.Variable, detail=o.kind, data={"category": "object", "word": o.name}))
    return out


def _constants(a: Analysis | None) -> list[types.CompletionItem]:
    out = [_item(c, K.Constant, detail="built-in constant") for c in V.BUILTIN_CONSTANTS]
    if a is not None:
        for name in sorted(a.index.names("constant")):
            out.append(_item(name, K.Constant, detail="let", data={"category": "constant", "word": name}))
    return out


def _functions(snippets: bool) -> list[types.CompletionItem]:
    return [
        _item(f, K.Function, detail="function", snippet=f"{f}($1)" if snippets else None,
              data={"category": "function", "word": f})
        for f in V.FUNCTION_NAMES
    ]


def _files(a: Analysis | None, exts: tuple[str, ...]) -> list[types.CompletionItem]:
    if a is None or a.path.startswith("<"):
        return []
    base = os.path.dirname(a.path)
    try:
        names = sorted(os.listdir(base))
    except OSError:
        return []
    return [
        _item(f'"{n}"', K.File, detail="file")
        for n in names
        if n.lower().endswith(exts) and os.path.join(base, n) != a.path
    ]


def complete(
    text_lines: list[str], pos: Pos, a: Analysis | None, snippets: bool = True
) -> list[types.CompletionItem]:
    """The completion items at `pos` of the current text (names from the analysis `a`)."""
    cur = cursor_at(text_lines, pos)
    expected = expected_at(cur.window_text(), pos.line - cur.start_line, pos.character)
    prev = cur.prev.text if cur.prev is not None else None
    out: list[types.CompletionItem] = []
    words = [w for w in expected if not w.startswith("<") and w[0].isalpha()]
    statement_start = "NEW" in expected and "sphere" in expected
    for w in words:
        if statement_start and snippets and w in _OBJECT_SNIPPETS:
            out.append(_item(w, K.Snippet, detail=f"{w} statement", snippet=_OBJECT_SNIPPETS[w],
                             data={"category": "kind", "word": w}))
        elif w == "rotate" and prev == "d":
            e = V.entry("displacement", "rotate")
            assert e is not None
            out.append(_item("rotate", K.Function, detail="displacement",
                             snippet=displacement_snippet(e) if snippets else None,
                             data={"category": "displacement", "word": "rotate"}))
        else:
            out.append(_item(w, K.Keyword, data={"category": "keyword", "word": w}))
    if "<interpolation>" in expected:
        out.extend(_item(i, K.EnumMember, detail="interpolation") for i in V.INTERPOLATIONS)
    if "<generator>" in expected or ("<string>" in expected and prev in ("NEW", "d")):
        if prev == "NEW":
            for e in V.entries("generator"):
                out.append(_item(e.word, K.Class, detail=f"classic {e.kind}",
                                 snippet=generator_snippet(e) if snippets else None,
                                 data={"category": "generator", "word": e.word}))
        elif prev == "d":
            for e in V.entries("classic-displacement"):
                out.append(_item(e.word, K.Function, detail="classic displacement",
                                 snippet=displacement_snippet(e) if snippets else None,
                                 data={"category": "classic-displacement", "word": e.word}))
    if "<string>" in expected:
        if prev == "include":
            out.extend(_files(a, (".fdd",)))
        elif prev == "picture":
            out.extend(_files(a, (".png", ".jpg", ".jpeg", ".exr", ".tif", ".tiff")))
    if "<name>" in expected:
        out.extend(_names(cur, prev, a, snippets))
    return out


def _names(cur: Cursor, prev: str | None, a: Analysis | None, snippets: bool) -> list[types.CompletionItem]:
    if prev in _DECLARES or (prev is not None and cur.prev_text(2) in ("curve", "chain")):
        return []  # a new name is declared here
    if prev in ("in", "l"):
        return _objects(a, cur)
    if prev == "d":
        out = []
        for e in V.entries("displacement"):
            if e.word != "rotate":  # a keyword: offered with the keywords
                out.append(_item(e.word, K.Function, detail="displacement",
                                 snippet=displacement_snippet(e) if snippets else None,
                                 data={"category": "displacement", "word": e.word}))
        if a is not None:
            out.extend(_item(n, K.Function, detail="named displacement",
                             data={"category": "displacement", "word": n})
                       for n in sorted(a.index.names("displacement")))
        return out
    if prev == "texture":
        return [_item(t, K.EnumMember, detail="texture", data={"category": "texture", "word": t})
                for t in V.TEXTURES]
    if prev in ("cyclic",):
        return [_item(w, K.EnumMember) for w in ("true", "false")]
    if prev in ("shading",):
        return [_item(w, K.EnumMember) for w in ("phong", "wireframe")]
    if cur.first == "cut" and len(cur.before) >= 2 and prev not in ("+", "-", "*", "/", "^", "("):
        return _objects(a, cur, cameras_only=True)
    if prev == "p":
        return _objects(a, cur) + _constants(a)
    if cur.first == "NEW":
        return _objects(a, cur)  # classic `p NAME`, `l NAME`
    return _constants(a) + _functions(snippets)


def documentation(data: dict | None, a: Analysis | None) -> str | None:
    """The Markdown documentation of a completion item, from its `data`."""
    if not data:
        return None
    cat, word = data.get("category"), data.get("word")
    if cat in ("object", "constant", "displacement") and a is not None:
        for s in a.index.symbols.values():
            if s.category == cat and s.name == word:
                return f"**{word}** — {s.detail}"
        if cat != "displacement":
            return None
    if cat == "keyword":
        return None
    e = V.entry(cat, word)  # type: ignore[arg-type]
    if e is None:
        return None
    lines = [f"**{e.word}** — {e.doc}"]
    if e.params:
        lines.append("")
        lines.extend(f"- `{p.name}`{' (x, y, z)' if p.vector else ''}: {p.doc}" for p in e.params)
    return "\n".join(lines)


def register(server: FddServer) -> None:
    @server.feature(
        types.TEXT_DOCUMENT_COMPLETION,
        types.CompletionOptions(trigger_characters=[" ", '"', "("], resolve_provider=True),
    )
    async def completion(ls: FddServer, params: types.CompletionParams):
        uri = params.text_document.uri
        doc = ls.workspace.get_text_document(uri)
        a = ls.documents.analysis(uri) or await ls.scheduler.latest(uri)
        lines = normalize(doc.source).split("\n")
        pos = from_client_position(lines, params.position, ls.workspace.position_codec)
        td = ls.client_capabilities.text_document
        snippets = bool(
            td and td.completion and td.completion.completion_item
            and td.completion.completion_item.snippet_support
        )
        items = complete(lines, pos, a, snippets)
        for it in items:
            if it.data is not None:
                it.data["uri"] = uri  # for resolve: names are looked up in this document's analysis
        return types.CompletionList(is_incomplete=False, items=items)

    @server.feature(types.COMPLETION_ITEM_RESOLVE)
    def resolve(ls: FddServer, item: types.CompletionItem) -> types.CompletionItem:
        data = item.data if isinstance(item.data, dict) else None
        a = ls.documents.analysis(data["uri"]) if data and "uri" in data else None
        doc = documentation(data, a)
        if doc is not None:
            td = ls.client_capabilities.text_document
            ci = td.completion.completion_item if td and td.completion else None
            md = ci is not None and types.MarkupKind.Markdown in (ci.documentation_format or [])
            item.documentation = types.MarkupContent(types.MarkupKind.Markdown, doc) if md else doc
        return item
