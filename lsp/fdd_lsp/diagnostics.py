"""fdd_lang diagnostics as LSP diagnostics: codes, ranges in the negotiated encoding, related
information, and a `codeDescription` link to the code's section of docs/diagnostics.md.

A diagnostic in an included file is shown on the `include` statement that brings it in (the
editor cannot mark a file it did not ask about), with the included places as related information;
the included file, when open, gets its own diagnostics too.
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from pathlib import Path

from lsprotocol import types
from pygls.workspace.position_codec import PositionCodec

from fdd_lang import syntax as S
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.lexer import normalize
from fdd_lang.span import Pos, Span
from fdd_lsp.analysis import Analysis, path_to_uri
from fdd_lsp.positions import span_to_range

SOURCE = "fdd"
_SEVERITY = {
    Severity.ERROR: types.DiagnosticSeverity.Error,
    Severity.WARNING: types.DiagnosticSeverity.Warning,
    Severity.INFO: types.DiagnosticSeverity.Information,
    Severity.HINT: types.DiagnosticSeverity.Hint,
}
#: docs/diagnostics.md of this checkout (the page every code links to)
DOCS_PAGE = Path(__file__).resolve().parents[2] / "docs" / "diagnostics.md"
_HEADING = re.compile(r"^### ([EW][0-9]{3}) (.*)$", re.M)


def _slug(heading: str) -> str:
    """The anchor GitHub and VS Code's Markdown preview give a heading."""
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


@lru_cache(maxsize=1)
def code_links() -> dict[str, str]:
    """Code -> URL of its section in docs/diagnostics.md (empty when the page is not installed)."""
    if not DOCS_PAGE.is_file():
        return {}
    base = DOCS_PAGE.as_uri()
    text = DOCS_PAGE.read_text(encoding="utf-8")
    return {m.group(1): f"{base}#{_slug(m.group(1) + ' ' + m.group(2))}" for m in _HEADING.finditer(text)}


def _lines_of(path: str, analysis: Analysis, open_texts: dict[str, tuple[int | None, str]]) -> list[str]:
    if path == analysis.path:
        return analysis.lines
    got = open_texts.get(path)
    if got is not None:
        return normalize(got[1]).split("\n")
    try:
        with open(path, encoding="utf-8") as f:
            return normalize(f.read()).split("\n")
    except (OSError, UnicodeDecodeError):
        return []


def _location(span: Span, analysis: Analysis, codec: PositionCodec, texts: dict) -> types.Location:
    lines = _lines_of(span.file, analysis, texts)
    return types.Location(path_to_uri(span.file), span_to_range(lines, span, codec))


def include_sites(analysis: Analysis) -> dict[str, Span]:
    """Every file reached through the document's includes -> the span of the top-level include
    statement (its path) that brings it in."""
    out: dict[str, Span] = {}
    src = analysis.source
    if src is None:
        return out
    for unit in src.units:
        node = unit.node
        if type(node) is not S.Include:
            continue
        r = node.path_span  # type: ignore[union-attr]
        site = Span(src.file, Pos(r[0] + unit.line, r[1]), Pos(r[2] + unit.line, r[3]))
        first = os.path.normpath(os.path.join(src.base_dir, node.path))  # type: ignore[union-attr]
        todo = [first]
        while todo:
            p = todo.pop()
            if p in out or p not in analysis.included:
                continue
            out[p] = site
            inc = analysis.included[p]
            for u in inc.units:
                if type(u.node) is S.Include:
                    todo.append(os.path.normpath(os.path.join(inc.base_dir, u.node.path)))  # type: ignore[union-attr]
    return out


def to_lsp(
    analysis: Analysis, codec: PositionCodec, open_texts: dict[str, tuple[int | None, str]] | None = None
) -> list[types.Diagnostic]:
    """The LSP diagnostics of one analysed document version."""
    texts = open_texts or {}
    if analysis.too_large:
        return [
            types.Diagnostic(
                types.Range(types.Position(0, 0), types.Position(0, 0)),
                f"not analysed: the document has {len(analysis.text)} characters, more than the "
                "fdd.maxFileSize setting allows",
                severity=types.DiagnosticSeverity.Information,
                source=SOURCE,
            )
        ]
    links = code_links()
    lines = analysis.lines if analysis.result.diagnostics else []  # splitting costs ~1 ms at 10,000 lines
    out: list[types.Diagnostic] = []
    elsewhere: dict[Span, list[Diagnostic]] = {}
    sites: dict[str, Span] | None = None
    for d in analysis.result.diagnostics:
        if d.span.file != analysis.path:
            if sites is None:
                sites = include_sites(analysis)
            site = sites.get(d.span.file)
            if site is None:
                continue  # not reached through an include of this document (cannot happen today)
            elsewhere.setdefault(site, []).append(d)
            continue
        out.append(_one(d, span_to_range(lines, d.span, codec), analysis, codec, texts, links))
    for site, ds in elsewhere.items():
        errors = [d for d in ds if d.is_error]
        first = (errors or ds)[0]
        n = len(ds)
        msg = (
            f"{n} problem{'s' if n != 1 else ''} in the included file "
            f"{os.path.basename(first.span.file)}: {first.code} {first.message}"
        )
        related = [
            types.DiagnosticRelatedInformation(
                _location(d.span, analysis, codec, texts), f"{d.code} {d.message}"
            )
            for d in ds
        ]
        out.append(
            types.Diagnostic(
                span_to_range(lines, site, codec),
                msg,
                severity=_SEVERITY[first.severity],
                code=first.code,
                code_description=_description(first.code, links),
                source=SOURCE,
                related_information=related,
            )
        )
    return out


def _description(code: str, links: dict[str, str]) -> types.CodeDescription | None:
    href = links.get(code)
    return types.CodeDescription(href) if href is not None else None


def _one(
    d: Diagnostic,
    rng: types.Range,
    analysis: Analysis,
    codec: PositionCodec,
    texts: dict,
    links: dict[str, str],
) -> types.Diagnostic:
    related = [
        types.DiagnosticRelatedInformation(_location(span, analysis, codec, texts), what)
        for span, what in d.related
        if span.file
    ]
    return types.Diagnostic(
        rng,
        d.message,
        severity=_SEVERITY[d.severity],
        code=d.code,
        code_description=_description(d.code, links),
        source=SOURCE,
        related_information=related or None,
    )

