"""The language server's logic as plain functions (no server): the name index, names, settings,
formatting edits, semantic-token deltas, signature help, selection ranges, diagnostics links."""

from __future__ import annotations

import random

import pytest
from fdd_lsp.analysis import DocumentStore
from fdd_lsp.diagnostics import code_links
from fdd_lsp.features.actions import _overlaps, actions
from fdd_lsp.features.completion import complete
from fdd_lsp.features.formatting import apply_edits, format_edits
from fdd_lsp.features.inlay import parameter_hints
from fdd_lsp.features.navigation import RenameRefused, check_rename, rename_edits
from fdd_lsp.features.outline import selection_chain
from fdd_lsp.features.semantic import delta
from fdd_lsp.features.signature import signature_at
from fdd_lsp.settings import Settings
from fdd_lsp.vocabulary import valid_name

from fdd_lang.diagnostics import CODES
from fdd_lang.fmt import format_text
from fdd_lang.span import Pos


def _analysis(text: str, name: str = "/tmp/unit.fdd"):
    return DocumentStore().update("file://" + name, text, 1)


def test_constant_uses_bind_to_the_latest_let():
    a = _analysis("let x = 1\nsphere a radius x\nlet x = x + 1\nsphere b radius x\n")
    idx = a.index
    first = [o.span.start.line for o in idx.of(("constant", "x", 1))]
    second = [o.span.start.line for o in idx.of(("constant", "x", 2))]
    assert first == [0, 1, 2] and second == [2, 3]  # `x + 1` uses the first x
    edits = rename_edits(idx, a.path, Pos(3, 16), "y")
    assert sorted((s.start.line, s.start.character) for s in edits[a.path]) == [(2, 4), (3, 16)]


def test_rename_refusals():
    a = _analysis('sphere ball radius 1\nNEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p ball )\n')
    idx = a.index
    for bad in ("sphere", "pi", "C1", "1x", "sphere_1"):
        with pytest.raises(RenameRefused):
            check_rename(idx, a.path, Pos(0, 8), bad)
    with pytest.raises(RenameRefused, match="automatic"):
        check_rename(idx, a.path, Pos(1, 5))
    assert valid_name("ball2") is None and valid_name("track") is not None


def test_settings_from_json():
    s = Settings.from_json({"hover": {"pathSize": [100, 50]}, "inlayHints": {"positions": False}})
    assert s.hover_path_size == (100, 50) and not s.inlay_positions and s.inlay_parameter_names
    bad_values = (
        {"maxFileSize": -1},
        {"hover": {"timelineSize": [1, 2, 3]}},
        {"inlayHints": {"positions": 2}},
    )
    for bad in bad_values:
        with pytest.raises(ValueError):
            Settings.from_json(bad)


@pytest.mark.parametrize("seed", range(6))
def test_format_edits_give_the_formatters_text(seed: int):
    rng = random.Random(seed)
    parts = ["sphere  a radius 1 {track{at 0: p (0,0,1)}}", "# note", "", "light   l2 at (0,0,5)",
             "let  r=2", 'NEW "FDDObj.ReadSphere"  1 t( 0 0 C1 )', "key k"]
    text = "\n".join(rng.choice(parts) for _ in range(rng.randint(1, 12))) + rng.choice(["", "\n", "\n\n"])
    assert apply_edits(text, format_edits(text)) == format_text(text)[0]


def test_semantic_delta_is_one_edit():
    rng = random.Random(3)
    for _ in range(50):
        old = [rng.randint(0, 5) for _ in range(5 * rng.randint(0, 8))]
        new = list(old)
        k = 5 * rng.randint(0, len(old) // 5)
        new[k:k] = [rng.randint(0, 5) for _ in range(5 * rng.randint(0, 3))]
        e = delta(old, new)
        if e is None:
            assert old == new
            continue
        assert e.start % 5 == 0 and e.delete_count % 5 == 0
        assert old[: e.start] + e.data + old[e.start + e.delete_count :] == new


def test_signature_and_parameter_hints():
    line = 'NEW "FDDObj.ReadCylinder" 1 2 t( 0 1 C1 d "FDDDis.NewSalto" 1 0 0 2 )'
    sig, active = signature_at([line[:28]], Pos(0, 28))
    assert sig.label == 'NEW "FDDObj.ReadCylinder" radius height' and active == 1
    a = _analysis(line + "\n")
    names = [h[2] for h in parameter_hints(a, 0, 0)]
    assert names == ["radius", "height", "ta", "tb", "ax", "ay", "az", "turns"]


def test_completion_never_offers_a_cycle():
    text = "key k1 at (0, 0, 1)\nsphere a radius 1 { track { at 0: p k1 } }\nsphere b radius 1 in a\n"
    a = _analysis(text)
    # k1 is being given a parent: not a (positioned by k1) nor b (a child of a)
    lines = ["key k1 in ", *text.split("\n")[1:]]
    labels = [i.label for i in complete(lines, Pos(0, 10), a)]
    assert "a" not in labels and "b" not in labels and "k1" not in labels


def test_selection_chain_nests():
    a = _analysis("sphere a radius 1 { track { at 0: p (0, 0, 1) } }\n")
    chain = selection_chain(a, Pos(0, 38))
    for inner, outer in zip(chain, chain[1:], strict=False):
        assert outer[0] <= inner[0] and inner[1] <= outer[1] and inner != outer


def test_overlap_rule_matches_the_checker():
    assert _overlaps([(0, 2), (1, 3)]) and _overlaps([(0, 0), (0, 1)]) and not _overlaps([(0, 1), (1, 2)])
    a = _analysis("sphere a radius 1 { track { at 0 .. 2: p (0, 0, 1) at 1 .. 3: p (1, 0, 1) } }\n"
                  "light l1 at (0, 0, 5)\n")
    moves = [x for x in actions(a, 0, 0) if x.title.startswith("Move")]
    assert [t for _, t in moves[0].edits] == ["2 .. 4"]


def test_every_code_links_to_its_section():
    links = code_links()
    assert set(CODES) <= set(links)
    assert links["E101"].endswith("diagnostics.md#e101--unexpected-token")


def test_a_document_over_the_size_limit_is_not_analysed():
    from fdd_lsp.diagnostics import to_lsp
    from pygls.workspace.position_codec import PositionCodec

    a = DocumentStore().update("file:///tmp/big.fdd", "sphere a radius 1\n" * 10, 1, max_size=50)
    assert a.too_large and a.scene is None
    (d,) = to_lsp(a, PositionCodec())
    assert "maxFileSize" in d.message and d.range.start.line == 0
