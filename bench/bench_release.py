"""`sandbox release` of the bundled intro: the size table, the time of each build step, the
packer against xz on the same stripped ELF, and what unpacking costs at start-up.

    python bench/bench_release.py [--repeat 1] [--json]

The xz figures are the shell dropper the release used before (`sed 1,2d "$0"|xzcat>/tmp/I$$`,
83 bytes) ahead of the smallest of .lzma and .xz with the x86 BCJ filter over the lc/pb grid at
preset 9e, which is how it was packed.
"""

from __future__ import annotations

import argparse
import itertools
import json
import lzma
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from sandbox.release.build import build_release
from sandbox.release.sizes import format_table

STEP = re.compile(r"^\[\s*([0-9.]+) s\] (.*)$")
OLD_DROPPER = 83  # bytes of the shell line the xz release had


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


def _lzma(data: bytes, lc: int, pb: int, x86: bool) -> int:
    options = {
        "preset": 9 | lzma.PRESET_EXTREME,
        "dict_size": max(1 << 16, 1 << (len(data) - 1).bit_length()),
        "lc": lc,
        "lp": 0,
        "pb": pb,
        "nice_len": 273,
    }
    if not x86:
        filters = [{"id": lzma.FILTER_LZMA1, **options}]
        return len(lzma.compress(data, format=lzma.FORMAT_ALONE, filters=filters))
    filters = [{"id": lzma.FILTER_X86}, {"id": lzma.FILTER_LZMA2, **options}]
    stream = lzma.compress(data, format=lzma.FORMAT_XZ, check=lzma.CHECK_NONE, filters=filters)
    return len(stream)


def xz_release(elf: bytes) -> int:
    """The size the xz shell dropper release would have for `elf`."""
    grid = itertools.product(range(5), range(3), (False, True))
    return OLD_DROPPER + min(_lzma(elf, lc, pb, x86) for lc, pb, x86 in grid)


def start_cost(folder: Path, runs: int = 5) -> tuple[float, float]:
    """Median wall seconds of `intro --state 0` packed and unpacked (the unpacking's cost)."""

    def timed(path: Path) -> float:
        started = time.perf_counter()
        subprocess.run([str(path), "--state", "0"], capture_output=True, check=True)
        return time.perf_counter() - started

    packed, elf = folder / "intro", folder / "intro.elf"
    times = [(timed(packed), timed(elf)) for _ in range(runs)]
    return statistics.median(t[0] for t in times), statistics.median(t[1] for t in times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=1, help="builds to take the median of")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    runs = []
    with tempfile.TemporaryDirectory(prefix="bench-release-") as temp:
        for i in range(args.repeat):
            runs.append(build_once(Path(temp) / str(i)))
        first = Path(temp) / "0"
        elf = (first / "intro.elf").read_bytes()
        xz = xz_release(elf)
        packed_s, elf_s = start_cost(first)
    table = runs[0][0]
    step_names = [name for name, _ in runs[0][1]]
    steps = {
        name: statistics.median(run[1][i][1] for run in runs) for i, name in enumerate(step_names)
    }
    total = statistics.median(run[2] for run in runs)
    if args.json:
        report = {"table": table.to_json(), "steps_s": steps, "total_s": total, "xz": xz}
        print(json.dumps(report))
        return
    print(f"Size table (bytes; median of {args.repeat} build(s) for the times):\n")
    print("```\n" + format_table(table) + "\n```\n")
    print("| build step | seconds |\n|---|---:|")
    for name, seconds in steps.items():
        print(f"| {name} | {seconds:.1f} |")
    print(f"| **whole `sandbox release`** | **{total:.1f}** |\n")
    print(f"The same stripped ELF ({len(elf):,} bytes) packed two ways:\n")
    print("| packed file | bytes |\n|---|---:|")
    print(f"| our stub ({table.stub:,}) + context-mixing payload (shipped) | {table.total:,} |")
    print(f"| xz shell dropper ({OLD_DROPPER}) + best .lzma/.xz-BCJ stream, lc/pb grid | {xz:,} |")
    print(f"| saved by the packer, its stub included | {xz - table.total:,} |\n")
    print(
        f"Start-up: `intro --state 0` takes {packed_s * 1000:.0f} ms packed, "
        f"{elf_s * 1000:.0f} ms as the bare ELF (median of 5): unpacking costs "
        f"{(packed_s - elf_s) * 1000:.0f} ms."
    )


if __name__ == "__main__":
    main()
