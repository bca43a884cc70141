"""The packed intro's file: our own ELF header and two program headers, the stub's code
(sandbox/release/packer/stub.S, x86-64 assembly of ours that decodes exactly what model.h's C
codes; assembled and linked once per source hash), then the payload.

Two loadable segments: the whole file from offset 0 at STUB_BASE (headers, code, the payload
right after the code, where the stub's `payload` symbol points, and four zero bytes the decoder
may read past the bits), readable, writable and executable, its size in memory the file's own;
and the stub's zeroed tables (`.bss`, at a fixed address the linker script puts above any
payload), which no byte of the file backs. A file cut short then faults only when the stub
reads past its real end (which the stub reports as a damaged file), not inside the kernel's
exec, as zeroing a tail in the file's own segment would. No section headers (nothing reads them
at run time).
"""

from __future__ import annotations

import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.release import elf
from sandbox.release.cm import PACKER_DIR
from sandbox.release.compile import find_gcc
from sandbox.release.toolcache import cached, compiler_identity, content_key

STUB_BASE = 0x400000
HEADERS = 64 + 2 * 56  # the ELF header and two program headers (stub.ld starts after them)
TAIL = bytes(4)  # read by the decoder past the bits' end (decode.h)
MAX_PAYLOAD = 0x400000 - 0x1000  # stub.ld puts .bss at STUB_BASE + 4 MiB
STUB_FLAGS = (  # stub.S goes through cpp (for model_constants.h), then GNU as
    "-nostdlib",
    "-static",
    "-no-pie",
    "-Wa,--fatal-warnings",
    "-Wl,--build-id=none",
    "-Wl,--no-warn-rwx-segments",
)


@dataclass(frozen=True)
class StubImage:
    """The stub's bytes from HEADERS up to its `payload` symbol, and where things are."""

    image: bytes
    entry: int  # address of _start
    memory_start: int  # .bss: the tables' segment, memory_start to memory_end
    memory_end: int

    @property
    def size(self) -> int:
        """Bytes the stub adds ahead of the payload, its headers included."""
        return HEADERS + len(self.image)


def stub_elf() -> Path:
    """The linked stub (an ELF file of its own, read by `stub_image`), compiled on first use."""
    gcc = find_gcc()
    sources = [PACKER_DIR / n for n in ("model_constants.h", "stub.S", "stub.ld")]
    key = content_key([compiler_identity(gcc), " ".join(STUB_FLAGS), *sources])

    def make(path: Path) -> None:
        script = f"-Wl,-T,{PACKER_DIR / 'stub.ld'}"
        command = [gcc, *STUB_FLAGS, script, str(PACKER_DIR / "stub.S"), "-o", str(path)]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise SandboxError(f"the packer's stub did not compile:\n{result.stderr.strip()}")

    return cached("cm-stub", key, make)


def stub_image() -> StubImage:
    """The stub's code and data as they go into the packed file."""
    blob = stub_elf().read_bytes()
    found = {s.name: s for s in elf.sections(blob)}
    names = {s.name: s.value for s in elf.symbols(blob)}
    image, bss = found[".image"], found[".bss"]
    if image.address < STUB_BASE + HEADERS or names["payload"] > image.address + image.size:
        raise SandboxError("the stub's layout is not what stub.ld describes")
    start = image.address - STUB_BASE - HEADERS
    code = b"\0" * start + blob[image.offset : image.offset + image.size]
    code = code.ljust(names["payload"] - STUB_BASE - HEADERS, b"\0")
    return StubImage(code, names["_start"], bss.address, bss.address + bss.size)


def self_extracting(payload: bytes, stub: StubImage | None = None) -> bytes:
    """The packed intro: headers, the stub, `payload`."""
    stub = stub or stub_image()
    if len(payload) > MAX_PAYLOAD:
        raise SandboxError(f"the packed intro's payload is over {MAX_PAYLOAD:,} bytes")
    file_size = stub.size + len(payload) + len(TAIL)
    ident = b"\x7fELF" + bytes([2, 1, 1, 0]) + bytes(8)  # 64-bit, little-endian, SysV
    header = ident + struct.pack(
        "<HHIQQQIHHHHHH",
        2,  # e_type: an executable
        62,  # e_machine: x86-64
        1,  # e_version
        stub.entry,
        64,  # e_phoff: the program header follows
        0,  # e_shoff: no section headers
        0,  # e_flags
        64,  # e_ehsize
        56,  # e_phentsize
        2,  # e_phnum
        64,  # e_shentsize
        0,  # e_shnum
        0,  # e_shstrndx
    )
    load = struct.pack(
        "<IIQQQQQQ",
        1,  # PT_LOAD
        7,  # read, write, execute
        0,  # from the start of the file
        STUB_BASE,
        STUB_BASE,
        file_size,
        file_size,  # nothing to zero in it: a short file must not fault inside exec
        0x1000,
    )
    tables = struct.pack(
        "<IIQQQQQQ",
        1,  # PT_LOAD
        6,  # read, write
        0,
        stub.memory_start,
        stub.memory_start,
        0,  # no bytes of the file
        stub.memory_end - stub.memory_start,
        0x1000,
    )
    return header + load + tables + stub.image + payload + TAIL
