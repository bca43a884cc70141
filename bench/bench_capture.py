"""The shipped intro's parity checks driven from outside against the old test faces: the same
frames and soundtrack, in turns, with busy loops beside them (the load the suite runs under).

    python bench/bench_capture.py --faces OLD/intro.elf --shipped NEW/intro.elf [--busy 2]

OLD is a size build that still has the test faces (`--still`, `--wav`: before the split),
NEW the shipped build without them, run under tests/player/capture.c on a private Xvfb. Each
side renders the frame parity test's eleven times at 480x270 and the soundtrack; seconds of
wall clock for each, in turns, `--runs` times.
"""

from __future__ import annotations

import argparse
import multiprocessing
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.player.capture import capture, capture_library
from tests.player.test_player_frames import SIZE, TIMES
from tests.xvfb import xvfb_display


def busy(stop) -> None:
    while not stop.is_set():
        pass


def with_faces(intro: Path, folder: Path) -> float:
    """The old way: one `--still` per time, then `--wav`."""
    started = time.monotonic()
    for t in TIMES:
        out = folder / f"still_{t}.ppm"
        size = f"{SIZE[0]}x{SIZE[1]}"
        subprocess.run([str(intro), "--still", repr(t), "--size", size, "--out", str(out)],
                       check=True, capture_output=True)  # fmt: skip
    subprocess.run([str(intro), "--wav", str(folder / "faces.wav")], check=True)
    return time.monotonic() - started


def from_outside(intro: Path, library: Path, display: str, folder: Path) -> float:
    """The shipped file under the capture library: all frames and the WAV in one run."""
    started = time.monotonic()
    capture(intro, library, display, folder, TIMES, SIZE, folder / "shipped.wav")
    return time.monotonic() - started


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--faces", type=Path, required=True)
    parser.add_argument("--shipped", type=Path, required=True)
    parser.add_argument("--busy", type=int, default=2, help="busy loops beside the runs")
    parser.add_argument("--runs", type=int, default=2)
    args = parser.parse_args()
    stop = multiprocessing.Event()
    loops = [multiprocessing.Process(target=busy, args=(stop,)) for _ in range(args.busy)]
    for loop in loops:
        loop.start()
    try:
        with tempfile.TemporaryDirectory() as folder, xvfb_display() as display:
            work = Path(folder)
            library = capture_library(work / "lib")
            rows = []
            for run in range(args.runs):
                faces = with_faces(args.faces, work)
                outside = from_outside(args.shipped, library, display, work / f"cap{run}")
                rows.append((faces, outside))
                print(f"run {run}: faces {faces:.1f} s, from outside {outside:.1f} s", flush=True)
    finally:
        stop.set()
        for loop in loops:
            loop.join()
    print(f"| way | seconds (mean of {args.runs}, {args.busy} busy loops beside) |")
    print("|---|---:|")
    print(f"| test faces: 11 x `--still`, `--wav` | {sum(r[0] for r in rows) / len(rows):.1f} |")
    print(f"| shipped file under capture.c: one run | {sum(r[1] for r in rows) / len(rows):.1f} |")


if __name__ == "__main__":
    main()
