"""The registry, the documentation and the tests agree: every code is documented, tested, and its example
in docs/diagnostics.md really gives it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fdd_lang import compile_file
from fdd_lang.diagnostics import CODES

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "diagnostics.md"
#: Codes found by semantic checks (fdd_lang/checks.py); the rest come from the parser and lowering.
CHECK_CODES = {"E207", "E208", "E209", "E210", "E211", "E212", "E213", "E214", "E301", "E302", "E303",
               "E305", "E307", "E403", "E404", "E405", "W501", "W502", "W503", "W504"}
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
    assert not missing, f"parser/lowering codes no test mentions: {missing}"


def _example_files(block: str) -> dict[str, str]:
    """A section's example as files: `# NAME.fdd` lines start a file (multi-file examples)."""
    files: dict[str, list[str]] = {}
    current = "scene.fdd"
    for line in block.splitlines():
        m = re.fullmatch(r"# (\S+\.fdd)", line.strip())
        if m:
            current = m.group(1)
            files[current] = []
        else:
            files.setdefault(current, []).append(line)
    return {name: "\n".join(lines) + "\n" for name, lines in files.items()}


@pytest.mark.parametrize("code", list(CODES))
def test_every_documented_example_gives_its_code(code, tmp_path):
    """The example of each section, compiled as a file, reports that section's code."""
    body = _documented()[code]
    block = re.search(r"```[a-z]*\n(.*?)```", body, re.S)
    assert block is not None, f"{code}: no example"
    files = _example_files(block.group(1))
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    result = compile_file(tmp_path / next(iter(files)))
    assert code in {d.code for d in result.diagnostics}, (
        f"{code}: the example in docs/diagnostics.md gives {[d.code for d in result.diagnostics]}"
    )
