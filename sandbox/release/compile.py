"""Compile the C player (`sandbox/player/*.c`) with the generated data, using the system's gcc.

Two builds from one source: the size build (what `sandbox release` ships) and a checked build
(`-O1 -g -fsanitize=address,undefined`) that the tests run once. Both use
`-std=c11 -Wall -Wextra -Werror`.

The size build optimises the player's code as one program (link-time optimisation: functions
used once are inlined, unused ones dropped across files), and keeps that compiled code in the
tool cache (sandbox/release/toolcache.py) under a hash of the player's sources and flags: the
data (a person's tuning, shaders, scenes) is compiled on its own and only linked to it, so a
release or a budget measurement after a save recompiles the data alone. The code cannot depend
on the data's contents (they are in objects the link-time optimiser does not see), so what is
linked from the cache is what a fresh build would give. (Letting the optimiser see the data
would fold its counts and constants into the code: 463 bytes smaller packed, measured in
bench/README.md, at the price of recompiling everything after every save.)
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from sandbox.core.errors import SandboxError
from sandbox.release import elf as elffile
from sandbox.release import linux_imports
from sandbox.release.gl_functions import write_header
from sandbox.release.names import ReleaseNames, rewrite_c
from sandbox.release.player_tree import PLAYER_DIR, player_files
from sandbox.release.toolcache import cached, compiler_identity, content_key

WARNINGS = ("-std=c11", "-Wall", "-Wextra", "-Werror", "-D_GNU_SOURCE")
# How the code is generated, for Linux and Windows alike (sandbox/release/windows.py): the
# smallest packed code, not the smallest raw code; none changes what the code computes. Each
# figure is the bytes of the packed total it saved (bench/README.md, size_steps).
CODE_FLAGS = (
    "-Oz",  # size over speed, harder than -Os (gcc 12): -83 alone, 0 with the flags below
    "-fno-inline-small-functions",  # a call is smaller than a copy of the body: -96
    "-fno-jump-tables",  # compare chains pack better than tables of offsets: -33
    "-fno-ipa-sra",  # keep signatures: fewer specialised clones (-13)
    "-mno-red-zone",  # leaf functions address their locals the same way as others (-14)
    # (those five each alone on -Os and the flags of SIZE_FLAGS)
    # Passes that reorder or move code for speed make it less repetitive, which the packer
    # pays for (each measured with the others on, bytes of the packed total):
    "-fno-schedule-insns2",  # instructions in source order, not interleaved: -1,280
    "-fno-move-loop-invariants",  # -150
    "-fno-caller-saves",  # -176
    "-fno-optimize-sibling-calls",  # -43
    "-fno-tree-tail-merge",  # -53
    "-fno-peephole2",  # -8
    "-fno-if-conversion",  # -9
    "-fno-tree-loop-im",  # these four together: -93
    "-fno-tree-coalesce-vars",
    "-fno-tree-scev-cprop",
    "-fno-tree-loop-ivcanon",
    "-fno-tree-sra",  # structs kept whole, not split into scalars: -44
)
# The size build's flags, all safe at any size (none changes what the code computes):
SIZE_FLAGS = (
    *CODE_FLAGS,
    "-ffunction-sections",  # one section per function and per datum, so that
    "-fdata-sections",  # --gc-sections can drop whatever nothing references
    "-fno-asynchronous-unwind-tables",  # no .eh_frame: C needs no unwinding
    "-fno-unwind-tables",
    "-fno-stack-protector",  # no canary code in every function
    "-fomit-frame-pointer",
    "-fvisibility=hidden",  # nothing exported from the executable
    "-fno-plt",  # library calls through the GOT, no PLT stubs
    "-fno-math-errno",  # sqrt and the like as instructions: only errno is not set (same values)
    "-malign-data=abi",  # arrays at their type's alignment, not padded out to 32 bytes
    "-no-pie",  # a fixed load address: no relocations of our own code and data
    "-fno-pie",
    "-Wl,--gc-sections",
    "-Wl,--hash-style=gnu",  # one symbol hash table, not two
    "-Wl,-O1",
    "-Wl,--build-id=none",  # no build-id note
    "-Wl,-z,noseparate-code",  # no page of padding between the headers, code and data
)
# The player's code as one program: link-time optimisation in a single partition, so that the
# whole program is compiled into one object (which the cache keeps).
LTO_FLAGS = ("-flto", "-flto-partition=one")

# INTRO_CHECKED: the parameter table keeps its ids, and each lookup checks it found its id.
# INTRO_FACES: the test faces (--still, --wav, --obj, --state), which the shipped intro does not
# carry (its tests drive it from outside: tests/player/capture.c).
# UBSan's default set leaves out float-to-int conversions that overflow: asked for by name.
CHECKED_FLAGS = (
    "-O1",
    "-g",
    "-fno-omit-frame-pointer",
    "-fsanitize=address,undefined,float-cast-overflow",
    "-DINTRO_CHECKED",
    "-DINTRO_FACES",
)
# No -lGL: the GL functions come from eglGetProcAddress (gl/gl.c). EGL, X11 and ALSA are
# needed though no symbol of theirs is imported: platform/linux.c finds its functions by hash
# in the loaded libraries (sandbox/release/linux_imports.py).
LIBS = ("-Wl,--no-as-needed", "-lEGL", "-lX11", "-lasound", "-lpthread", "-lm")


# Each target's platform file; the rest of the player is shared by every target.
PLATFORM_FILES = {"linux": "platform/linux.c", "windows": "platform/win32.c"}


def player_sources(player_dir: Path = PLAYER_DIR, target: str = "linux") -> list[Path]:
    """The player's C files for `target`, in a fixed order: the shared ones and its platform's."""
    others = {name for key, name in PLATFORM_FILES.items() if key != target}
    sources = player_files(player_dir, "*.c")
    return [p for p in sources if p.relative_to(player_dir).as_posix() not in others]


def find_tool(name: str, package: str) -> str:
    """The path of the build tool `name`; SandboxError naming its Debian package if absent."""
    path = shutil.which(name)
    if path is None:
        raise SandboxError(f"{name} not found: install the Debian package {package}")
    return path


def find_gcc() -> str:
    return find_tool("gcc", "gcc (and libc6-dev)")


def compile_player(
    data: Path | Sequence[Path],
    out: Path,
    checked: bool = False,
    player_dir: Path = PLAYER_DIR,
    names: ReleaseNames | None = None,
    param_salt: int | None = None,
) -> Path:
    """Compile the player with the generated data `data` (one C file or several) into the
    executable `out`; SandboxError with gcc's message (and the Debian package to install for a
    missing header or library). `names` are the release's renamings the data was made with
    (its C literals are rewritten in place, the player's in copies beside `out`); the size
    build with `param_salt` calls literal parameter ids by hash, and writes the link map
    `out`.map."""
    sources = [data] if isinstance(data, Path) else list(data)
    rename_data(sources, names)
    return compile_renamed(sources, out, checked, player_dir, names, param_salt)


def compile_renamed(
    sources: Sequence[Path],
    out: Path,
    checked: bool = False,
    player_dir: Path = PLAYER_DIR,
    names: ReleaseNames | None = None,
    param_salt: int | None = None,
) -> Path:
    """`compile_player` for data that already carries the release's `names` (such as the
    `intro_data.c` that `sandbox export` writes): only the player's C files are rewritten."""
    salt = None if checked else param_salt
    interface = names.interface if names else {}
    code = rewritten_player(player_dir, out.parent / "player", interface, salt)
    if checked:
        command = [find_gcc(), *WARNINGS, *CHECKED_FLAGS, *player_includes(player_dir, out.parent)]
        command += [*map(str, code), *map(str, sources)]
        _gcc([*command, "-o", str(out), *LIBS], out.parent)
        return out
    objects = [_compile_data(source, player_dir) for source in sources]
    compiled = player_code(player_dir, objects, code)
    link = [find_gcc(), *SIZE_FLAGS, f"-Wl,-Map={out}.map", str(compiled), *map(str, objects)]
    _gcc([*link, "-o", str(out), *LIBS], out.parent)
    return out


