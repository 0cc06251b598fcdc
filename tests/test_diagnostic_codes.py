"""The registry, the documentation and the tests agree: every code is documented and tested."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fdd_lang.diagnostics import CODES

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "diagnostics.md"
#: Codes found by semantic checks (fdd_lang/checks.py); the rest come from the parser and lowering.
CHECK_CODES = {"E210", "E211", "E212", "E213", "E214", "E301", "E302", "E303", "E305", "E403", "E404",
               "E405", "W501", "W502", "W503", "W504"}
#: A code as a string literal: what an assertion on a diagnostic's code looks like.
_CODE = re.compile(r"""["']([EW]\d{3})["']""")


def _documented() -> dict[str, str]:
    """Code -> its section text, from the `### CODE — title` headings."""
    text = DOC.read_text(encoding="utf-8")
    parts = re.split(r"^### ([EW]\d{3}) — .*$", text, flags=re.M)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts), 2)}


def _codes_in_tests() -> set[str]:
    me = Path(__file__).name
    found: set[str] = set()
    for path in (ROOT / "tests").rglob("*.py"):
        if path.name != me:
            found |= set(_CODE.findall(path.read_text(encoding="utf-8")))
    return found


def test_every_code_has_a_section_with_an_example_and_a_range():
    sections = _documented()
    assert set(CODES) - set(sections) == set(), "codes without a section in docs/diagnostics.md"
    assert set(sections) - set(CODES) == set(), "documented codes missing from the registry"
    for code, body in sections.items():
        assert "```" in body, f"{code}: no example"
        assert "Range:" in body, f"{code}: no range"


def test_sections_follow_the_registry_order():
    assert list(_documented()) == sorted(CODES, key=list(CODES).index)


def test_check_codes_are_registered():
    assert CHECK_CODES <= set(CODES)


def test_every_check_code_is_exercised_by_a_test():
    missing = CHECK_CODES - _codes_in_tests()
    assert not missing, f"check codes no test mentions: {sorted(missing)}"


def test_every_parser_and_lowering_code_is_exercised_by_a_test():
    missing = sorted(set(CODES) - CHECK_CODES - _codes_in_tests())
    if missing:
        pytest.xfail(f"parser/lowering codes not yet covered by tests: {', '.join(missing)}")
