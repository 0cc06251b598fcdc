"""Inlay hints: parameter names in classic positional lists (`radius:`, `ta:`, `ax:` …) and each AT
state's world position at its start time (fdd_engine's evaluation; only for a scene without
errors, which is the only kind the engine evaluates). Both are switched by the settings
`fdd.inlayHints.parameterNames` and `fdd.inlayHints.positions`."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from lsprotocol import types

from fdd_lang.lexer import DOTTED, NUMBER, PUNCT, STRING, WORD
from fdd_lang.statements import statement_tokens
from fdd_lsp import vocabulary as V
from fdd_lsp.analysis import Analysis

if TYPE_CHECKING:
    from fdd_lsp.server import FddServer

Hint = tuple[int, int, str]  # (line, code-point column, label)


def _gen(text: str) -> str:
    return text[1:-1] if text.startswith('"') else text


def parameter_hints(a: Analysis, first: int, last: int) -> list[Hint]:
    """Names of the positional numbers of classic statements between lines first..last."""
    out: list[Hint] = []
    scans = a.scans
    for st in a.statements:
        if st.junk or st.end_line < first or st.line > last:
            continue
        toks = [(st.line + rel, t) for rel, t in statement_tokens(scans, st)]
        if not toks or toks[0][1].text != "NEW" or len(toks) < 2:
            continue
        gen = V.entry("generator", _gen(toks[1][1].text)) if toks[1][1].kind in (STRING, DOTTED) else None
        i = 2
        k = 0
        # the generator's parameters, up to `t`
        while i < len(toks) and not (toks[i][1].kind is WORD and toks[i][1].text == "t"):
            li, t = toks[i]
            if gen is not None and t.kind is NUMBER and k < len(gen.params):
                out.append((li, t.col, gen.params[k].name))
                k += 1
            elif t.kind is PUNCT and t.text == "(":
                k = len(gen.params) if gen is not None else k  # a parabola's point groups: no names
            i += 1
        # the states
        while i < len(toks):
            li, t = toks[i]
            if t.kind is PUNCT and t.text == "(":
                heads = [x for x in toks[i + 1 : i + 3] if x[1].kind is NUMBER]
                for (hl, ht), p in zip(heads, ("ta", "tb"), strict=False):
                    out.append((hl, ht.col, p))
                i += 1 + len(heads)
                continue
            if t.kind is WORD and t.text == "d" and i + 1 < len(toks):
                e = V.entry("classic-displacement", _gen(toks[i + 1][1].text))
                j = i + 2
                n = 0
                while e is not None and j < len(toks) and toks[j][1].kind is NUMBER and n < len(e.params):
                    out.append((toks[j][0], toks[j][1].col, e.params[n].name))
                    n += 1
                    j += 1
                i = j
                continue
            i += 1
    return [h for h in out if first <= h[0] <= last]


def position_hints(a: Analysis, first: int, last: int) -> list[Hint]:
    """`→ (x, y, z)` after each AT state between lines first..last: the object's world position at ta."""
    scene = a.scene
    if scene is None or not a.result.ok:
        return []
    want: dict[str, list] = {}
    for o in scene.objects:
        for st in o.track:
            sp = st.span
            if sp.file == a.path and first <= sp.end.line <= last:
                want.setdefault(o.name, []).append(st)
    if not want:
        return []
    from fdd_engine.time.scene import evaluate_objects  # the engine loads numpy kernels: only when needed

    times = np.array(sorted({st.ta for sts in want.values() for st in sts}), dtype=np.float64)
    names = list(want)
    fa = evaluate_objects(scene, names, times)
    out: list[Hint] = []
    for j, name in enumerate(names):
        for st in want[name]:
            k = int(np.searchsorted(times, st.ta))
            if not fa.exists[k, j]:
                continue
            x, y, z = fa.world[k, j][:3, 3]
            out.append((st.span.end.line, st.span.end.character, f"→ ({x:.3g}, {y:.3g}, {z:.3g})"))
    return out


def register(server: FddServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_INLAY_HINT, types.InlayHintOptions(resolve_provider=False))
    async def inlay_hints(ls: FddServer, params: types.InlayHintParams):
        a = await ls.scheduler.latest(params.text_document.uri)
        first, last = params.range.start.line, params.range.end.line
        s = ls.settings
        codec = ls.workspace.position_codec
        hints: list[types.InlayHint] = []

        def put(h: Hint, kind: types.InlayHintKind, pad_left: bool) -> None:
            line = a.lines[h[0]]
            col = codec.client_num_units(line[: h[1]])
            label = h[2] + (":" if kind is types.InlayHintKind.Parameter else "")
            hints.append(
                types.InlayHint(
                    types.Position(h[0], col),
                    label,
                    kind=kind,
                    padding_left=pad_left,
                    padding_right=not pad_left,
                )
            )

        if s.inlay_parameter_names:
            for h in parameter_hints(a, first, last):
                put(h, types.InlayHintKind.Parameter, False)
        if s.inlay_positions:
            try:
                pos = position_hints(a, first, last)
            except Exception as exc:  # noqa: BLE001 - logged; the parameter names still help
                ls.log_error("world positions for inlay hints", exc)
                pos = []
            for h in pos:
                put(h, types.InlayHintKind.Type, True)
        hints.sort(key=lambda h: (h.position.line, h.position.character))
        return hints
