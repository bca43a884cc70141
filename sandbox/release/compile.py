"""Compile the C player (`sandbox/player/*.c`) with the generated data, using the system's gcc.

Two builds from one source: the size build (what `sandbox release` ships) and a checked build
(`-O1 -g -fsanitize=address,undefined`) that the tests run once. Both use
`-std=c11 -Wall -Wextra -Werror`.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from sandbox.errors import SandboxError

PLAYER_DIR = Path(__file__).resolve().parent.parent / "player"
WARNINGS = ("-std=c11", "-Wall", "-Wextra", "-Werror", "-D_GNU_SOURCE")
# Safe at any size (see DESIGN notes): sections per function so the linker drops dead code,
# no unwind tables, no stack protector, no PIE/PLT indirection.
SIZE_FLAGS = (
    "-Os",
    "-ffunction-sections",
    "-fdata-sections",
    "-fno-asynchronous-unwind-tables",
    "-fno-unwind-tables",
    "-fno-stack-protector",
    "-fomit-frame-pointer",
    "-fvisibility=hidden",
    "-fno-plt",
    "-no-pie",
    "-fno-pie",
    "-Wl,--gc-sections",
    "-Wl,--hash-style=gnu",
    "-Wl,-O1",
    "-Wl,--build-id=none",
)
CHECKED_FLAGS = ("-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined")
LIBS = ("-lEGL", "-lGL", "-lX11", "-lasound", "-lpthread", "-lm")


def player_sources(player_dir: Path = PLAYER_DIR) -> list[Path]:
    """The player's C files, in a fixed order."""
    return sorted(player_dir.glob("*.c"))


def find_gcc() -> str:
    gcc = shutil.which("gcc")
    if gcc is None:
        raise SandboxError("gcc not found: install the Debian package gcc (and libc6-dev)")
    return gcc


def compile_player(
    data_c: Path, out: Path, checked: bool = False, player_dir: Path = PLAYER_DIR
) -> Path:
    """Compile the player and `data_c` into the executable `out`; SandboxError with gcc's
    message (and the Debian package to install for a missing header or library)."""
    flags = CHECKED_FLAGS if checked else SIZE_FLAGS
    command = [
        find_gcc(),
        *WARNINGS,
        *flags,
        f"-I{player_dir}",
        *map(str, player_sources(player_dir)),
        str(data_c),
        "-o",
        str(out),
        *LIBS,
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SandboxError(explain_compiler_error(result.stderr))
    return out


# A missing header or library names the Debian package that provides it.
PACKAGES = {
    "EGL/egl.h": "libegl-dev",
    "GL/gl.h": "libgl-dev",
    "GL/glcorearb.h": "libgl-dev",
    "X11/Xlib.h": "libx11-dev",
    "alsa/asoundlib.h": "libasound2-dev",
    "-lEGL": "libegl-dev",
    "-lGL": "libgl-dev",
    "-lX11": "libx11-dev",
    "-lasound": "libasound2-dev",
    "stdio.h": "libc6-dev",
}


def explain_compiler_error(stderr: str) -> str:
    """gcc's error output, led by the Debian package to install when a header/library is missing."""
    for needle, package in PACKAGES.items():
        if needle in stderr and ("No such file" in stderr or "cannot find" in stderr):
            return f"{needle} is missing: install the Debian package {package}\n{stderr.strip()}"
    return f"the player did not compile:\n{stderr.strip()}"
