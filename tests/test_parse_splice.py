"""The document parser splices an edit into the last version: what it gives equals a parse from scratch.

`DocumentParser.parse` takes the statements before and after an edited region over from the last
version (those after it moved by the lines the edit added or removed) and scans, splits and parses
only the region. These tests edit texts that stress where the region must start and stop (comments
over several lines, statements that go on over lines, several statements on a line, a classic
fast line followed by its continuation, `~`) and compare every version with a fresh parser's, and
check how much was walked.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from line_edits import random_edit

from fdd_lang import compile_text
from fdd_lang.compiler import DocumentParser, IncrementalParser

FILE = "/tmp/splice.fdd"

POOL = [
    'NEW "FDDObj.ReadSphere" 0.5 t( 0 1 C1 p 1 2 3 ) ( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 2 )',
    'NEW "FDDObj.ReadSphere" 0.7 t( 0 1 C1 p 1 2 3 )',
    '  ( 4 5 C0 p 0 0 1 )',  # goes on with the classic line above: that line is no fast line then
    "sphere s1 radius 0.5 { track { at 0 .. 1: p (1, 2, 1) at 2 .. 3: p (1, 0, 2) } }",
    "sphere open radius 1 {",
    "  track { at 0: p (0, 0, 1) }",
    "}",
    "} sphere after_brace radius 2",
    "key k at (0, 0, 0) key k2 at (0, 0, 5)",  # two statements on a line
    "(* a comment",
    "   still the comment sphere not_one radius 1",
    "*) sphere after_comment radius 1",
    "(* one-line comment *) light l2 at (0, 0, 9)",
    "# a line comment",
    "  radius 3",  # a continuation: part of the statement above
    "@@@",
    "stray words",
    "~",
    "cut 1 lamp",
    "",
]


def _parsed(dp: DocumentParser, text: str):
    src = dp.parse(text, "/tmp")
    return [(u.line, u.key, u.damage, u.node) for u in src.units], src.diagnostics


def _change(rnd: random.Random, line: str) -> str:
    k = rnd.randrange(len(line) + 1)
    return line[:k] + rnd.choice(["1", " ", "{", "}", "(*", "*)", "x", ""]) + line[k + 1 :]


def _edit(rnd: random.Random, lines: list[str]) -> None:
    random_edit(rnd, lines, POOL, ["insert", "insert", "delete", "change", "paste", "cut", "join"], _change)


def _start(seed: int) -> list[str]:
    rnd = random.Random(seed)
    lines = ["light lamp at (0, -5, 6)"]
    for i in range(40):
        lines.append(
            rnd.choice(POOL[:9])
            if rnd.random() < 0.3
            else f'NEW "FDDObj.ReadSphere" 0.{i % 9 + 1} t( 0 1 C1 p {i} {i % 7} 1 )'
            if i % 2
            else f"sphere g{i} radius 0.5 {{ track {{ at 0 .. 1: p ({i}, 1, 1) }} }}"
        )
    return [ln for ln in lines if ln != "~"]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(6))
def test_each_spliced_version_equals_a_parse_from_scratch(seed: int) -> None:
    rnd = random.Random(seed)
    lines = _start(seed)
    dp = DocumentParser(FILE)
    for _ in range(120):
        text = "\n".join(lines)
        assert _parsed(dp, text) == _parsed(DocumentParser(FILE), text), text
        _edit(rnd, lines)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_each_spliced_version_compiles_as_from_scratch(seed: int) -> None:
    """Through lowering and the checks too: spans, names, diagnostics."""
    rnd = random.Random(100 + seed)
    lines = _start(seed)
    ip = IncrementalParser(FILE, "/tmp")
    for _ in range(60):
        text = "\n".join(lines)
        inc, ref = ip.update(text), compile_text(text, FILE, base_dir="/tmp")
        assert (inc.scene is None) == (ref.scene is None), text
        if ref.scene is not None:
            assert inc.scene.to_json() == ref.scene.to_json(), text
        assert inc.diagnostics == ref.diagnostics, text
        _edit(rnd, lines)


def _generated(n: int) -> list[str]:
    return ["light lamp at (0, -5, 6)"] + [
        f"sphere s{i} radius 0.5 {{ track {{ at 0 .. 1: p ({i}, 1, 1) }} }}" if i % 2 else
        f'NEW "FDDObj.ReadSphere" 0.{i % 9 + 1} t( 0 1 C1 p {i} {i % 7} 1 )'
        for i in range(n)
    ]


def test_an_edit_walks_only_its_region() -> None:
    """A changed, an inserted and a deleted line in the middle of 2,000 walk a line or two; the
    statements on either side are the last version's (the same syntax nodes)."""
    lines = _generated(2000)
    dp = DocumentParser(FILE)
    dp.parse("\n".join(lines), "/tmp")
    assert dp.stats.walked == 2001
    lines[1000] = lines[1000].replace("0.5", "0.6")
    before = dp.parse("\n".join(lines), "/tmp").units
    assert dp.stats.walked <= 2 and dp.stats.reparsed == 1
    line = before[1499].line
    lines.insert(700, "sphere fresh radius 1")
    src = dp.parse("\n".join(lines), "/tmp")
    assert dp.stats.walked <= 2 and dp.stats.reparsed == 1
    assert src.units[1500] is before[1499] and src.units[1500].line == line + 1  # moved, not copied
    del lines[301]  # an extended sphere: no classic auto number changes
    dp.parse("\n".join(lines), "/tmp")
    assert dp.stats.walked <= 2 and dp.stats.reparsed == 0
    assert _parsed(dp, "\n".join(lines)) == _parsed(DocumentParser(FILE), "\n".join(lines))


