"""Compile the C player (`sandbox/player/*.c`) with the generated data, using the system's gcc.

Two builds from one source: the size build (what `sandbox release` ships) and a checked build
(`-O1 -g -fsanitize=address,undefined`) that the tests run once. Both use
`-std=c11 -Wall -Wextra -Werror`.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

from sandbox.errors import SandboxError

PLAYER_DIR = Path(__file__).resolve().parent.parent / "player"
WARNINGS = ("-std=c11", "-Wall", "-Wextra", "-Werror", "-D_GNU_SOURCE")
# The size build's flags, all safe at any size (none changes what the code computes):
SIZE_FLAGS = (
    "-Os",  # favour size over speed
    "-ffunction-sections",  # one section per function and per datum, so that
    "-fdata-sections",  # --gc-sections can drop whatever nothing references
    "-fno-asynchronous-unwind-tables",  # no .eh_frame: C needs no unwinding
    "-fno-unwind-tables",
    "-fno-stack-protector",  # no canary code in every function
    "-fomit-frame-pointer",
    "-fvisibility=hidden",  # nothing exported from the executable
    "-fno-plt",  # library calls through the GOT, no PLT stubs
    "-no-pie",  # a fixed load address: no relocations of our own code and data
    "-fno-pie",
    "-Wl,--gc-sections",
    "-Wl,--hash-style=gnu",  # one symbol hash table, not two
    "-Wl,-O1",
    "-Wl,--build-id=none",  # no build-id note
    "-Wl,-z,noseparate-code",  # no page of padding between the headers, code and data
)
# UBSan's default set leaves out float-to-int conversions that overflow: asked for by name.
CHECKED_FLAGS = (
    "-O1",
    "-g",
    "-fno-omit-frame-pointer",
    "-fsanitize=address,undefined,float-cast-overflow",
)
LIBS = ("-lEGL", "-lGL", "-lX11", "-lasound", "-lpthread", "-lm")


# Each target's platform file; the rest of the player is shared by every target.
PLATFORM_FILES = {"linux": "platform_linux.c", "windows": "platform_win32.c"}


def player_sources(player_dir: Path = PLAYER_DIR, target: str = "linux") -> list[Path]:
    """The player's C files for `target`, in a fixed order: the shared ones and its platform's."""
    others = {name for key, name in PLATFORM_FILES.items() if key != target}
    return sorted(p for p in player_dir.glob("*.c") if p.name not in others)


def find_tool(name: str, package: str) -> str:
    """The path of the build tool `name`; SandboxError naming its Debian package if absent."""
    path = shutil.which(name)
    if path is None:
        raise SandboxError(f"{name} not found: install the Debian package {package}")
    return path


def find_gcc() -> str:
    return find_tool("gcc", "gcc (and libc6-dev)")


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


# Only what is there at run time on a desktop goes into the size build; the rest is gone.
STRIP_SECTIONS = (".comment", ".eh_frame", ".eh_frame_hdr", ".note.gnu.property", ".note.ABI-tag")


def strip_elf(elf: Path, out: Path) -> Path:
    """`strip -s -R ...`: the symbol tables, unwinding tables and notes removed (binutils)."""
    removed = [arg for section in STRIP_SECTIONS for arg in ("-R", section)]
    command = [find_tool("strip", "binutils"), "-s", *removed, str(elf), "-o", str(out)]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SandboxError(f"strip failed:\n{result.stderr.strip()}", elf)
    return out


# A missing header (by its folder) or library names the Debian package that provides it.
HEADER_PACKAGES = {
    "EGL/": "libegl-dev",
    "GL/": "libgl-dev",
    "X11/": "libx11-dev",
    "alsa/": "libasound2-dev",
}
LIBRARY_PACKAGES = {
    "EGL": "libegl-dev",
    "GL": "libgl-dev",
    "X11": "libx11-dev",
    "asound": "libasound2-dev",
}
MISSING_HEADER = re.compile(r"fatal error: ([\w./+-]+): No such file or directory")
MISSING_LIBRARY = re.compile(r"cannot find -l([\w+-]+)")


def explain_compiler_error(stderr: str) -> str:
    """gcc's error output, led by the Debian package to install when a header/library is missing."""
    header = MISSING_HEADER.search(stderr)
    if header:
        name = header.group(1)
        package = next((p for d, p in HEADER_PACKAGES.items() if name.startswith(d)), "libc6-dev")
        return f"{name} is missing: install the Debian package {package}\n{stderr.strip()}"
    library = MISSING_LIBRARY.search(stderr)
    if library:
        name = library.group(1)
        package = LIBRARY_PACKAGES.get(name, "libc6-dev")
        return f"lib{name} is missing: install the Debian package {package}\n{stderr.strip()}"
    return f"the player did not compile:\n{stderr.strip()}"
