"""Completion support: what the grammar accepts at a cursor."""

from __future__ import annotations

from fdd_lang import complete, kinds
from fdd_lang.complete import expected_at

BALL = "sphere ball radius 1 {\n  track {\n    at 0: p (1, 2, 3) \n  }\n}\n"


def test_an_empty_file_offers_the_statement_keywords():
    words = expected_at("", 0, 0)
    assert {"NEW", "sphere", "let", "scene", "cut"} <= set(words) and "radius" not in words


def test_object_header_offers_its_parameters_and_a_body():
    words = expected_at(BALL, 0, 12)
    assert {"radius", "in", "{", "at", "rotate"} <= set(words)
    assert "height" not in words and "intensity" not in words  # parameters of other kinds


def test_each_object_kind_is_offered_its_own_parameter_words():
    for kind in kinds.KINDS.values():
        if kind.curve:
            continue
        words = set(expected_at(f"{kind.keyword} x ", 0, len(kind.keyword) + 3))
        others = set(kinds.param_words()) - set(kind.words())
        assert set(kind.words()) <= words and not (others & words), kind.name


def test_completion_data_comes_from_the_kind_table():
    assert complete.kind_snippets()["cylinder"] == "cylinder ${1:name} radius ${2:1} height ${3:1}"
    assert "radius" in complete.generators()["FDDObj.ReadSphere"]
    d = complete.displacements()
    assert d["wheel"].startswith("wheel(axis, frequency)") and "FDDDis.NewSalto" in d
    assert set(complete.textures()) == set(kinds.TEXTURES)


def test_inside_a_state_the_items_are_offered():
    words = expected_at(BALL, 2, 10)
    assert {"p", "l", "d", "va", "vb", "<interpolation>", "at", "}"} <= set(words)
    assert "sphere" not in words


def test_classic_states_offer_classic_items():
    assert expected_at('NEW "FDDObj.ReadSphere" 1 t( 0 0 ', 0, 33) == ["<interpolation>"]
    assert expected_at('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 ', 0, 36) == [")", "d", "l", "p", "va", "vb"]


def test_the_word_being_typed_is_not_part_of_the_prefix():
    text = "sphere a { surface { at 0: texture ches"
    assert expected_at(text, 0, len(text)) == ["<name>"]


def test_inside_a_comment_nothing_is_offered():
    assert expected_at("sphere a # radius", 0, 14) == []