def test_an_opened_comment_or_a_tilde_parses_the_rest_again() -> None:
    """`(*` opened in the middle changes how every later line reads; a `~` ends the scene: the
    parser walks on to the end (or to the `~`), and closing them again splices once more."""
    lines = _generated(200)
    dp = DocumentParser(FILE)
    dp.parse("\n".join(lines), "/tmp")
    for edit, walked in (("(* open", 100), ("~", 1)):
        lines.insert(100, edit)
        text = "\n".join(lines)
        assert _parsed(dp, text) == _parsed(DocumentParser(FILE), text)
        assert dp.stats.walked >= walked
        del lines[100]
        text = "\n".join(lines)
        assert _parsed(dp, text) == _parsed(DocumentParser(FILE), text)
    lines[50] += " x"
    dp.parse("\n".join(lines), "/tmp")
    assert dp.stats.walked <= 2


@pytest.mark.slow
def test_the_caches_stay_bounded() -> None:
    """Each keystroke leaves a line text and a statement behind in the caches, and so does the
    lowering cache; when one holds more than an eighth beyond what the file needs (plus 1,024),
    the next update prunes it: the caches never hold more than that plus the one edit."""
    lines = _generated(1000)
    ip = IncrementalParser(FILE, "/tmp")
    ip.update("\n".join(lines))
    n = len(lines)
    pruned = 0
    for k in range(2000):
        lines[500] = f"sphere edited radius {k + 1}"
        before = len(ip.doc.cache)
        ip.update("\n".join(lines))
        pruned += len(ip.doc.cache) < before
        assert len(ip.doc.lines) <= n + n // 8 + 1024 + 2
        assert len(ip.doc.cache) <= n + n // 8 + 1024 + 2
        assert len(ip._lowered) <= n + n // 8 + 1024 + 2
    assert pruned >= 1


def _update_as_from_scratch(ip: IncrementalParser, lines: list[str]) -> None:
    """Update `ip` to `lines`; the scene and diagnostics must be those of a compile from scratch."""
    text = "\n".join(lines)
    inc, ref = ip.update(text), compile_text(text, FILE, base_dir="/tmp")
    assert inc.scene.to_json() == ref.scene.to_json()
    assert inc.diagnostics == ref.diagnostics


