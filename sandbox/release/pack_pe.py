"""Pack the Windows player into one executable: a stub of ours (sandbox/player/stub_win32/)
that decodes the player's PE file in memory, maps it as the Windows loader would and runs it.
Nothing is written to disk.

The payload is the PE file as a raw LZMA1 stream (Python's lzma at preset 9e; the stub's
decoder, lzma_decode.c, is written here), after a call filter over the code section: each
`E8 rel32` call gets its target as an absolute offset, so every call of one function is the
same five bytes. The literal/position bits are tuned per build, and the filter is kept only
where it makes the stream smaller. The stub is freestanding (kernel32 only) at a fixed base
below the player's, and the player has no TLS (its own entry point, no MinGW start files),
which the stub would otherwise have to run.
"""

from __future__ import annotations

import itertools
import lzma
import struct
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from sandbox.atomic import write_atomic
from sandbox.errors import SandboxError
from sandbox.release.compile import PLAYER_DIR, WARNINGS

STUB_DIR = PLAYER_DIR / "stub_win32"
STUB_SOURCES = ("stub.c", "lzma_decode.c")
LITERAL_CONTEXT_BITS = range(0, 5)  # lc + lp must stay within the decoder's LZMA_MAX_LC_LP (4)
POSITION_BITS = range(0, 3)
STUB_FLAGS = (
    "-Os",
    "-ffreestanding",  # no C runtime: the stub's own loops, kernel32 for the rest
    "-nostdlib",
    "-fno-tree-loop-distribute-patterns",  # no memcpy/memset calls made out of the loops
    "-fno-asynchronous-unwind-tables",
    "-fno-unwind-tables",
    "-fno-stack-protector",
    "-ffunction-sections",
    "-Wl,--gc-sections",
    "-Wl,-e,stub_start",
    "-Wl,--image-base=0x400000",  # fixed, below the player's preferred 0x140000000
    "-Wl,--disable-dynamicbase",  # so no relocations of its own
    f"-Wl,-T,{STUB_DIR / 'stub.ld'}",  # one section (see stub.ld)
    "-Wl,--subsystem,windows",
    "-s",
)
IMAGE_FILE_MACHINE_AMD64 = 0x8664
# code, initialised data, execute, read, write: stub.ld's one section holds all of them
ALL_IN_ONE_SECTION = 0x00000020 | 0x00000040 | 0x20000000 | 0x40000000 | 0x80000000
TLS_DIRECTORY = 9


@dataclass(frozen=True)
class PeSection:
    name: str
    offset: int  # in the file
    size: int  # raw bytes in the file
    characteristics: int


def pe_sections(data: bytes) -> list[PeSection]:
    """The section table of a PE32+ file; SandboxError for anything else."""
    if data[:2] != b"MZ":
        raise SandboxError("not a PE file (no MZ header)")
    nt = struct.unpack_from("<I", data, 0x3C)[0]
    if data[nt : nt + 4] != b"PE\0\0":
        raise SandboxError("not a PE file (no PE signature)")
    machine, count = struct.unpack_from("<HH", data, nt + 4)
    if machine != IMAGE_FILE_MACHINE_AMD64 or struct.unpack_from("<H", data, nt + 24)[0] != 0x20B:
        raise SandboxError("the stub loads x86-64 (PE32+) executables only")
    table = pe_section_table(data)
    sections = []
    for i in range(count):
        raw = struct.unpack_from("<8sIIIIIIHHI", data, table + 40 * i)
        name = raw[0].rstrip(b"\0").decode("ascii", "replace")
        sections.append(PeSection(name, raw[4], raw[3], raw[9]))
    return sections


def has_tls(data: bytes) -> bool:
    """Whether the PE file has a TLS directory (callbacks the stub does not run)."""
    nt = struct.unpack_from("<I", data, 0x3C)[0]
    directories = nt + 24 + 112  # PE32+ optional header: 112 bytes before the directories
    rva, size = struct.unpack_from("<II", data, directories + 8 * TLS_DIRECTORY)
    return bool(rva and size)


def pe_section_table(data: bytes) -> int:
    """The file offset of a PE file's section table."""
    nt = struct.unpack_from("<I", data, 0x3C)[0]
    return nt + 24 + struct.unpack_from("<H", data, nt + 20)[0]


def code_range(data: bytes) -> tuple[int, int]:
    """The file range of the first executable section (the player's code)."""
    for section in pe_sections(data):
        if section.characteristics & 0x20000000:  # IMAGE_SCN_MEM_EXECUTE
            return section.offset, section.offset + section.size
    raise SandboxError("the PE file has no code section")


def absolute_calls(data: bytes, start: int, end: int, decode: bool = False) -> bytes:
    """The call filter (and, with `decode`, its inverse, as stub.c's restore_calls): in
    [start, end), each E8 byte's next four bytes, a little-endian rel32, become the call's
    target (rel32 + the offset after the instruction), modulo 2**32; the scan skips them."""
    out = bytearray(data)
    i = start
    while i + 5 <= end:
        if out[i] == 0xE8:
            value = struct.unpack_from("<I", out, i + 1)[0]
            step = -(i + 5) if decode else i + 5
            struct.pack_into("<I", out, i + 1, (value + step) & 0xFFFFFFFF)
            i += 5
        else:
            i += 1
    return bytes(out)


