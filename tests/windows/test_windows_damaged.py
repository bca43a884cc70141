"""A damaged intro.exe says so and runs nothing (issue 29), under Wine: a size field set to
0xffffffff and random bit flips in the payload give "intro: damaged file" on stderr and status
126, where they used to decode for minutes or start a broken player. (A file cut short is the
Windows loader's to refuse: its sections no longer fit the file.)"""

from __future__ import annotations

import random
import struct
import subprocess
from pathlib import Path

import pytest

from sandbox.release.cm import X86_TABLES

pytestmark = [pytest.mark.gl, pytest.mark.slow]

DAMAGED = "intro: damaged file"
FLIPS = 4


def payload_start(exe: bytes, unpacked: int) -> int:
    """Where the payload (decode.h's Payload, its size field first) lies in intro.exe."""
    field = struct.pack("<I", X86_TABLES + unpacked)
    assert exe.count(field) == 1, "the payload's size field is not found once"
    return exe.index(field)


def run(wine, data: bytes, path: Path) -> subprocess.CompletedProcess:
    path.write_bytes(data)
    return subprocess.run(
        ["wine", str(path), "--state", "1"], capture_output=True, timeout=120, env=wine.env
    )


def assert_damaged(result: subprocess.CompletedProcess, what: str) -> None:
    stderr = result.stderr.decode(errors="replace")
    assert result.returncode == 126 and DAMAGED in stderr, (what, result.returncode, stderr)
    assert not result.stdout, what


def test_a_damaged_exe_says_so(wine, windows_release, tmp_path):
    exe = windows_release.packed.read_bytes()
    start = payload_start(exe, windows_release.unpacked.stat().st_size)
    damaged = exe[:start] + b"\xff\xff\xff\xff" + exe[start + 4 :]
    assert_damaged(run(wine, damaged, tmp_path / "size.exe"), "size 0xffffffff")
    rng = random.Random(29)
    end = start + windows_release.table.payload - 2  # the bits, less their last byte
    for k in range(FLIPS):
        at = rng.randrange(start + 4, end)
        flipped = bytearray(exe)
        flipped[at] ^= 1 << rng.randrange(8)
        assert_damaged(run(wine, bytes(flipped), tmp_path / f"flip{k}.exe"), f"flip at {at}")
