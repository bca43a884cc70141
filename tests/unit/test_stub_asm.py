"""The Linux stub (sandbox/release/packer/stub.S, hand-written assembly) decodes exactly what
the C model (model.h and decode.h, which the encoder and the Windows stub run) coded: a program
that writes its own file (the stub's memory file) to stdout is packed with bytes of each kind
after it, its code range either its own machine code or the whole file (so the instruction
model and the call filter run over every kind too), and what it writes is its input byte for
byte; the encoder's check mode (the C decoder) agrees."""

from __future__ import annotations

import random
import subprocess
from pathlib import Path

import pytest

from sandbox.release import cm
from sandbox.release.cm import PACKER_DIR
from sandbox.release.pack import pack
from sandbox.release.stub import stub_image
from tests.unit.test_packer import build_program

# Writes the file it runs from (the stub's memory file: the decoded bytes) to stdout.
SELF_CAT = r"""
#include <stdio.h>
int main(void) {
    FILE *f = fopen("/proc/self/exe", "rb");
    char buffer[65536];
    size_t n;
    while (f && (n = fread(buffer, 1, sizeof buffer, f)) > 0) fwrite(buffer, 1, n, stdout);
    return f ? 0 : 1;
}
"""


def _kinds() -> dict[str, bytes]:
    rng = random.Random(28)
    encoder = cm.encoder().read_bytes()  # machine code, tables, strings of a real executable
    text = (PACKER_DIR / "model.h").read_bytes()
    # Calls and jumps the filter rewrites, and near misses it must leave alone (FE 15, FF 35).
    calls = bytes([0xE8, 1, 2, 3, 4, 0xFF, 0x15, 9, 8, 7, 6, 0xE9, 0, 0, 0, 0, 0x48, 0x8B])
    calls += bytes([0xFE, 0x15, 1, 2, 3, 4, 0xFF, 0x35, 5, 6, 7, 8, 0xFF, 0x25, 0xFF, 0xFF])
    return {
        "code": encoder,
        "text": text * 3,
        "zeros": bytes(70_000),
        "random": bytes(rng.getrandbits(8) for _ in range(30_000)),
        "mixed": calls * 400 + text[:5000] + bytes(3000) + encoder[-9000:] + bytes(range(256)) * 8,
    }


@pytest.fixture(scope="module")
def self_cat(tmp_path_factory) -> tuple[Path, bytes]:
    folder = tmp_path_factory.mktemp("self_cat")
    program = build_program(folder, SELF_CAT, "self_cat")
    return folder, program.read_bytes()


@pytest.mark.parametrize("whole", [False, True], ids=["own code", "all code"])
@pytest.mark.parametrize("kind", ["code", "text", "zeros", "random", "mixed"])
def test_the_stub_decodes_bytes_of_each_kind_as_the_c_model_coded_them(self_cat, kind, whole):
    folder, program = self_cat
    data = program + _kinds()[kind]  # after the ELF's own bytes: exec ignores them
    code = (0, len(data)) if whole else cm.code_range(data)
    packed = folder / f"{kind}-{whole}"
    packed.write_bytes(pack(data, folder, code).data)
    packed.chmod(0o755)
    result = subprocess.run([str(packed)], capture_output=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout == data
    coded = cm.encode(data, code, folder)
    assert cm.decode(coded.payload, folder) == data  # the C decoder: the same bytes


def test_the_stub_stays_as_small_as_measured():
    """Every byte of the stub is a byte of the intro (it is not packed): 4,108 bytes as C under
    gcc -Oz, 2,794 in assembly with its headers (bench/README.md size_steps)."""
    assert stub_image().size <= 2794