def _lzma1(size: int, lc: int, pb: int) -> dict:
    return {
        "id": lzma.FILTER_LZMA1,
        "preset": 9 | lzma.PRESET_EXTREME,
        "dict_size": max(1 << 16, 1 << (size - 1).bit_length()),
        "lc": lc,
        "lp": 0,
        "pb": pb,
        "nice_len": 273,
    }


def raw_lzma(data: bytes, lc: int, pb: int) -> bytes:
    """`data` as a raw LZMA1 stream at preset 9e with the given literal/position bits."""
    return lzma.compress(data, format=lzma.FORMAT_RAW, filters=[_lzma1(len(data), lc, pb)])


@dataclass(frozen=True)
class Payload:
    """The packed player and what the stub needs to unpack it."""

    stream: bytes
    unpacked_size: int
    lc: int
    pb: int
    call_start: int  # the call filter's range; empty when the filter did not pay
    call_end: int

    @property
    def options(self) -> str:
        calls = "E8 call filter + " if self.call_end > self.call_start else ""
        return f"{calls}raw lzma1 preset 9e, lc={self.lc} lp=0 pb={self.pb}"


def smallest_payload(exe: bytes) -> Payload:
    """The smallest stream of the PE file `exe` over the lc/pb grid, with and without the
    call filter."""
    start, end = code_range(exe)
    best = None
    for (lo, hi), lc, pb in itertools.product(
        ((start, end), (0, 0)), LITERAL_CONTEXT_BITS, POSITION_BITS
    ):
        stream = raw_lzma(absolute_calls(exe, lo, hi), lc, pb)
        if best is None or len(stream) < len(best.stream):
            best = Payload(stream, len(exe), lc, pb, lo, hi)
    return best


def smallest_stream(data: bytes) -> bytes:
    """`data` alone as the smallest raw LZMA1 stream over the lc/pb grid (the size table's
    figure for a data part)."""
    grid = itertools.product(LITERAL_CONTEXT_BITS, POSITION_BITS)
    return min((raw_lzma(data, lc, pb) for lc, pb in grid), key=len)


def unpack(payload: Payload) -> bytes:
    """What the stub makes of `payload` (liblzma's decoder here, the stub's in the tests)."""
    filters = [_lzma1(payload.unpacked_size, payload.lc, payload.pb)]
    data = lzma.decompress(payload.stream, format=lzma.FORMAT_RAW, filters=filters)
    return absolute_calls(
        data[: payload.unpacked_size], payload.call_start, payload.call_end, decode=True
    )


def payload_source(payload: Payload) -> str:
    """payload.c: the stream and its PayloadInfo (stub.h)."""
    stream = payload.stream
    body = ",\n".join(",".join(map(str, stream[i : i + 32])) for i in range(0, len(stream), 32))
    info = (
        f"{len(payload.stream)}u, {payload.unpacked_size}u, {payload.lc}, 0, {payload.pb}, "
        f"{payload.call_start}u, {payload.call_end}u"
    )
    return (
        '/* Generated by sandbox/release/pack_pe.py: do not edit. */\n#include "stub.h"\n'
        f"const PayloadInfo payload_info = {{{info}}};\n"
        f"const unsigned char payload[] = {{\n{body or '0'}\n}};\n"
    )


def compile_stub(payload: Payload, out: Path, gcc: str) -> Path:
    """Build the stub with `payload` inside into the executable `out`."""
    with tempfile.TemporaryDirectory(prefix="intro-stub-") as folder:
        source = Path(folder) / "payload.c"
        source.write_text(payload_source(payload))
        command = [
            gcc,
            *WARNINGS,
            *STUB_FLAGS,
            f"-I{STUB_DIR}",
            *(str(STUB_DIR / name) for name in STUB_SOURCES),
            str(source),
            "-o",
            str(out),
            "-lkernel32",
        ]
        result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SandboxError(f"the Windows stub did not compile:\n{result.stderr.strip()}")
    # ld gives the section its name's flags (data); the stub's code runs from it too.
    data = bytearray(out.read_bytes())
    struct.pack_into("<I", data, pe_section_table(data) + 36, ALL_IN_ONE_SECTION)
    out.write_bytes(data)
    return out


@dataclass(frozen=True)
class PackedPe:
    """The packed executable's parts: the stub (all of it but the stream) and the stream."""

    stub: int
    payload: int
    options: str


def pack_pe(exe: Path, out: Path, gcc: str) -> PackedPe:
    """Write the packed `out` from the player's PE file `exe`: the stub with the payload."""
    data = exe.read_bytes()
    if has_tls(data):
        raise SandboxError(f"{exe} has a TLS directory, which the stub does not run", exe)
    payload = smallest_payload(data)
    if unpack(payload) != data:
        raise AssertionError("the packed player does not round-trip")  # never expected
    with tempfile.TemporaryDirectory(prefix="intro-pack-") as folder:
        built = compile_stub(payload, Path(folder) / "intro.exe", gcc)
        packed = built.read_bytes()
    write_atomic(out, packed)
    return PackedPe(len(packed) - len(payload.stream), len(payload.stream), payload.options)
