"""Atomic writes leave files with the mode any other program's writes would have."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from sandbox.core.atomic import write_atomic


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture
def umask() -> Iterator[Callable[[int], int]]:
    """Set the process umask for one test; restored after."""
    saved = os.umask(0o022)
    os.umask(saved)
    yield os.umask
    os.umask(saved)


@pytest.mark.parametrize(("mask", "expected"), [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
def test_a_new_file_gets_the_mode_the_umask_gives(tmp_path, umask, mask, expected):
    umask(mask)
    path = tmp_path / "out" / "intro_params.json"
    write_atomic(path, "{}\n")
    assert mode(path) == expected
    assert path.read_text() == "{}\n"
    assert [p.name for p in path.parent.iterdir()] == ["intro_params.json"]


def test_an_existing_file_keeps_its_mode(tmp_path, umask):
    umask(0o022)
    path = tmp_path / "theme.toml"
    path.write_text("old\n")
    for wanted in (0o640, 0o755):
        path.chmod(wanted)
        write_atomic(path, "new\n")
        assert mode(path) == wanted and path.read_text() == "new\n"


def test_sandbox_export_writes_files_everyone_may_read(tmp_path):
    out = tmp_path / "export"
    subprocess.run(
        [sys.executable, "-m", "sandbox", "export", "--out", str(out)],
        check=True,
        capture_output=True,
        timeout=120,
        preexec_fn=lambda: os.umask(0o022),
    )
    written = sorted(out.iterdir())
    assert [p.name for p in written] == ["intro_data.c", "intro_params.json"]
    assert {p.name: mode(p) for p in written} == {p.name: 0o644 for p in written}
