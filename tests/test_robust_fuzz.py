"""Fuzzing the whole pipeline: parse, check, fmt, compile (IR JSON), eval and a 32x24 render.

Two sources of input (hypothesis): byte and token mutations of every bundled example, and scenes
generated from a small grammar whose names collide on purpose (references, cycles, self-parents)
and whose numbers include the extremes (0, negatives, 1e308, 1e-308, 1e12). For every input:

- nothing raises out of the front end; every diagnostic has a registered code and a range inside
  its file;
- `fmt` is idempotent and meaning-preserving (the IR of the formatted text equals the original's);
- the IR survives its JSON form through the checked loader (fdd_lang.ir_input);
- a scene without errors evaluates at a few times and renders (wireframe and Phong, 32x24) without
  an exception other than the engine's own EvalError/RenderError, or the OverflowError of a number
  too large to render, which `fddc render` turns into a clear message (test_robust_cli.py).

The normal suite runs FDD_FUZZ_EXAMPLES (default 30) inputs per source; `make fuzz` runs 1500.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fdd_engine.render.errors import RenderError
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.render.wireframe import WireframeOptions, render_wireframe
from fdd_engine.time import EvalError, evaluate_frame
from fdd_lang import compile_text
from fdd_lang.diagnostics import CODES
from fdd_lang.fmt import format_text
from fdd_lang.ir_input import load_ir
from fdd_lang.lexer import normalize

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EXAMPLE_TEXTS = {p.name: p.read_text(encoding="utf-8") for p in sorted(EXAMPLES.glob("*.fdd"))}
N = int(os.environ.get("FDD_FUZZ_EXAMPLES", "30"))
FUZZ = settings(max_examples=N, deadline=None, derandomize=N <= 30,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

TOKENS = ["{", "}", "(", ")", ",", "..", ":", "at", "p", "l", "d", "in", "target", "derivative",
          "1e308", "-1", "0", "1e-308", "1e12", "1/0", "0/0", "~", "(*", "*)", '"', "NEW", "sphere",
          "key k in k", "\n", "\r\n", "\ufeff", "\x00", "é", "\t", "let", "=", "wheel((0,0,1),1e308)",
          "cut 0 cam", "scene { size 100000 1 }", "radius", "ball", "lamp", "cam", "C0", "C1"]


def _check_front_end(text: str, name: str) -> None:
    """compile, diagnostics, fmt, IR JSON: the properties of the module docstring."""
    result = compile_text(text, name, base_dir=str(EXAMPLES))
    lines = normalize(text).split("\n")
    for d in result.diagnostics:
        assert d.code in CODES, d
        if d.span.file != name:
            continue  # an included file's range (the examples include nothing)
        s, e = d.span.start, d.span.end
        assert 0 <= s.line < len(lines) and 0 <= e.line < len(lines), d
        assert 0 <= s.character <= len(lines[s.line]) and 0 <= e.character <= len(lines[e.line]), d
        assert (s.line, s.character) <= (e.line, e.character), d
    formatted, _ = format_text(text, name)
    if formatted is not None:
        again, _ = format_text(formatted, name)
        assert again == formatted, "fmt is not idempotent"
        reformatted = compile_text(formatted, name, base_dir=str(EXAMPLES))
        assert reformatted.scene == result.scene, "fmt changed the meaning"
    if result.scene is not None:
        assert load_ir(result.scene.dumps()) == result.scene
    if result.ok and result.scene is not None:
        _run_engine(result.scene)


def _run_engine(scene) -> None:
    with np.errstate(all="ignore"):
        for t in (0.0, 0.7, 3.0, -1.0):
            try:
                frame = evaluate_frame(scene, t)
            except EvalError:
                continue
            except (OverflowError, FloatingPointError):
                continue  # `fddc` reports: too large to render
            if t != 0.7:
                continue
            try:
                image = render_wireframe(frame, 32, 24, WireframeOptions())
                assert image.shape[:2] == (24, 32)
                image = render_phong(frame, 32, 24, PhongOptions(spp=1, base_dir=EXAMPLES))
                assert image.shape[:2] == (24, 32)
            except RenderError:
                pass
            except (OverflowError, FloatingPointError):
                pass


@st.composite
def mutated_example(draw) -> tuple[str, str]:
    name = draw(st.sampled_from(sorted(EXAMPLE_TEXTS)))
    text = EXAMPLE_TEXTS[name]
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["delete", "insert", "duplicate", "replace", "truncate"]))
        at = int(draw(st.floats(0, 1)) * len(text))
        if op == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 40)):]
        elif op == "insert":
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at:]
        elif op == "duplicate":
            lines = text.split("\n")
            k = at % max(1, len(lines))
            text = "\n".join(lines[:k + 1] + lines[k:])
        elif op == "replace":
            text = text[:at] + draw(st.characters(codec="utf-8")) + text[at + 1:]
        else:
            text = text[:at]
    return name, text


#: Ordinary numbers first (hypothesis shrinks toward the first choice, so the simplest scene is a
#: valid one that reaches the engine), then the extremes.
NUMBERS = ["1", "0.5", "3", "2", "-2.5", "4", "0", "-1", "1e308", "1e-308", "1e12", "10 ^ 400", "1 / 0"]
TIMES = ["0", "1", "0 .. 2", "1 .. 3", "2 .. 1", "1e12", "-1"]


@st.composite
def generated_scene(draw) -> str:
    """A scene from a small grammar: benign choices first, hostile ones (self-parents, unknown and
    duplicate names, cycles through references, extreme numbers) reachable from every choice."""
    num = st.sampled_from(NUMBERS)
    count = draw(st.integers(1, 6))
    names = [f"o{i}" for i in range(count)]
    ref = st.sampled_from([*names, "lamp", "nobody"])

    def vec() -> str:
        return f"({draw(num)}, {draw(num)}, {draw(num)})"

    def state() -> str:
        items = [draw(st.sampled_from([f"p {vec()}", "", f"p {draw(ref)}"]))]
        if draw(st.integers(0, 3)) == 3:
            items.append(f"l {draw(ref)} {draw(st.sampled_from(['target', 'derivative']))}")
        if draw(st.integers(0, 2)) == 2:
            items.append(f"d {draw(st.sampled_from(['wheel', 'salto', 'rotate']))}({vec()}, {draw(num)})")
        return f"at {draw(st.sampled_from(TIMES))}: " + " ".join(i for i in items if i)

    out = ["light lamp intensity 1 at (0, -4, 6)"] if draw(st.integers(0, 4)) != 4 else []
    if draw(st.integers(0, 3)) == 3:
        out.append(f"scene {{ size {draw(st.sampled_from(['32 24', '0 10', '100000 1']))} "
                   f"spp {draw(st.sampled_from(['1', '0']))} }}")
    for i, n in enumerate(names):
        if draw(st.integers(0, 9)) == 9 and i:
            n = names[0]  # a duplicate name
        kind = draw(st.sampled_from(["sphere", "cylinder", "plane", "key", "camera", "light", "curve"]))
        parent = f" in {draw(ref)}" if draw(st.integers(0, 5)) == 5 else ""
        if kind == "curve":
            out.append(f"curve {n} hermite {{\n  {vec()} tangent {vec()}\n  {vec()} tangent {vec()}\n}}")
            continue
        head = {"sphere": f"sphere {n} radius {draw(num)}",
                "cylinder": f"cylinder {n} radius {draw(num)} height {draw(num)}",
                "plane": f"plane {n} size {draw(num)} {draw(num)}",
                "light": f"light {n} intensity {draw(num)}",
                "camera": f"camera {n} distance {draw(num)}",
                "key": f"key {n}"}[kind]
        body = []
        if draw(st.booleans()):
            states = [state() for _ in range(draw(st.integers(1, 3)))]
            body.append("track {\n" + "\n".join("  " + x for x in states) + "\n}")
        if kind in ("sphere", "cylinder", "plane") and draw(st.booleans()):
            body.append(f"surface {{\n  at 0: color diffuse {vec()}\n}}")
        out.append(f"{head}{parent}" + (" {\n" + "\n".join(body) + "\n}" if body else ""))
    if draw(st.integers(0, 2)) == 2:
        out.append(f"cut {draw(num)} {draw(ref)}")
    return "\n".join(out) + "\n"


@FUZZ
@given(mutated_example())
def test_mutated_examples_through_the_pipeline(case: tuple[str, str]) -> None:
    name, text = case
    _check_front_end(text, str(EXAMPLES / name))


@FUZZ
@given(generated_scene())
def test_generated_scenes_through_the_pipeline(text: str) -> None:
    _check_front_end(text, "generated.fdd")


def test_every_example_unmutated_through_the_pipeline() -> None:
    for name, text in EXAMPLE_TEXTS.items():
        _check_front_end(text, str(EXAMPLES / name))
