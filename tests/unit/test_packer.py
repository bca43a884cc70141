"""The packer without GL: our context-mixing coder and stub pack a program that then runs as
it did (arguments, environment, status), bytes of every kind survive the round trip, the
coder's costs add up to its output, the encoder and stub are compiled once per source hash."""

from __future__ import annotations

import os
import random
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sandbox.core.errors import SandboxError
from sandbox.release import cm, stub, toolcache
from sandbox.release.pack import pack

ECHO = r"""
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>
extern char **environ;
int main(int argc, char **argv) {
    char exe[256] = {0};
    readlink("/proc/self/exe", exe, sizeof exe - 1);
    printf("exe=%s\n", exe);
    for (int i = 0; i < argc; i++) printf("arg=%s\n", argv[i]);
    const char *probe = getenv("PROBE");
    printf("PROBE=%s\n", probe ? probe : "(unset)");
    return argc > 1 ? atoi(argv[1]) : 0;
}
"""


def build_program(folder: Path, source: str, name: str = "prog") -> Path:
    """`source` compiled with gcc into `folder`."""
    (folder / f"{name}.c").write_text(source)
    out = folder / name
    subprocess.run(["gcc", "-O1", str(folder / f"{name}.c"), "-o", str(out)], check=True)
    return out


def packed_program(folder: Path, program: Path) -> Path:
    """`program` packed as `sandbox release` packs the intro."""
    packed = pack(program.read_bytes(), folder)
    out = folder / f"{program.name}.packed"
    out.write_bytes(packed.data)
    out.chmod(0o755)
    return out


def test_packed_program_runs_from_memory_with_its_arguments_environment_and_status(tmp_path):
    program = build_program(tmp_path, ECHO)
    packed = packed_program(tmp_path, program)
    env = {**os.environ, "PROBE": "a b"}
    result = subprocess.run([str(packed), "7", "x y"], capture_output=True, text=True, env=env)
    assert result.returncode == 7, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "exe=/memfd:intro (deleted)"  # run from memory: no file anywhere
    assert lines[1:] == [f"arg={packed}", "arg=7", "arg=x y", "PROBE=a b"]
    assert packed.read_bytes()[:4] == b"\x7fELF" and packed.stat().st_size < program.stat().st_size


def test_bytes_of_every_kind_survive_the_round_trip(tmp_path):
    """A program carrying text, random bytes, zeros, runs and x86-looking bytes prints the
    checksum of its table; packed, it prints the same."""
    rng = random.Random(5)
    table = (
        b"vec3 n = normalize(cross(dFdx(p), dFdy(p)));\n" * 300
        + bytes(rng.getrandbits(8) for _ in range(40_000))
        + bytes(30_000)
        + bytes([0xE8, 0xFF, 0x15, 0xE9, 0x25]) * 3000
        + bytes(range(256)) * 64
    )
    body = ",".join(map(str, table))
    source = (
        "#include <stdio.h>\n"
        f"static const unsigned char table[{len(table)}] = {{{body}}};\n"
        "int main(void) { unsigned long h = 5381; for (unsigned long i = 0; i < sizeof table;"
        ' i++) h = h * 33 + table[i]; printf("%lu\\n", h); return 0; }\n'
    )
    program = build_program(tmp_path, source)
    packed = packed_program(tmp_path, program)
    expected = subprocess.run([str(program)], capture_output=True, text=True, check=True).stdout
    got = subprocess.run([str(packed)], capture_output=True, text=True)
    assert got.returncode == 0, got.stderr
    assert got.stdout == expected


def test_costs_are_one_per_byte_and_add_up_to_the_coded_bits(tmp_path):
    program = build_program(tmp_path, ECHO)
    data = program.read_bytes()
    coded = cm.encode(data, cm.code_range(data), tmp_path)
    assert coded.costs.dtype == np.float32 and len(coded.costs) == len(data)
    assert np.all(coded.costs >= 0)
    coded_bits = (len(coded.payload) - cm.HEADER_BYTES) * 8
    spent = coded.bits(0, len(data)) + coded.table_bits  # the opcode tables come first
    assert abs(spent - coded_bits) < 64  # the coder's flush and rounding
    assert 0 < coded.table_bits < cm.X86_TABLES * 8 / 2  # the tables pack to under half
    # Zeros after zeros are nearly free; the ELF header, new to the model, is not.
    zeros = data.rfind(bytes(64))
    assert coded.bits(zeros, zeros + 64) < coded.bits(0, 64) / 10


