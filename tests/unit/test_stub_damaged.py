"""A damaged packed intro says so and runs nothing (issue 29): a size field set to 0xffffffff
(which used to decode for minutes), the size field off by a little, random bit flips anywhere
in the payload (which used to decode to an ELF that crashed) and the file cut short at many
places (which used to die of SIGSEGV with no word) each give "intro: damaged file" on stderr
and status 126 within a few seconds, and the program inside never starts."""

from __future__ import annotations

import random
import struct
import subprocess
from pathlib import Path

import pytest

from sandbox.release.stub import stub_image
from tests.unit.test_packer import build_program, packed_program

# Prints a line when it runs: a damaged file must never get that far.
PROGRAM = r"""
#include <stdio.h>
int main(void) { puts("ran"); return 0; }
"""
DAMAGED = "intro: damaged file\n"
FLIPS = 24
CUTS = 16
# The file's last bytes: four zeros the coder may read past the bits, and the bits' last byte,
# which only has to fall inside the coder's final range (a change there may decode the same).
SLACK = 6


@pytest.fixture(scope="module")
def packed(tmp_path_factory) -> tuple[bytes, int]:
    """A packed program's bytes and where its payload starts (its size field)."""
    folder = tmp_path_factory.mktemp("damaged")
    path = packed_program(folder, build_program(folder, PROGRAM))
    return path.read_bytes(), stub_image().size


def run(data: bytes, path: Path) -> subprocess.CompletedProcess:
    path.write_bytes(data)
    path.chmod(0o755)
    return subprocess.run([str(path)], capture_output=True, text=True, timeout=30)


def assert_damaged(result: subprocess.CompletedProcess, what: str) -> None:
    assert (result.returncode, result.stderr, result.stdout) == (126, DAMAGED, ""), what


def test_the_undamaged_file_runs(packed, tmp_path):
    data, _ = packed
    result = run(data, tmp_path / "intro")
    assert result.returncode == 0 and result.stdout == "ran\n", result.stderr


@pytest.mark.parametrize("size", [0xFFFFFFFF, 0x7FFFFFFF, 64 << 20, 0])
def test_a_bad_size_field_is_a_damaged_file(packed, tmp_path, size):
    data, start = packed
    (real,) = struct.unpack_from("<I", data, start)
    assert 256 < real < 1 << 20, "the size field is where the payload starts"
    damaged = data[:start] + struct.pack("<I", size) + data[start + 4 :]
    assert_damaged(run(damaged, tmp_path / "intro"), f"size {size:#x}")


@pytest.mark.parametrize("delta", [-1, 1, 4096])
def test_a_size_field_off_by_a_little_is_a_damaged_file(packed, tmp_path, delta):
    data, start = packed
    (real,) = struct.unpack_from("<I", data, start)
    damaged = data[:start] + struct.pack("<I", real + delta) + data[start + 4 :]
    assert_damaged(run(damaged, tmp_path / "intro"), f"size {real + delta}")


def test_random_bit_flips_in_the_payload_are_a_damaged_file(packed, tmp_path):
    data, start = packed
    rng = random.Random(29)
    for _ in range(FLIPS):
        at = rng.randrange(start, len(data) - SLACK)
        damaged = bytearray(data)
        damaged[at] ^= 1 << rng.randrange(8)
        assert_damaged(run(bytes(damaged), tmp_path / "intro"), f"bit flipped at {at}")


def test_a_file_cut_short_is_a_damaged_file(packed, tmp_path):
    data, start = packed
    rng = random.Random(126)
    end = len(data) - SLACK
    cuts = [start + 8, (start + end) // 2, end, *(rng.randrange(start, end) for _ in range(CUTS))]
    for cut in cuts:
        assert_damaged(run(data[:cut], tmp_path / "intro"), f"cut at {cut} of {len(data)}")
