"""Scene sources from strangers: includes and pictures stay in the project, reads are bounded,
non-regular files are refused, and nothing echoes a refused file's contents (docs/robustness.md)."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
from cli_run import assert_clean_failure, fddc

from fdd_lang import compile_text
from fdd_lang.sources import MAX_SOURCE_BYTES, SourceError, read_source

SECRET = "s3cret-line-that-must-never-be-printed"
LIGHT = "light lamp intensity 1 at (0, 0, 5)\n"


@pytest.fixture()
def project(tmp_path: Path) -> Path:
    """A project folder `proj/` with a secret file beside it (outside)."""
    (tmp_path / "secret.fdd").write_text(SECRET + "\n")
    (tmp_path / "secret.png").write_text(SECRET + "\n")
    proj = tmp_path / "proj"
    proj.mkdir()
    return proj


def _codes(r) -> list[str]:
    import json

    return [d["code"] for d in json.loads(r.stdout)["diagnostics"]]


@pytest.mark.parametrize("target", ["{outside}/secret.fdd", "../secret.fdd", "sub/../../secret.fdd",
                                    "/etc/passwd", "link.fdd"])
def test_includes_outside_the_project_are_refused_without_echo(project: Path, target: str) -> None:
    (project / "link.fdd").symlink_to(project.parent / "secret.fdd")
    (project / "sub").mkdir()
    name = target.format(outside=project.parent)
    (project / "a.fdd").write_text(f'include "{name}"\n' + LIGHT + "sphere s radius 1\n")
    r = fddc("check", "a.fdd", cwd=project)
    assert_clean_failure(r, 1)
    assert "E406" in r.stdout and "outside the project" in r.stdout and "a.fdd:1:9" in r.stdout
    assert SECRET not in r.stdout + r.stderr and "root:" not in r.stdout + r.stderr


def test_allow_root_admits_a_folder_and_dotdot_inside_the_project_is_fine(project: Path) -> None:
    lib = project.parent / "lib"
    lib.mkdir()
    (lib / "ball.fdd").write_text("sphere libball radius 1\n")
    (project / "sub").mkdir()
    (project / "sub" / "part.fdd").write_text('include "../top.fdd"\n')
    (project / "top.fdd").write_text("sphere top radius 1\n")
    (project / "a.fdd").write_text(f'include "{lib}/ball.fdd"\ninclude "sub/part.fdd"\n' + LIGHT)
    assert fddc("check", "a.fdd", cwd=project).returncode == 1
    r = fddc("check", "a.fdd", "--allow-root", lib, cwd=project)
    assert r.returncode == 0, r.stdout + r.stderr
    r = fddc("check", "a.fdd", "--allow-root", project / "nope", cwd=project)
    assert_clean_failure(r, 2)
    # the API parameter the language server passes
    text = (project / "a.fdd").read_text()
    assert compile_text(text, str(project / "a.fdd"), allow_roots=(str(lib),)).ok
    assert not compile_text(text, str(project / "a.fdd")).ok


def test_pictures_outside_the_project_are_refused(project: Path) -> None:
    surface = '{ surface { at 0: picture "../secret.png" } }'
    (project / "a.fdd").write_text(LIGHT + f"sphere s radius 1 {surface}\n")
    r = fddc("check", "a.fdd", "--json", cwd=project)
    assert r.returncode == 1 and _codes(r) == ["E406"]
    r = fddc("render", "a.fdd", "-o", "x.png", "--size", "8x6", cwd=project)
    assert_clean_failure(r, 1)
    assert not (project / "x.png").exists() and SECRET not in r.stderr


def test_non_regular_files_are_refused_and_never_block(project: Path) -> None:
    os.mkfifo(project / "pipe.fdd")
    (project / "dir.fdd").mkdir()
    (project / "a.fdd").write_text('include "pipe.fdd"\ninclude "dir.fdd"\ninclude "/dev/zero"\n')
    r = fddc("check", "a.fdd", cwd=project, timeout=60)
    assert_clean_failure(r, 1)
    assert "a FIFO" in r.stdout and "a directory" in r.stdout and r.stdout.count("E406") == 3
    for scene in ("pipe.fdd", "dir.fdd", "/dev/zero"):
        for command in (("check",), ("compile",), ("fmt",), ("render", "-o", "x.png")):
            r = fddc(command[0], scene, *command[1:], cwd=project, timeout=60)
            assert_clean_failure(r, 2)
            assert "not a scene file" in r.stderr, r.stderr


def test_size_limit_on_scenes_and_includes(project: Path) -> None:
    big = project / "big.fdd"
    with open(big, "wb") as f:
        f.truncate(MAX_SOURCE_BYTES + 1)
    (project / "a.fdd").write_text('include "big.fdd"\n')
    r = fddc("check", "big.fdd", cwd=project)
    assert_clean_failure(r, 2)
    assert "limit" in r.stderr
    r = fddc("check", "a.fdd", cwd=project)
    assert_clean_failure(r, 1)
    assert "E406" in r.stdout and "limit" in r.stdout


def test_bom_and_non_utf8_positions(tmp_path: Path) -> None:
    (tmp_path / "bom.fdd").write_bytes(b"\xef\xbb\xbf" + LIGHT.encode() + b"sphere s radius -1\n")
    r = fddc("check", "bom.fdd", cwd=tmp_path)
    assert "bom.fdd:2:8: error E404" in r.stdout, r.stdout
    (tmp_path / "bom1.fdd").write_bytes(b"\xef\xbb\xbfsphere s radius -1\n" + LIGHT.encode())
    r = fddc("check", "bom1.fdd", cwd=tmp_path)
    assert "bom1.fdd:1:8: error E404" in r.stdout and "?" not in r.stdout, r.stdout
    (tmp_path / "latin.fdd").write_bytes(b"sphere s radius 1\n# caf\xe9 \xff\n")
    for command in ("check", "fmt", "compile"):
        r = fddc(command, "latin.fdd", cwd=tmp_path)
        assert_clean_failure(r, 2)
        assert r.stderr.count("latin.fdd") == 1 and "latin.fdd:2:6: not UTF-8" in r.stderr, r.stderr


def test_read_source_api(tmp_path: Path) -> None:
    p = tmp_path / "x.fdd"
    p.write_bytes(b"a\nb\xc3(")
    with pytest.raises(SourceError) as e:
        read_source(p)
    assert (e.value.line, e.value.column) == (2, 2)
    with pytest.raises(SourceError, match="a device"):
        read_source("/dev/null")


def test_fmt_writes_through_links_keeps_mode_and_refuses_read_only(tmp_path: Path) -> None:
    target = tmp_path / "t.fdd"
    target.write_text("sphere   s radius 1\n")
    target.chmod(0o640)
    (tmp_path / "link.fdd").symlink_to("t.fdd")
    os.link(target, tmp_path / "hard.fdd")
    r = fddc("fmt", "link.fdd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "link.fdd").is_symlink()
    assert target.read_text() == "sphere s radius 1\n" == (tmp_path / "hard.fdd").read_text()
    assert os.stat(target).st_nlink == 2 and stat.S_IMODE(os.stat(target).st_mode) == 0o640
    ro = tmp_path / "ro.fdd"
    ro.write_text("sphere   r radius 1\n")
    ro.chmod(0o444)
    ugly = tmp_path / "ugly.fdd"
    ugly.write_text("sphere   u radius 1\n")
    r = fddc("fmt", "ro.fdd", "missing.fdd", "ugly.fdd", cwd=tmp_path)
    assert_clean_failure(r, 2)
    assert "read-only" in r.stderr and "missing.fdd" in r.stderr
    assert ro.read_text() == "sphere   r radius 1\n"
    assert ugly.read_text() == "sphere u radius 1\n"  # the files after a bad one are still formatted


def test_compile_refuses_to_overwrite_its_source(tmp_path: Path) -> None:
    src = tmp_path / "a.fdd"
    src.write_text(LIGHT)
    r = fddc("compile", "a.fdd", "-o", "a.fdd", cwd=tmp_path)
    assert_clean_failure(r, 2)
    assert src.read_text() == LIGHT
    r = fddc("compile", "a.fdd", "-o", tmp_path, cwd=tmp_path)
    assert_clean_failure(r, 2)


def _peak(argv: list[str], cwd: Path) -> tuple[int, float, str]:
    """(exit status, peak RSS in MiB, stderr) of `fddc ARGV` run by a fresh helper process, so that
    RUSAGE_CHILDREN holds this one command only."""
    import json
    import subprocess
    import sys

    helper = ("import json, resource, subprocess, sys; "
              "r = subprocess.run([sys.executable, '-m', 'fdd_engine.cli', *sys.argv[1:]], "
              "capture_output=True, text=True); print(json.dumps([r.returncode, "
              "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, r.stderr]))")
    out = subprocess.run([sys.executable, "-c", helper, *argv], cwd=cwd, capture_output=True, text=True,
                         timeout=300, check=True)
    rc, mib, err = json.loads(out.stdout)
    return rc, mib, err


def test_a_million_lines_and_a_10_mb_line_in_bounded_memory(tmp_path: Path) -> None:
    (tmp_path / "lines.fdd").write_text("# c\n" * 1_000_000)
    (tmp_path / "long.fdd").write_text("#" + "x" * 10_000_000 + "\n")
    rc, mib, err = _peak(["check", "lines.fdd"], tmp_path)
    assert rc == 0 and mib < 400, (rc, mib, err)
    rc, mib, err = _peak(["check", "long.fdd"], tmp_path)
    assert rc == 2 and "limit" in err and mib < 200, (rc, mib, err)