def test_the_encoders_check_mode_decodes_as_the_stubs_do(tmp_path):
    """cm.decode (decode.h, the stubs' decoder, in the encoder) gives back the input of every
    kind, with the x86 filter undone over the code range; a damaged stream fails its check
    (decode.h's cm_check of the decoded bytes), as it does in the stubs."""
    rng = random.Random(9)
    calls = bytes([0xE8, 1, 2, 3, 4, 0xFF, 0x15, 9, 8, 7, 6, 0xE9, 0, 0, 0, 0]) * 500
    data = calls + bytes(rng.getrandbits(8) for _ in range(5_000)) + b"main" * 100 + bytes(300)
    for code in ((0, len(calls)), (0, 0), (7, len(data))):
        coded = cm.encode(data, code, tmp_path)
        assert cm.decode(coded.payload, tmp_path) == data
    damaged = bytearray(coded.payload)
    damaged[len(damaged) // 2] ^= 0x55
    with pytest.raises(SandboxError, match="damaged payload"):
        cm.decode(bytes(damaged), tmp_path)
    with pytest.raises(SandboxError, match="not a payload"):
        cm.decode(b"\xff" * 12, tmp_path)


def test_code_range_is_the_machine_code(tmp_path):
    data = build_program(tmp_path, ECHO).read_bytes()
    lo, hi = cm.code_range(data)
    assert 0 < lo < hi < len(data)
    assert cm.code_range(b"\x7fELF\x02\x01\x01" + bytes(57)) == (0, 0)  # no section headers


def test_stub_is_our_elf_header_and_two_segments(tmp_path):
    """The file's segment is the file, no more (a file cut short then faults in the stub, not
    in exec: tests/unit/test_stub_damaged.py); the tables' segment has no bytes in it."""
    image = stub.stub_image()
    blob = stub.self_extracting(b"payload", image)
    assert blob[:4] == b"\x7fELF" and blob[16] == 2  # an executable
    assert blob.endswith(b"payload" + stub.TAIL) and len(blob) == image.size + 7 + 4
    assert int.from_bytes(blob[0x38:0x3A], "little") == 2  # e_phnum
    headers = [struct.unpack_from("<IIQQQQQQ", blob, 64 + 56 * i) for i in range(2)]
    (_, _, offset, address, _, file_size, memory_size, _), tables = headers
    assert (offset, address, file_size, memory_size) == (0, stub.STUB_BASE, len(blob), len(blob))
    assert tables[5] == 0 and tables[3] == image.memory_start > stub.STUB_BASE + stub.MAX_PAYLOAD
    # The decoder stays small (every byte of it is in the intro): 4,060 with the damage checks,
    # 4,108 with the fallback's /proc path made from its own descriptor number.
    assert image.size <= 4108


def test_tools_are_compiled_once_per_source_hash(tmp_path, monkeypatch):
    monkeypatch.setenv("SANDBOX_CACHE", str(tmp_path / "cache"))
    made: list[Path] = []

    def make(path: Path) -> None:
        made.append(path)
        path.write_text("built")

    first = toolcache.cached("tool", toolcache.content_key(["a"]), make)
    again = toolcache.cached("tool", toolcache.content_key(["a"]), make)
    other = toolcache.cached("tool", toolcache.content_key(["b"]), make)
    assert first == again != other and len(made) == 2 and first.read_text() == "built"
    assert not [p for p in (tmp_path / "cache").iterdir() if p.name.startswith(".")]


def test_a_failed_make_leaves_no_entry(tmp_path, monkeypatch):
    monkeypatch.setenv("SANDBOX_CACHE", str(tmp_path / "cache"))

    def broken(path: Path) -> None:
        raise RuntimeError("gcc broke")

    with pytest.raises(RuntimeError):
        toolcache.cached("tool", "k", broken)
    assert list((tmp_path / "cache").iterdir()) == []
