"""The intro's packer: a context-mixing coder of our own (sandbox/release/packer/model.h).

The encoder is C, compiled here once per source hash (sandbox/release/toolcache.py) from the
very model source the stub decodes with, so the two sides cannot drift: a Python twin of the
model would have to match it bit for bit in every rounding. It writes the stub's payload and
the bits it spent on each input byte, which the size profile sums per function and data part.
"""

from __future__ import annotations

import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.core.errors import SandboxError
from sandbox.release import elf
from sandbox.release.compile import find_gcc
from sandbox.release.toolcache import cached, compiler_identity, content_key

PACKER_DIR = Path(__file__).resolve().parent / "packer"
ENCODER_FLAGS = ("-std=c11", "-O2", "-fwrapv", "-Wall", "-Wextra", "-Werror")
HEADER_BYTES = 16  # the payload's size, code range and check, ahead of the coded bits


# The model's instruction tables (model.h, X86), coded ahead of the file: a nibble per opcode
# of the one-byte map, then of the 0F map; bit 0: a ModRM byte follows; bits 1-2: the
# immediate (0 none, 1 one byte, 2 four or two after 66, 3 four or eight after REX.W).
_MODRM_1 = {*range(0x62, 0x64), 0x69, 0x6B, *range(0x80, 0x90), 0xC0, 0xC1, *range(0xC4, 0xC8),
            *range(0xD0, 0xD4), *range(0xD8, 0xE0), 0xF6, 0xF7, 0xFE, 0xFF}  # fmt: skip
_IMM8_1 = {0x6A, 0x6B, *range(0x70, 0x80), 0x80, 0x82, 0x83, 0xA8, *range(0xB0, 0xB8), 0xC0, 0xC1,
           0xC6, 0xCD, 0xD4, 0xD5, *range(0xE0, 0xE8), 0xEB}  # fmt: skip
_IMM32_1 = {0x68, 0x69, 0x81, 0xA9, 0xC7, 0xE8, 0xE9}
_NO_MODRM_2 = {*range(0x05, 0x0A), 0x0B, 0x0E, *range(0x30, 0x38), 0x77, *range(0x80, 0x90),
               0xA0, 0xA1, 0xA2, 0xA8, 0xA9, 0xAA, *range(0xC8, 0xD0)}  # fmt: skip
_IMM8_2 = {0x70, 0x71, 0x72, 0x73, 0xA4, 0xAC, 0xBA, 0xC2, 0xC4, 0xC5, 0xC6}


def _one_byte_entry(op: int) -> int:
    if op < 0x40:  # the ALU ops: r/m forms take ModRM; AL/eAX forms an immediate
        return 1 if op & 7 < 4 else 2 if op & 7 == 4 else 4 if op & 7 == 5 else 0
    imm = 1 if op in _IMM8_1 else 2 if op in _IMM32_1 else 3 if 0xB8 <= op <= 0xBF else 0
    return (op in _MODRM_1) | imm << 1


def _escape_entry(op: int) -> int:
    imm = 1 if op in _IMM8_2 else 2 if 0x80 <= op <= 0x8F else 0
    return (op not in _NO_MODRM_2) | imm << 1


def x86_tables() -> bytes:
    """What the model's X86 reads its opcode facts from (X86_TABLES bytes)."""
    nibbles = [_one_byte_entry(op) for op in range(256)] + [_escape_entry(op) for op in range(256)]
    return bytes(nibbles[i] | nibbles[i + 1] << 4 for i in range(0, 512, 2))


X86_TABLES = len(x86_tables())


@dataclass(frozen=True)
class Coded:
    """A coded input: the stub's payload, the bits each input byte cost, and the bits the
    opcode tables coded ahead of it cost (a part of the stub's price)."""

    payload: bytes
    costs: np.ndarray  # float32, one per input byte
    table_bits: float = 0.0

    def bits(self, start: int, end: int) -> float:
        """Bits the coder spent on input bytes [start, end)."""
        return float(self.costs[start:end].sum(dtype=np.float64))


def encoder() -> Path:
    """The encoder executable, compiled on first use."""
    gcc = find_gcc()
    sources = [PACKER_DIR / n for n in ("model_constants.h", "model.h", "decode.h", "encode.c")]
    key = content_key([compiler_identity(gcc), " ".join(ENCODER_FLAGS), *sources])

    def make(path: Path) -> None:
        command = [gcc, *ENCODER_FLAGS, str(PACKER_DIR / "encode.c"), "-o", str(path), "-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise SandboxError(f"the packer's encoder did not compile:\n{result.stderr.strip()}")

    return cached("cm-encode", key, make)


def code_range(blob: bytes) -> tuple[int, int]:
    """The file range of the machine code (.init to .fini) that the x86 filter works on; the
    whole of .text when the others are missing, nothing when the file has no sections."""
    found = {s.name: s for s in elf.sections(blob)}
    code = [found[n] for n in (".init", ".plt", ".text", ".fini") if n in found]
    if not code:
        return 0, 0
    return min(s.offset for s in code), max(s.offset + s.size for s in code)


def _run_encoder(args: list[str]) -> None:
    result = subprocess.run([str(encoder()), *args], capture_output=True)
    if result.returncode != 0:
        message = result.stderr.decode(errors="replace").strip()
        raise SandboxError(f"the packer failed: {message}")


def encode(data: bytes, code: tuple[int, int], folder: Path) -> Coded:
    """`data` coded for the stub (behind the opcode tables), with the x86 filter and model
    over the file range `code` (the coder's files in a temporary folder inside `folder`)."""
    stream = x86_tables() + data
    lo, hi = (X86_TABLES + code[0], X86_TABLES + code[1]) if code[1] > code[0] else (0, 0)
    with tempfile.TemporaryDirectory(prefix="intro-cm-", dir=folder) as folder:
        work = Path(folder)
        (work / "in").write_bytes(stream)
        _run_encoder([*(str(work / n) for n in ("in", "out", "costs")), str(lo), str(hi)])
        payload = (work / "out").read_bytes()
        costs = np.fromfile(work / "costs", dtype=np.float32)
    if len(costs) != len(stream):
        raise SandboxError("the packer wrote costs for the wrong number of bytes")
    tables = float(costs[:X86_TABLES].sum(dtype=np.float64))
    return Coded(payload, costs[X86_TABLES:], tables)


def decode(payload: bytes, folder: Path) -> bytes:
    """What the stubs make of `payload` (the encoder's -d mode runs their decoder, decode.h):
    the file, without the opcode tables."""
    with tempfile.TemporaryDirectory(prefix="intro-cm-", dir=folder) as folder:
        work = Path(folder)
        (work / "payload").write_bytes(payload)
        _run_encoder(["-d", str(work / "payload"), str(work / "file")])
        return (work / "file").read_bytes()
