"""The player's output faces on a full disk or a closed stdout (issue 29): `--state` exits
non-zero with a message when its text cannot be written, and `--wav`/`--still` leave the file
that was there (written beside it and renamed over it only once complete), never a truncated
one. A full disk is a file size limit here (RLIMIT_FSIZE: the write fails with EFBIG, as it
fails with ENOSPC on a full disk)."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.player.conftest import SANITIZER_ENV

pytestmark = pytest.mark.gl
LIMIT = 64 * 1024


def _run(player: Path, *args: str, **kwargs) -> subprocess.CompletedProcess:
    """Run a player face (stdout and stderr captured unless given)."""
    kwargs.setdefault("stdout", subprocess.PIPE)
    kwargs.setdefault("stderr", subprocess.PIPE)
    env = {**os.environ, **SANITIZER_ENV}
    return subprocess.run([str(player), *args], text=True, timeout=300, env=env, **kwargs)


def _small_disk() -> None:
    """In the child: files may grow to LIMIT bytes, and a write past it fails (no signal)."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def test_state_to_a_full_device_fails_with_a_message(checked_player):
    with open("/dev/full", "w") as full:
        result = _run(checked_player, "--state", "3", stdout=full, stderr=subprocess.PIPE)
    assert result.returncode != 0
    assert "cannot write" in result.stderr and "No space" in result.stderr


def test_state_to_a_closed_stdout_fails_with_a_message(checked_player):
    result = subprocess.run([str(checked_player), "--state", "3"], stderr=subprocess.PIPE,
                            text=True, timeout=60, preexec_fn=lambda: os.close(1))  # fmt: skip
    assert result.returncode != 0
    assert "cannot write" in result.stderr


@pytest.mark.parametrize(
    ("args", "name"),
    [(("--wav",), "song.wav"), (("--still", "5", "--size", "320x240", "--out"), "frame.ppm")],
)
def test_a_full_disk_leaves_the_old_file(checked_player, tmp_path, args, name):
    out = tmp_path / name
    out.write_bytes(b"the good one\n")
    result = _run(checked_player, *args, str(out), preexec_fn=_small_disk)
    assert result.returncode != 0
    assert str(out) in result.stderr and "cannot write" in result.stderr
    assert out.read_bytes() == b"the good one\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # no partial file beside it


def test_a_release_on_a_full_disk_names_the_folder(tmp_path):
    out = tmp_path / "dist"
    out.mkdir()
    (out / "intro").write_bytes(b"the old intro\n")
    result = subprocess.run(
        [sys.executable, "-m", "sandbox", "release", "--out", str(out)],
        capture_output=True, text=True, timeout=600, preexec_fn=_small_disk,
    )  # fmt: skip
    assert result.returncode != 0
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith(f"error: {out}") and "File too large" in last, result.stderr
    assert "Traceback" not in result.stderr
    assert (out / "intro").read_bytes() == b"the old intro\n"
    assert [p.name for p in out.iterdir()] == ["intro"]
