"""fdd_engine.atomic: the one atomic writer (modes, cleanup on failure, extension-keeping temporaries)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from fdd_engine.atomic import atomic_target, temp_prefix, write_bytes, write_text


def test_new_file_is_0644_and_existing_mode_is_kept(tmp_path: Path) -> None:
    new = write_text(tmp_path / "a.txt", "one\ntwo\n")
    assert new.read_bytes() == b"one\ntwo\n"
    assert new.stat().st_mode & 0o777 == 0o644
    os.chmod(new, 0o600)
    write_bytes(new, b"three")
    assert new.read_bytes() == b"three" and new.stat().st_mode & 0o777 == 0o600
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_failure_keeps_the_old_file_and_removes_the_temporary(tmp_path: Path) -> None:
    target = tmp_path / "x.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError, match="encoder died"), atomic_target(target) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("encoder died")
    assert target.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [target]


def test_temporary_is_hidden_beside_the_target_with_its_extension(tmp_path: Path) -> None:
    with atomic_target(tmp_path / "f.exr") as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(temp_prefix(tmp_path / "f.exr"))
        assert tmp.suffix == ".exr" and tmp.name.startswith(".")
        tmp.write_bytes(b"x")
    with atomic_target(tmp_path / "g.npz", suffix=".part") as tmp:
        assert tmp.suffix == ".part"
        tmp.write_bytes(b"y")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.exr", "g.npz"]
