"""`sandbox release`: the person's project to DIR/intro (packed) and DIR/intro.elf, in steps
that each print a progress line: load and check, write the data, compile, strip, pack, measure.

Everything is made in a build folder inside DIR (`.intro-build-XXXX`, where gcc's and the
packer's temporary files go too) and the two files are moved into place together at the end: a build
that fails or is stopped (Ctrl+C, SIGTERM, SIGHUP) leaves the previous pair as it was and
removes its folder. Only SIGKILL can leave a folder behind; the next build in DIR removes it
when its marker proves it ours (sandbox/release/build_folder.py) and leaves anything else.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

from sandbox.release import windows
from sandbox.release.build_folder import build_folder as made_folder
from sandbox.release.cm import code_range
from sandbox.release.compile import PLAYER_DIR, compile_player, find_gcc, find_tool, strip_elf
from sandbox.release.data import generate_parts
from sandbox.release.data_params import salt_for
from sandbox.release.data_render import minified_programs
from sandbox.release.frame_check import compare_frames
from sandbox.release.inputs import load_inputs
from sandbox.release.names import ReleaseNames, check_param_ids, release_names
from sandbox.release.pack import pack
from sandbox.release.part import DataPart
from sandbox.release.sizes import LIMIT, SizeTable, pe_size_table, size_table

STOPPING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


def build_release(
    out_dir: Path,
    project: str | Path | None = None,
    preset: str | Path | None = None,
    sets: Sequence[str] = (),
    limit: int = LIMIT,
    progress: Callable[[str], None] = print,
    player_dir: Path = PLAYER_DIR,
    detail: bool = False,
    target: str = "linux",
    faces: bool = False,
) -> SizeTable:
    """Build the release into `out_dir` and measure it (`detail`: with the size profile of
    every function and data item): for `target` "linux" DIR/intro and DIR/intro.elf, for
    "windows" DIR/intro.exe and DIR/intro-unpacked.exe (sandbox/release/windows.py; `faces`:
    with the test faces compiled in, for the Windows tests, never shipped). A
    project with problems raises ProjectRefused before anything is compiled; a missing tool
    or header, SandboxError."""
    started = time.perf_counter()

    def step(text: str) -> None:
        progress(f"[{time.perf_counter() - started:5.1f} s] {text}")

    find_gcc(), find_tool("strip", "binutils")  # before a minute of work, not after
    if target == "windows":
        windows.find_mingw()
    step("loading and checking the project…")
    inputs = load_inputs(project, preset, sets)
    out_dir.mkdir(parents=True, exist_ok=True)
    with _naming_folder(out_dir), build_folder(out_dir, progress) as work:
        step("writing the data (parameters, calendar, music, shaders)…")
        parts = generate_parts(inputs)  # every minified program compiled and linked on the way
        step("baking and drawing a frame of each scene with the minified programs, to compare…")
        compare_frames(inputs.engine, *minified_programs(inputs))
        sources = write_part_sources(parts, work)
        names, salt = player_names(inputs, player_dir)
        if target == "windows":
            exe, packed_pe, _ = windows.make_release(
                sources, work, step, player_dir, names, salt, faces
            )
            step("measuring the parts…")
            table = pe_size_table(parts, exe, packed_pe, limit, player_dir)
            files = ("intro-unpacked.exe", "intro.exe")
        else:
            step(
                "compiling the player (gcc, size flags; its code comes from the cache when built)…"
            )
            unstripped = compile_player(
                sources, work / "intro.full", False, player_dir, names, salt
            )
            step("stripping…")
            elf = strip_elf(unstripped, work / "intro.elf")
            step("packing (context mixing behind our stub)…")
            packed = pack(elf.read_bytes(), work, code_range(unstripped.read_bytes()))
            (work / "intro").write_bytes(packed.data)
            os.chmod(work / "intro", 0o755)
            step("measuring the parts…")
            table = size_table(parts, unstripped, elf, packed, limit, detail, player_dir)
            files = ("intro.elf", "intro")
        publish(work, out_dir, files)
    step(f"wrote {out_dir / files[1]} ({table.total:,} bytes) and {out_dir / files[0]} "
         f"({table.elf:,} bytes)")  # fmt: skip
    return table


@contextlib.contextmanager
def _naming_folder(out_dir: Path) -> Iterator[None]:
    """An OSError that names no file (a write of ours on a full disk) named after `out_dir`."""
    try:
        yield
    except OSError as exc:
        if not exc.filename:
            exc.filename = str(out_dir)
        raise


def player_names(inputs, player_dir: Path) -> tuple[ReleaseNames, int]:
    """The release's renamings (the data was made with them, so the player's C is compiled
    with them too) and the parameters' hash salt, after checking that every parameter the
    player's C names by a literal id is in the project."""
    ids = [p.spec.id for p in inputs.export.params]
    check_param_ids(player_dir, set(ids))
    return release_names(inputs.engine.project.root, player_dir), salt_for(ids)


def write_part_sources(parts: Sequence[DataPart], folder: Path) -> list[Path]:
    """Each data part as a C file of its own (`data_<name>.c`), so that the link map tells
    its bytes apart from the others'."""
    paths = []
    for part in parts:
        path = folder / f"data_{part.name}.c"
        banner = '/* Generated by `sandbox release`: do not edit. */\n#include "data/data.h"\n\n'
        path.write_text(banner + part.source)
        paths.append(path)
    return paths


@contextlib.contextmanager
def build_folder(out_dir: Path, note: Callable[[str], None] = print) -> Iterator[Path]:
    """A fresh build folder in `out_dir` (sandbox/release/build_folder.py), removed afterwards
    however the build ends: a stopping signal is turned into SystemExit on the main thread so
    that this cleanup runs."""
    with made_folder(out_dir, note) as work, _stopping_signals_raise():
        yield work


@contextlib.contextmanager
def _stopping_signals_raise() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield  # only the main thread may set handlers; a stop there ends the process anyway
        return

    def stop(number: int, _frame: object) -> None:
        raise SystemExit(128 + number)

    previous = {number: signal.signal(number, stop) for number in STOPPING_SIGNALS}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def publish(work: Path, out_dir: Path, names: Sequence[str]) -> None:
    """Move the finished files `names` from `work` into `out_dir` together: each is on disk
    (fsynced) before the first is renamed, and no stopping signal is taken between the renames,
    so the folder holds the old set or the new one."""
    for name in names:
        with open(work / name, "rb") as handle:
            os.fsync(handle.fileno())
    blocked = {signal.SIGINT, *STOPPING_SIGNALS}
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)
    try:
        for name in names:
            os.replace(work / name, out_dir / name)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)
    with contextlib.suppress(OSError):
        folder = os.open(out_dir, os.O_RDONLY)
        try:
            os.fsync(folder)
        finally:
            os.close(folder)
