"""`sandbox release`: the person's project to DIR/intro (packed) and DIR/intro.elf, in steps
that each print a progress line: load and check, write the data, compile, strip, pack, measure.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from sandbox.release import windows
from sandbox.release.compile import PLAYER_DIR, compile_player, find_gcc, find_tool, strip_elf
from sandbox.release.data import generate_parts, write_data
from sandbox.release.inputs import load_inputs
from sandbox.release.pack import pack
from sandbox.release.sizes import LIMIT, SizeTable, size_table


def build_release(
    out_dir: Path,
    project: str | Path | None = None,
    preset: str | Path | None = None,
    sets: Sequence[str] = (),
    limit: int = LIMIT,
    progress: Callable[[str], None] = print,
    player_dir: Path = PLAYER_DIR,
    target: str = "linux",
) -> SizeTable:
    """Build the release into `out_dir` and measure it: for `target` "linux" DIR/intro and
    DIR/intro.elf, for "windows" DIR/intro.exe and DIR/intro-unpacked.exe
    (sandbox/release/windows.py). A project with problems raises ProjectRefused before
    anything is compiled; a missing tool or header, SandboxError."""

    started = time.perf_counter()

    def step(text: str) -> None:
        progress(f"[{time.perf_counter() - started:5.1f} s] {text}")

    find_gcc(), find_tool("strip", "binutils")  # before a minute of work, not after
    if target == "windows":
        windows.find_tools()
    step("loading and checking the project…")
    inputs = load_inputs(project, preset, sets)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="intro-build-") as folder:
        work = Path(folder)
        step("writing the data (parameters, calendar, music, shaders)…")
        parts = generate_parts(inputs)
        data_c = write_data(parts, work)
        if target == "windows":
            elf, packed, output = windows.make_release(data_c, out_dir, step, player_dir)
        else:
            step("compiling the player (gcc, size flags)…")
            unstripped = compile_player(data_c, work / "intro", player_dir=player_dir)
            step("stripping…")
            elf = strip_elf(unstripped, out_dir / "intro.elf")
            step("packing (LZMA behind a shell dropper)…")
            output = out_dir / "intro"
            packed = pack(elf, output)
        step("measuring the parts…")
        table = size_table(parts, elf, packed, limit, player_dir, target)
    step(f"wrote {output} ({table.total:,} bytes) and {elf} ({table.elf:,} bytes)")
    return table
