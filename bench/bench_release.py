"""`sandbox release` of the bundled intro: the size table, the time of each build step, and
the packer's choices against the alternatives measured on the same stripped ELF.

    python bench/bench_release.py [--repeat 1] [--json]
"""

from __future__ import annotations

import argparse
import itertools
import json
import lzma
import re
import statistics
import tempfile
import time
from pathlib import Path

from sandbox.release.build import build_release
from sandbox.release.pack import DROPPER, lzma_alone, smallest_stream, xz_x86
from sandbox.release.sizes import format_table

STEP = re.compile(r"^\[\s*([0-9.]+) s\] (.*)$")


def build_once(folder: Path) -> tuple[object, list[tuple[str, float]], float]:
    """Build into `folder`; the table, (step, seconds) per step, and the total seconds."""
    stamps: list[tuple[float, str]] = []

    def progress(line: str) -> None:
        match = STEP.match(line)
        if match:
            stamps.append((float(match[1]), match[2]))

    started = time.perf_counter()
    table = build_release(folder, progress=progress)
    total = time.perf_counter() - started
    steps = [
        (name.rstrip("…").split(" (")[0], later - at)
        for (at, name), (later, _) in itertools.pairwise(stamps)
    ]
    return table, steps, total


def packers(elf: bytes) -> list[tuple[str, int]]:
    """The payload of the same ELF under each packing considered."""
    xz = lzma.compress(
        elf, format=lzma.FORMAT_XZ, check=lzma.CHECK_NONE, preset=9 | lzma.PRESET_EXTREME
    )
    alone = min(len(lzma_alone(elf, lc, pb)) for lc in range(5) for pb in range(3))
    return [
        ("both formats, lc/pb tuned: the smaller (shipped)", len(smallest_stream(elf)[0])),
        (".xz, x86 BCJ + LZMA2, liblzma's lc=3 lp=0 pb=2", len(xz_x86(elf, 3, 2))),
        (".lzma (LZMA-alone, no BCJ), lc/pb tuned", alone),
        (".lzma, liblzma's lc=3 lp=0 pb=2", len(lzma_alone(elf, 3, 2))),
        (".xz, no BCJ, preset 9e", len(xz)),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=1, help="builds to take the median of")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    runs = []
    with tempfile.TemporaryDirectory(prefix="bench-release-") as temp:
        for i in range(args.repeat):
            runs.append(build_once(Path(temp) / str(i)))
        elf = (Path(temp) / "0" / "intro.elf").read_bytes()
        packed = packers(elf)
    table = runs[0][0]
    step_names = [name for name, _ in runs[0][1]]
    steps = {
        name: statistics.median(run[1][i][1] for run in runs) for i, name in enumerate(step_names)
    }
    total = statistics.median(run[2] for run in runs)
    if args.json:
        print(json.dumps({"table": table.to_json(), "steps_s": steps, "total_s": total}))
        return
    print(f"Size table (bytes; median of {args.repeat} build(s) for the times):\n")
    print("```\n" + format_table(table) + "\n```\n")
    print("| build step | seconds |\n|---|---:|")
    for name, seconds in steps.items():
        print(f"| {name} | {seconds:.1f} |")
    print(f"| **whole `sandbox release`** | **{total:.1f}** |\n")
    print(f"Packing the same stripped ELF ({len(elf):,} bytes), dropper {len(DROPPER)} bytes:\n")
    print("| payload | bytes | vs shipped |\n|---|---:|---:|")
    for name, size in packed:
        print(f"| {name} | {size:,} | {size / packed[0][1]:.3f} |")


if __name__ == "__main__":
    main()
