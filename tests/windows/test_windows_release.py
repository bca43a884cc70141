"""`sandbox release --target windows`: DIR/intro.exe (the PE stub with the packed player, at
most 64 KiB) and DIR/intro-unpacked.exe beside it, a size table that adds up, imports from
system DLLs only; the payload inside the stub is the context-mixing coder's, and its decoder
(the stubs' decode.h, run by the encoder's check mode) gives back the player byte for byte; a
missing cross-compiler names its Debian package.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from sandbox.cli import build_parser
from sandbox.release import cm
from sandbox.release.build import build_release
from sandbox.release.pack_pe import PACKER, code_range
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
    assert 3_000 < table.stub < 6_000, "the stub: headers, imports, loader, decoder, tables"
    assert table.options == PACKER
    text = format_table(table)
    for label in ("code + PE", "render", "stub (decoder, loader)", "total (intro.exe)"):
        assert label in text
    print(f"\n{text}")


def test_only_system_dlls_are_imported(windows_release):
    assert imported_dlls(windows_release.unpacked) <= SYSTEM_DLLS
    assert "opengl32.dll" in imported_dlls(windows_release.unpacked)
    assert imported_dlls(windows_release.packed) == {"kernel32.dll"}


def test_the_stub_decodes_its_payload_to_the_player(windows_release, tmp_path):
    """intro.exe carries the coder's stream of the player (x86 filter and model over the code
    section), which the stubs' decoder turns back into the player's file byte for byte."""
    exe = windows_release.unpacked.read_bytes()
    coded = cm.encode(exe, code_range(exe), tmp_path)
    assert coded.payload in windows_release.packed.read_bytes()
    assert cm.decode(coded.payload, tmp_path) == exe
    # The table's payload is that stream less the opcode tables, which it counts in the stub.
    assert windows_release.table.payload == len(coded.payload) - round(coded.table_bits / 8)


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


def test_the_same_project_gives_the_same_files(windows_release, tmp_path):
    """No build time in either PE header (the linker's stamp is off, and nothing strips after
    it), so a release can be checked against another build of the same project."""
    build_release(tmp_path, target="windows", progress=lambda line: None)
    assert (tmp_path / "intro-unpacked.exe").read_bytes() == windows_release.unpacked.read_bytes()
    assert (tmp_path / "intro.exe").read_bytes() == windows_release.packed.read_bytes()
