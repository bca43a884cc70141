"""Where a command writes is checked before its slow work: `--out` naming a file where a folder
goes, a path under a file, a name too long for the file system, or a folder where the command
writes a file (`DIR/intro`), is one `error: ...` line and status 2, never a traceback, and the
engine is never loaded (the stand-ins below fail the test if it is)."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from sandbox import cli
from sandbox.cli import commands, release_commands
from sandbox.release import build


def never(*args, **kwargs):
    raise AssertionError("the slow work started before the output path was checked")


@pytest.fixture(autouse=True)
def no_slow_work(monkeypatch):
    monkeypatch.setattr(build, "build_release", never)
    monkeypatch.setattr(commands, "load_engine", never)
    monkeypatch.setattr(release_commands, "load_engine", never)
    monkeypatch.setattr(commands, "project_of", never)


@pytest.fixture
def places(tmp_path):
    (tmp_path / "file").write_text("x")
    (tmp_path / "dist" / "intro").mkdir(parents=True)
    (tmp_path / "dist2" / "intro.elf").mkdir(parents=True)
    (tmp_path / "folder").mkdir()
    return tmp_path


CASES = [
    (["release", "--out", "{p}/file"], "this is a file, not a folder"),
    (["release", "--out", "{p}/file/sub"], "is a file, so nothing can be made under it"),
    (["release", "--out", "{p}/" + "n" * 300], "is longer than 255 bytes"),
    (["release", "--out", "{p}/a/" + "b/" * 2100], "the path is longer than 4095 bytes"),
    (["release", "--out", "{p}/dist"], "dist/intro is a folder; this command writes a file"),
    (["release", "--out", "{p}/dist2"], "dist2/intro.elf is a folder"),
    (["export", "--out", "{p}/file"], "this is a file, not a folder"),
    (["textures", "--out", "{p}/file/x"], "is a file, so nothing can be made under it"),
    (["render", "--frames", "{p}/file"], "--frames {p}/file: this is a file"),
    (["render", "--out", "{p}/folder"], "folder is a folder; this command writes a file"),
    (["still", "--out", "{p}/file/frame.png"], "is a file, so nothing can be made under it"),
    (["ships", "--out", "{p}/" + "s" * 256 + ".png"], "is longer than 255 bytes"),
    (["ships", "--obj", "{p}/folder"], "--obj {p}/folder: {p}/folder is a folder"),
    (["audio", "--out", "{p}/folder"], "folder is a folder; this command writes a file"),
]


@pytest.mark.parametrize(("words", "message"), CASES, ids=lambda v: " ".join(v)[:40])
def test_a_bad_output_path_is_one_clear_line(places, capsys, words, message):
    argv = [w.format(p=places) for w in words]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert message.format(p=places) in err, err
    assert "Traceback" not in err


def test_a_folder_nobody_may_write_to_is_refused():
    """Run as `nobody` (root may write anywhere), through the real command line; in a folder
    of /tmp that `nobody` may enter (pytest's own are private to root)."""
    with tempfile.TemporaryDirectory() as folder:
        Path(folder).chmod(0o755)
        locked = Path(folder) / "locked"
        locked.mkdir(mode=0o500)
        _release_as_nobody(locked)


def _release_as_nobody(locked: Path) -> None:
    user = (
        [] if os.geteuid() else ["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups"]
    )
    result = subprocess.run(
        [*user, sys.executable, "-m", "sandbox", "release", "--out", str(locked / "dist")],
        capture_output=True,
        text=True,
        cwd=locked.parent,
        timeout=60,
    )
    assert result.returncode == 2, result.stderr
    assert f"{locked} is not writable" in result.stderr
