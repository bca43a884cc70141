"""The Windows build of the player: the same C sources with `platform/win32.c`, cross-compiled
with MinGW-w64 (Debian's gcc-mingw-w64-x86-64) into a PE executable that links only to system
DLLs every Windows 10+ has (kernel32, user32, gdi32, opengl32, winmm, msvcrt).

The C is the Linux build's, rewritten with the same release names (sandbox/release/names.py)
and calling GL through gl_functions.h's pointers, which platform/win32.c looks up by name
(opengl32.dll exports only OpenGL 1.1).
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Sequence
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.release.compile import (
    CODE_FLAGS,
    PLAYER_DIR,
    WARNINGS,
    find_tool,
    player_includes,
    rewritten_sources,
)
from sandbox.release.names import ReleaseNames
from sandbox.release.pack_pe import PackedPe, pack_pe

MINGW_PACKAGE = "gcc-mingw-w64-x86-64"
MINGW_GCC = "x86_64-w64-mingw32-gcc"
MINGW_INCLUDE = Path("/usr/x86_64-w64-mingw32/include")

# The C runtime is msvcrt.dll's own: MinGW's C99 stdio replacement (__USE_MINGW_ANSI_STDIO,
# which _GNU_SOURCE would switch on) is tens of KB of code in the executable.
WINDOWS_DEFINES = ("-D__USE_MINGW_ANSI_STDIO=0",)
# The test faces (--still, --wav, --obj, --state: app/main.c), which intro.exe does not carry: only
# the tests' faces build of the same sources (build_release(faces=True)) has them.
FACES_DEFINE = "-DINTRO_FACES"
# The size build's flags, as for Linux (sandbox/release/compile.py explains each) where
# the PE linker has them; no start files: platform/win32.c has its own entry point.
WINDOWS_SIZE_FLAGS = (
    *CODE_FLAGS,  # 64,512 -> 60,928 bytes of intro.exe against -Os alone
    "-ffunction-sections",
    "-fdata-sections",
    "-fno-asynchronous-unwind-tables",
    "-fno-unwind-tables",
    "-fno-stack-protector",
    "-fomit-frame-pointer",
    "-fno-math-errno",  # sqrt as one instruction (errno is never read; results are the same)
    "-nostartfiles",
    "-Wl,-e,intro_start",
    "-Wl,--gc-sections",
    "-Wl,--disable-dynamicbase",  # loaded at its fixed base (the stub maps it there), so
    "-Wl,--disable-reloc-section",  # no relocation table
    "-Wl,--no-insert-timestamp",  # the same sources give the same file
    "-Wl,--stack,8388608",  # Linux's 8 MiB main stack, not Windows' 1 MiB default
    "-mwindows",  # a GUI program: no console window of its own (stdio still reaches a parent's)
)
WINDOWS_LIBS = ("-lopengl32", "-lgdi32", "-lwinmm", "-luser32", "-lkernel32", "-lmsvcrt", "-lgcc")


def find_mingw() -> str:
    """The MinGW-w64 cross-compiler; SandboxError naming its Debian package if absent."""
    return find_tool(MINGW_GCC, MINGW_PACKAGE)


def compile_windows(
    data: Sequence[Path],
    out: Path,
    player_dir: Path = PLAYER_DIR,
    names: ReleaseNames | None = None,
    param_salt: int | None = None,
    faces: bool = False,
) -> Path:
    """Cross-compile the player with the generated data files `data` into the stripped PE
    executable `out` (the release's `names` and parameter hash salt applied as for Linux;
    `faces`: with the test faces, for the tests)."""
    work = out.parent
    code = rewritten_sources(data, player_dir, work, names, param_salt, target="windows")
    command = [
        find_mingw(),
        *WARNINGS,
        *WINDOWS_DEFINES,
        *((FACES_DEFINE,) if faces else ()),
        *WINDOWS_SIZE_FLAGS,
        *player_includes(player_dir, work, target="windows"),
        *map(str, code),
        *map(str, data),
        "-s",  # stripped by the linker: strip would stamp the time into the header again
        "-o",
        str(out),
        *WINDOWS_LIBS,
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SandboxError(f"the Windows player did not compile:\n{result.stderr.strip()}")
    return out


def make_release(
    data: Sequence[Path],
    work: Path,
    step: Callable[[str], None],
    player_dir: Path = PLAYER_DIR,
    names: ReleaseNames | None = None,
    param_salt: int | None = None,
    faces: bool = False,
) -> tuple[Path, PackedPe, Path]:
    """The Windows half of `sandbox release --target windows`, in the build folder `work`:
    intro-unpacked.exe and the packed intro.exe (`faces`: with the test faces); returns the
    unpacked file, the packing and the packed file."""
    step("cross-compiling the player (MinGW-w64, size flags)…")
    exe = compile_windows(data, work / "intro-unpacked.exe", player_dir, names, param_salt, faces)
    step("packing (context mixing behind the PE stub)…")
    output = work / "intro.exe"
    return exe, pack_pe(exe, output, find_mingw()), output
