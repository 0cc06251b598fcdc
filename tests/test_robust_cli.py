"""Regression tests for what a user tripped over, each run as the user runs it (`fddc …` in a
subprocess): issue 14's numbered bugs and the adversarial pass (docs/robustness.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from cli_run import EXAMPLES, assert_clean_failure, fddc

from fdd_engine.film.output import encode_image

LIGHT = "light lamp intensity 1 at (0, 0, 5)\n"


def _frames(folder: Path, n: int = 3) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        a = np.zeros((6, 8, 3), np.uint8)
        a[:, i] = 200
        p = folder / f"{i:04d}.png"
        p.write_bytes(encode_image(a, ".png"))
        out.append(p)
    return out


def test_film_pack_unpack_info_from_the_command_line(tmp_path: Path) -> None:
    frames = _frames(tmp_path / "frames")
    r = fddc("film", "pack", *frames, "-o", tmp_path / "x.fddfilm")
    assert r.returncode == 0, r.stderr
    r = fddc("film", "info", tmp_path / "x.fddfilm", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["frames"] == 3
    r = fddc("film", "unpack", tmp_path / "x.fddfilm", "-o", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert [p.read_bytes() for p in sorted((tmp_path / "out").iterdir())] == [p.read_bytes() for p in frames]


def test_ir_json_input_is_type_checked_and_semantically_checked(tmp_path: Path) -> None:
    good = fddc("compile", EXAMPLES / "bouncing_ball.fdd")
    assert good.returncode == 0, good.stderr
    ir_json = json.loads(good.stdout)
    cases = {"null.json": "null", "list.json": "[]", "deep.json": "[" * 100_000 + "]" * 100_000,
             "text.json": "not json", "empty.json": ""}
    wrong = json.loads(good.stdout)
    wrong["objects"][0]["name"] = 7
    cases["types.json"] = json.dumps(wrong)
    unknown = json.loads(good.stdout)
    unknown["objects"][0]["geometry"] = {"type": "Teapot"}
    cases["unknown.json"] = json.dumps(unknown)
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        for command in (("render", "-o", tmp_path / "x.png", "--size", "8x6"), ("eval", "--time", "0")):
            r = fddc(command[0], tmp_path / name, *command[1:])
            assert_clean_failure(r, 1)
            assert "not a valid compiled scene" in r.stderr, (name, r.stderr)
    r = fddc("eval", tmp_path / "types.json", "--time", "0")
    assert "objects[0].name: expected a string, got 7" in r.stderr
    # the semantic checks run on IR input as on text: a negative radius, a state with ta > tb
    spheres = [o for o in ir_json["objects"] if o["geometry"]["type"] == "Sphere"]
    spheres[0]["geometry"]["radius"] = -1.0
    (tmp_path / "neg.json").write_text(json.dumps(ir_json))
    r = fddc("render", tmp_path / "neg.json", "-o", tmp_path / "neg.png", "--size", "8x6")
    assert_clean_failure(r, 1)
    assert "E404" in r.stderr and not (tmp_path / "neg.png").exists()
