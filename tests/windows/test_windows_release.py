"""`sandbox release --target windows`: DIR/intro.exe (the PE stub with the packed player, at
most 64 KiB) and DIR/intro-unpacked.exe beside it, a size table that adds up, imports from
system DLLs only; the stub's decoder (built for the host from the same source) and the call
filter undo exactly what the packer did; a missing cross-compiler names its Debian package.
"""

from __future__ import annotations

import os
import random
import re
import subprocess
import sys
from pathlib import Path

from sandbox.cli import build_parser
from sandbox.release.compile import WARNINGS, find_gcc
from sandbox.release.pack_pe import STUB_DIR, absolute_calls, code_range, smallest_payload
from sandbox.release.sizes import LIMIT, format_table
from sandbox.release.windows import MINGW_PACKAGE

SYSTEM_DLLS = {"kernel32.dll", "user32.dll", "gdi32.dll", "opengl32.dll", "winmm.dll", "msvcrt.dll"}


def imported_dlls(exe: Path) -> set[str]:
    """The DLLs a PE file imports (binutils' objdump for MinGW)."""
    dump = subprocess.run(
        ["x86_64-w64-mingw32-objdump", "-p", str(exe)], capture_output=True, text=True, check=True
    ).stdout
    return {name.lower() for name in re.findall(r"DLL Name: (\S+)", dump)}


def test_packed_exe_fits_and_its_table_adds_up(windows_release):
    table, packed = windows_release.table, windows_release.packed
    assert packed.read_bytes()[:2] == b"MZ" and windows_release.unpacked.read_bytes()[:2] == b"MZ"
    assert table.total == packed.stat().st_size <= LIMIT
    assert table.elf == windows_release.unpacked.stat().st_size
    assert sum(row.packed for row in table.rows) == table.payload
    assert sum(row.raw for row in table.rows) == table.elf
    assert 1_000 < table.stub < 8_000, "the stub: headers, decoder, loader"
    text = format_table(table)
    for label in ("code + PE", "render", "stub (decoder, loader)", "total (intro.exe)"):
        assert label in text
    print(f"\n{text}")


def test_only_system_dlls_are_imported(windows_release):
    assert imported_dlls(windows_release.unpacked) <= SYSTEM_DLLS
    assert "opengl32.dll" in imported_dlls(windows_release.unpacked)
    assert imported_dlls(windows_release.packed) == {"kernel32.dll"}


def test_the_stub_decoder_undoes_the_packer(windows_release, tmp_path):
    """lzma_decode.c built for the host decodes the payload the packer chose; undoing the
    call filter gives the player's file byte for byte; a damaged stream is refused."""
    exe = windows_release.unpacked.read_bytes()
    payload = smallest_payload(exe)
    driver = tmp_path / "decode.c"
    driver.write_text(
        '#include <stdio.h>\n#include <stdlib.h>\n#include "lzma_decode.h"\n'
        "int main(int argc, char **argv) {\n"
        "    static unsigned char in[1 << 20], out[1 << 22];\n"
        "    size_t n = fread(in, 1, sizeof in, stdin), size = strtoul(argv[1], 0, 10);\n"
        "    if (argc != 4 || lzma_decode(in, n, out, size, atoi(argv[2]), 0, atoi(argv[3])))\n"
        "        return 1;\n"
        "    return fwrite(out, 1, size, stdout) != size;\n}\n"
    )
    decoder = tmp_path / "decode"
    command = [find_gcc(), *WARNINGS, "-O1", f"-I{STUB_DIR}", str(driver)]
    subprocess.run([*command, str(STUB_DIR / "lzma_decode.c"), "-o", str(decoder)], check=True)
    args = [str(decoder), str(payload.unpacked_size), str(payload.lc), str(payload.pb)]
    decoded = subprocess.run(args, input=payload.stream, capture_output=True, check=True).stdout
    restored = absolute_calls(decoded, payload.call_start, payload.call_end, decode=True)
    assert restored == exe
    damaged = bytearray(payload.stream)
    damaged[len(damaged) // 2] ^= 0x55
    result = subprocess.run(args, input=bytes(damaged), capture_output=True)
    assert result.returncode != 0 or result.stdout != decoded


def test_call_filter_round_trips_and_makes_calls_repeat():
    rng = random.Random(7)
    data = bytes(rng.randrange(256) for _ in range(20_000)) + b"\xe8\x01\x02"
    assert absolute_calls(absolute_calls(data, 0, len(data)), 0, len(data), decode=True) == data
    # Two calls of one function from different places: the same five bytes once filtered.
    code = bytearray(64)
    code[0:5] = b"\xe8" + (40 - 5).to_bytes(4, "little", signed=True)
    code[20:25] = b"\xe8" + (40 - 25).to_bytes(4, "little", signed=True)
    filtered = absolute_calls(bytes(code), 0, 64)
    assert filtered[0:5] == filtered[20:25] == b"\xe8" + (40).to_bytes(4, "little")


def test_code_range_is_the_text_section(windows_release):
    exe = windows_release.unpacked.read_bytes()
    start, end = code_range(exe)
    assert 0 < start < end < len(exe)


def test_linux_stays_the_default_target():
    parser = build_parser()
    assert parser.parse_args(["release", "--out", "d"]).target == "linux"
    assert parser.parse_args(["release", "--out", "d", "--target", "windows"]).target == "windows"
    assert parser.parse_args(["budget", "--target", "windows"]).target == "windows"


def test_a_missing_cross_compiler_names_its_debian_package(tmp_path):
    """With gcc and strip on PATH but no MinGW, the build stops before any work."""
    tools = tmp_path / "bin"
    tools.mkdir()
    for name in ("gcc", "strip"):
        (tools / name).symlink_to(f"/usr/bin/{name}")
    env = {**os.environ, "PATH": str(tools)}
    command = [sys.executable, "-m", "sandbox", "release", "--target", "windows"]
    result = subprocess.run(
        [*command, "--out", str(tmp_path / "out")], capture_output=True, text=True, env=env
    )
    assert result.returncode != 0
    assert MINGW_PACKAGE in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()