def rewritten_sources(
    data: Sequence[Path],
    player_dir: Path,
    work: Path,
    names: ReleaseNames | None,
    param_salt: int | None,
    target: str = "linux",
) -> list[Path]:
    """Apply the release's `names` to the generated `data` files (in place) and return the
    player's C files for `target` as rewritten copies in `work`/player."""
    rename_data(data, names)
    interface = names.interface if names else {}
    return rewritten_player(player_dir, work / "player", interface, param_salt, target)


def rename_data(data: Sequence[Path], names: ReleaseNames | None) -> None:
    """Apply the release's `names` to the generated `data` files, in place."""
    interface = names.interface if names else {}
    for source in data:
        source.write_text(rewrite_c(source.read_text(), source, interface))


def rewritten_player(
    player_dir: Path,
    folder: Path,
    interface: Mapping[str, str],
    param_salt: int | None,
    target: str = "linux",
) -> list[Path]:
    """The player's C files for `target` as they are compiled: copies in `folder` with the
    release's names (sandbox/release/names.py)."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for path in player_sources(player_dir, target):
        copy = folder / path.relative_to(player_dir)
        copy.parent.mkdir(parents=True, exist_ok=True)
        copy.write_text(rewrite_c(path.read_text(), path, interface, param_salt))
        out.append(copy)
    return out


def _gcc(command: list[str], temps: Path) -> None:
    """Run gcc with its temporary files in `temps`; SandboxError explaining a failure."""
    result = subprocess.run(command, capture_output=True, text=True, env=_temps_in(temps))
    if result.returncode != 0:
        raise SandboxError(explain_compiler_error(result.stderr))


def _compile_data(source: Path, player_dir: Path) -> Path:
    obj = source.with_suffix(".o")
    command = [find_gcc(), *WARNINGS, *SIZE_FLAGS, f"-I{player_dir}", "-c"]
    _gcc([*command, str(source), "-o", str(obj)], source.parent)
    return obj


def player_code(player_dir: Path, data_objects: Sequence[Path], sources: Sequence[Path]) -> Path:
    """The player's code compiled as one program (an object file in the tool cache), made on
    first use for these `sources` (its C files as rewritten) and the headers of `player_dir`;
    `data_objects` (any data with the parts' symbols) complete the program that first link
    needs."""
    gcc = find_gcc()
    flags = (*WARNINGS, *SIZE_FLAGS, *LTO_FLAGS)
    # The generated headers count too: their generators may change while the sources do not.
    build = Path(os.path.commonpath(sources)).parent  # the build folder the copies are in
    includes = player_includes(player_dir, build)
    files = [*player_files(player_dir, "*.h"), *sorted((build / "generated").glob("*.h"))]
    files += sources
    key = content_key([compiler_identity(gcc), " ".join(flags), *files])

    def make(path: Path) -> None:
        with tempfile.TemporaryDirectory(prefix="intro-lto-", dir=path.parent) as folder:
            work = Path(folder)
            command = [gcc, *flags, *includes, *map(str, sources)]
            command += [*map(str, data_objects), "-save-temps", "-o", str(work / "intro")]
            result = subprocess.run(
                [*command, *LIBS], capture_output=True, text=True, cwd=work, env=_temps_in(work)
            )
            if result.returncode != 0:
                raise SandboxError(explain_compiler_error(result.stderr))
            # -save-temps keeps the link-time compiler's output: one object, one partition.
            compiled = sorted(work.glob("*.ltrans0.ltrans.o"))
            if len(compiled) != 1:
                raise SandboxError(f"{gcc} left no link-time object (its -save-temps names differ)")
            shutil.move(compiled[0], path)

    return cached("player-code", key, make)


def player_includes(player_dir: Path, folder: Path, target: str = "linux") -> list[str]:
    """The `-I` flags the player's sources compile with for `target`: the headers generated
    from them (sandbox/release/gl_functions.py and linux_imports.py, written into
    `folder`/generated), then their own; on Linux, `-include` of linux_libc.h too (libc
    functions by hash)."""
    generated = write_header(player_dir, folder / "generated")
    libc = linux_imports.write_headers(player_dir, generated)
    forced = ["-include", str(libc)] if target == "linux" else []
    return [f"-I{generated}", f"-I{player_dir}", *forced]


def _temps_in(folder: Path) -> dict[str, str]:
    """The environment with gcc's temporary files in `folder` (removed with it)."""
    return {**os.environ, "TMPDIR": str(folder)}


# Only what is there at run time on a desktop goes into the size build; the rest is gone.
STRIP_SECTIONS = (".comment", ".eh_frame", ".eh_frame_hdr", ".note.gnu.property", ".note.ABI-tag")


def strip_elf(elf: Path, out: Path) -> Path:
    """`strip -s -R ...`: the symbol tables, unwinding tables and notes removed (binutils);
    then the section headers too (what follows the last segment's bytes, elf.drop_sections):
    nothing reads them at run time."""
    removed = [arg for section in STRIP_SECTIONS for arg in ("-R", section)]
    command = [find_tool("strip", "binutils"), "-s", *removed, str(elf), "-o", str(out)]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SandboxError(f"strip failed:\n{result.stderr.strip()}", elf)
    out.write_bytes(elffile.drop_sections(out.read_bytes()))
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
