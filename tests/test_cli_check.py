"""`fddc check / compile / fmt` through the real entry point: exit codes, output shapes, no tracebacks."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from fdd_engine.cli import main
from fdd_lang import ir

ROOT = os.path.join(os.path.dirname(__file__), "..")
DEMO = os.path.join(ROOT, "examples", "thesis_demo.fdd")
FDDC = os.path.join(ROOT, ".venv", "bin", "fddc")


def run(*args: str) -> subprocess.CompletedProcess:
    cmd = [FDDC] if os.path.exists(FDDC) else [sys.executable, "-m", "fdd_engine.cli"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=60)


def test_check_ok_file_exits_0_with_no_output(capsys):
    assert main(["check", DEMO]) == 0
    assert capsys.readouterr().out == ""


def test_check_reports_like_a_compiler(tmp_path, capsys):
    f = tmp_path / "bad.fdd"
    f.write_text('light l1\nNEW "FDDObj.ReadTeapot" 1 t( 0 0 C1 )\n')
    assert main(["check", str(f)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert (
        out[0] == f"{f}:2:5: error E201: unknown generator 'FDDObj.ReadTeapot' (known: FDDObj.ReadCamera, "
        "FDDObj.ReadCylinder, FDDObj.ReadKey, FDDObj.ReadLight, FDDObj.ReadParabolaChain, "
        "FDDObj.ReadPlane, FDDObj.ReadSphere)"
    )
    assert out[1] == '    NEW "FDDObj.ReadTeapot" 1 t( 0 0 C1 )'
    assert out[2] == "        " + "^" * len('"FDDObj.ReadTeapot"')
    assert out[-1] == "1 error, 0 warnings"


def test_check_json_shape_and_many_files(tmp_path, capsys):
    a = tmp_path / "a.fdd"
    a.write_text("light l1\nsphere s radius q\n")
    assert main(["check", "--json", str(a), DEMO]) == 1
    data = json.loads(capsys.readouterr().out)
    (d,) = data["diagnostics"]
    assert d == {
        "file": str(a),
        "severity": "error",
        "code": "E206",
        "message": "undefined constant 'q'",
        "range": {"start": {"line": 1, "character": 16}, "end": {"line": 1, "character": 17}},
    }


def test_warnings_alone_exit_0(tmp_path, capsys):
    f = tmp_path / "w.fdd"
    f.write_text("sphere s radius 1\n")  # no light: a warning
    assert main(["check", "--json", str(f)]) == 0
    assert [d["severity"] for d in json.loads(capsys.readouterr().out)["diagnostics"]] == ["warning"]


@pytest.mark.slow
def test_missing_file_exits_2(tmp_path):
    r = run("check", str(tmp_path / "nope.fdd"), DEMO)
    assert r.returncode == 2
    assert "cannot read" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "content",
    [
        b"",
        b"\x00\x01\x02\xff\xfe garbage",
        bytes(range(256)),
        "sphere \u00e9 radius 1 \u221e\n".encode(),
        b"(((((((((((((((((((",
        b"\xef\xbb\xbfsphere a\r\n\r",
    ],
)
def test_garbage_binary_or_empty_input_never_tracebacks(tmp_path, capsys, content):
    f = tmp_path / "g.fdd"
    f.write_bytes(content)
    for args in (
        ["check", str(f)],
        ["check", "--json", str(f)],
        ["compile", str(f)],
        ["fmt", "--check", str(f)],
    ):
        assert main(args) in (0, 1, 2)
        err = capsys.readouterr().err
        assert "Traceback" not in err and "internal error" not in err


@pytest.mark.slow
def test_binary_file_through_the_real_executable(tmp_path):
    f = tmp_path / "b.fdd"
    f.write_bytes(bytes(range(256)) * 4)
    r = run("check", str(f))
    assert r.returncode == 2 and "not UTF-8" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.slow
def test_compile_writes_the_ir_atomically(tmp_path):
    out = tmp_path / "deep" / "demo.json"
    r = run("compile", DEMO, "-o", str(out))
    assert r.returncode == 0, r.stderr
    scene = ir.Scene.loads(out.read_text())
    assert [o.name for o in scene.objects][:2] == ["sphere_1", "light_1"]
    assert json.loads(out.read_text())["version"] == ir.IR_VERSION
    assert [p.name for p in out.parent.iterdir()] == ["demo.json"]  # no temporary left behind


def test_compile_to_stdout_and_errors_write_nothing(tmp_path, capsys):
    assert main(["compile", DEMO]) == 0
    assert ir.Scene.loads(capsys.readouterr().out).title == "Demo"
    bad = tmp_path / "bad.fdd"
    bad.write_text("sphere s radius (1, 2, 3)\n")
    out = tmp_path / "out.json"
    assert main(["compile", str(bad), "-o", str(out)]) == 1
    assert not out.exists()
    assert "E205" in capsys.readouterr().err


def test_fmt_rewrites_and_check_mode(tmp_path, capsys):
    f = tmp_path / "f.fdd"
    f.write_text("sphere   s radius 1{track{at 0:p (1,2,3)}}\n")
    assert main(["fmt", "--check", str(f)]) == 1
    assert "would reformat" in capsys.readouterr().out
    assert main(["fmt", str(f)]) == 0
    assert f.read_text() == "sphere s radius 1 {\n  track {\n    at 0: p (1, 2, 3)\n  }\n}\n"
    assert main(["fmt", "--check", str(f)]) == 0


def test_fmt_refuses_files_with_syntax_errors(tmp_path, capsys):
    f = tmp_path / "e.fdd"
    f.write_text("sphere s radius\n")
    assert main(["fmt", str(f)]) == 1
    assert f.read_text() == "sphere s radius\n"
    assert "E103" in capsys.readouterr().err


def test_compile_file_accepts_a_path_object(tmp_path):
    from pathlib import Path

    from fdd_lang import compile_file

    f = tmp_path / "one.fdd"
    f.write_text('NEW "FDDObj.ReadSphere" 1 t( 0 0 C1 p 3 0 1 )\n~\n', encoding="utf-8")
    by_path, by_str = compile_file(Path(f)), compile_file(str(f))
    assert by_path.ok and by_path.scene == by_str.scene
    assert by_path.scene.objects[0].span.file == str(f)
