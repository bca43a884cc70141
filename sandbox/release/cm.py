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

from sandbox.errors import SandboxError
from sandbox.release import elf
from sandbox.release.compile import find_gcc
from sandbox.release.toolcache import cached, compiler_identity, content_key

PACKER_DIR = Path(__file__).resolve().parent / "packer"
ENCODER_FLAGS = ("-std=c11", "-O2", "-fwrapv", "-Wall", "-Wextra", "-Werror")
HEADER_BYTES = 12  # the payload's size and code range, ahead of the coded bits


@dataclass(frozen=True)
class Coded:
    """A coded input: the stub's payload and the bits each input byte cost."""

    payload: bytes
    costs: np.ndarray  # float32, one per input byte

    def bits(self, start: int, end: int) -> float:
        """Bits the coder spent on input bytes [start, end)."""
        return float(self.costs[start:end].sum(dtype=np.float64))


def encoder() -> Path:
    """The encoder executable, compiled on first use."""
    gcc = find_gcc()
    sources = [PACKER_DIR / "model.h", PACKER_DIR / "encode.c"]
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


def encode(data: bytes, code: tuple[int, int], folder: Path) -> Coded:
    """`data` coded for the stub, with the x86 filter over the file range `code` (the coder's
    files in a temporary folder inside `folder`)."""
    with tempfile.TemporaryDirectory(prefix="intro-cm-", dir=folder) as folder:
        work = Path(folder)
        (work / "in").write_bytes(data)
        command = [str(encoder()), *(str(work / n) for n in ("in", "out", "costs"))]
        result = subprocess.run([*command, str(code[0]), str(code[1])], capture_output=True)
        if result.returncode != 0:
            message = result.stderr.decode(errors="replace").strip()
            raise SandboxError(f"the packer failed: {message}")
        payload = (work / "out").read_bytes()
        costs = np.fromfile(work / "costs", dtype=np.float32)
    if len(costs) != len(data):
        raise SandboxError("the packer wrote costs for the wrong number of bytes")
    return Coded(payload, costs)