@pytest.mark.slow
def test_lowering_takes_the_unchanged_statements_over() -> None:
    """A changed, inserted or deleted object line in the middle of 2,000 lowers one statement and
    takes the rest over (`stats.kept`), renumbering later classic auto names where needed; a `let`
    among the changed lines, or a renumbered statement with a diagnostic in the tail, keeps less;
    every version compiles as from scratch."""
    lines = ["let r = 0.5", "scene { duration 9 }", *_generated(2000)[1:], "cut 1 lamp",
             "light lamp at (0, 0, 9)"]
    ip = IncrementalParser(FILE, "/tmp")

    def update() -> None:
        _update_as_from_scratch(ip, lines)

    update()
    assert ip.stats.kept == 0
    assert lines[1001].startswith("sphere s999 radius 0.5")  # one statement a line
    lines[1001] = lines[1001].replace("0.5", "0.6")
    update()
    assert ip.stats.kept == len(lines) - 1 and ip.stats.lowered == 1
    lines.insert(700, "sphere fresh radius r")
    update()
    assert ip.stats.kept == len(lines) - 1 and ip.stats.lowered == 1
    del lines[301]  # an extended sphere: no classic auto number changes
    update()
    assert ip.stats.kept == len(lines) and ip.stats.lowered == 0
    lines.insert(500, 'NEW "FDDObj.ReadSphere" 1 t( 0 1 C1 p 0 0 0 )')  # renumbers the later classic spheres
    update()
    assert ip.stats.kept == len(lines) - 1 and ip.stats.lowered == 1
    lines.insert(1500, 'NEW "FDDObj.ReadSphere" 0.5 t( 0 1 C1 d "FDDDis.NewWheel" 0 0 )')  # E204
    update()
    lines.insert(600, 'NEW "FDDObj.ReadSphere" 1 t( 0 1 C1 p 0 0 0 )')  # the E204 may name its object:
    update()  # the tail is lowered statement by statement (from the cache)
    assert ip.stats.kept == 600 and ip.stats.lowered == 2
    lines.insert(900, "let r = 0.7")  # changes what a later `radius r` means
    update()
    assert ip.stats.kept == 0


CHARS = ["{", "}", "(", ")", "(*", "*)", "~", "\n", " ", '"', "#", "x", "1", ".", ":", ",", "at ", "p ",
         "sphere ", "NEW ", "let ", "include ", "cut ", "\u00e9", "\U0001f388", "\t", "\r\n"]


@pytest.mark.slow
@pytest.mark.parametrize("example", sorted((Path(__file__).parent.parent / "examples").glob("*.fdd")),
                         ids=lambda p: p.stem)
def test_character_edits_of_an_example_compile_as_from_scratch(example: Path) -> None:
    """Edits at any character (brackets, quotes, comment markers, `~`, line breaks, astral
    characters), in place, each version through IncrementalParser and compile_text."""
    rnd = random.Random(example.name)
    text = example.read_text(encoding="utf-8")
    ip = IncrementalParser(str(example), str(example.parent))
    for _ in range(60):
        i = rnd.randrange(len(text) + 1)
        j = min(len(text), i + rnd.choice([0, 0, 1, 1, 2, 5, 40]))
        text = text[:i] + (rnd.choice(CHARS) if rnd.random() < 0.7 else "") + text[j:]
        inc = ip.update(text)
        ref = compile_text(text, str(example), base_dir=str(example.parent))
        assert (inc.scene is None) == (ref.scene is None)
        if ref.scene is not None:
            assert inc.scene.to_json() == ref.scene.to_json()
        assert inc.diagnostics == ref.diagnostics


def test_renumbered_objects_keep_their_check_results() -> None:
    """An inserted or deleted classic line renames every classic object below it (`sphere_21`
    becomes `sphere_22`); their object checks are not run again (`stats.checked`), in that update
    nor in the next one, and every version checks as from scratch."""
    lines = [f'NEW "FDDObj.ReadSphere" 0.{i % 9 + 1} t( 0 1 C1 p {i} 0 1 ) ( 2 3 C0 p 1 {i} 2 )'
             for i in range(40)] + ["light lamp at (0, 0, 9)"]
    ip = IncrementalParser(FILE, "/tmp")

    def update() -> int:
        _update_as_from_scratch(ip, lines)
        return ip.stats.checked

    assert update() == 41
    lines.insert(3, 'NEW "FDDObj.ReadSphere" 2 t( 0 1 C1 p 5 5 5 )')
    assert update() == 1  # the new sphere; 37 renamed ones reuse theirs
    assert [o.name for o in ip.update("\n".join(lines)).scene.objects][3:5] == ["sphere_4", "sphere_5"]
    lines[30] = lines[30].replace("C0 p 1", "C0 p 7")
    assert update() == 1  # the changed one: the renamed copies' entries were kept
    del lines[3]
    assert update() == 0
    assert "C0 p 7" in lines[29]
    lines[29] = lines[29].replace("C0 p 7", "C0 p 8")
    assert update() == 1
