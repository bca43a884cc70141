"""The released intro's start-up in a real window (a private Xvfb): seconds from launch to its
window, to the first frame shown (the loading bar), and to the intro's first picture.

    python bench/bench_startup.py [--intro DIR/intro ...] [--runs 3] [--size 640x360]

Without --intro it releases the bundled intro into a temporary folder first. Several --intro
files are measured in turns (run 1 of each, then run 2 of each, ...) so that a busy machine
weighs on them alike. A frame counts as shown when it has lit pixels (over 24 of 255): the
loading bar's, or the intro's (over 1% of the window lit).
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import subprocess
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from benchlib import parse_size
from PIL import Image

from sandbox.release.build import build_release


@contextlib.contextmanager
def xvfb(size: tuple[int, int]) -> Iterator[str]:
    """A private X server; yields its DISPLAY."""
    number = next(n for n in range(90, 200) if not Path(f"/tmp/.X{n}-lock").exists())
    screen = f"{size[0]}x{size[1]}x24"
    server = subprocess.Popen(  # -br: a black root, so a run's leftovers never look lit
        ["Xvfb", f":{number}", "-screen", "0", screen, "-nolisten", "tcp", "-br"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        while not Path(f"/tmp/.X11-unix/X{number}").exists():
            time.sleep(0.05)
        yield f":{number}"
    finally:
        server.terminate()
        server.wait()


def lit_share(display: str, path: Path) -> float:
    """Share of the screen's pixels that are lit, from a screenshot."""
    subprocess.run(["import", "-window", "root", str(path)], env={"DISPLAY": display}, check=True)
    image = np.asarray(Image.open(path).convert("RGB"))
    return float((image.max(axis=2) > 24).mean())


def start_up(intro: Path, display: str, size: tuple[int, int], shot: Path) -> dict[str, float]:
    """Seconds to the window, to the first lit frame and to the first picture of one run."""
    env = {"DISPLAY": display, "PATH": "/usr/bin:/bin"}
    started = time.monotonic()
    process = subprocess.Popen(
        [str(intro), "--window", f"{size[0]}x{size[1]}"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    marks: dict[str, float] = {}
    try:
        while "picture" not in marks and time.monotonic() - started < 300:
            if "window" not in marks:
                found = subprocess.run(
                    ["xdotool", "search", "--onlyvisible", "--name", "^intro$"],
                    env=env,
                    capture_output=True,
                    text=True,
                )
                if found.stdout.split():
                    marks["window"] = time.monotonic() - started
                continue
            lit = lit_share(display, shot)
            now = time.monotonic() - started
            if lit > 0.0 and "first frame" not in marks:
                marks["first frame"] = now
            if lit > 0.01:
                marks["picture"] = now
            time.sleep(0.05)
    finally:
        process.kill()
        process.wait()
        while lit_share(display, shot) > 0.0:  # the window gone before the next run starts
            time.sleep(0.1)
    return marks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--intro", type=Path, action="append", help="packed intro(s) to time")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--size", type=parse_size, default=(640, 360))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-startup-") as temp:
        intros = args.intro
        if not intros:
            build_release(Path(temp) / "dist", progress=lambda line: None)
            intros = [Path(temp) / "dist" / "intro"]
        runs: dict[Path, list[dict[str, float]]] = {intro: [] for intro in intros}
        with xvfb(args.size) as display:
            for _ in range(args.runs):
                for intro in intros:
                    runs[intro].append(start_up(intro, display, args.size, Path(temp) / "s.png"))
    print(f"Start-up at {args.size[0]}x{args.size[1]}, median of {args.runs} runs (seconds):\n")
    print("| intro | window | first frame shown | first picture |\n|---|---:|---:|---:|")
    for intro, marks in runs.items():
        cells = []
        for key in ("window", "first frame", "picture"):
            values = [m[key] for m in marks if key in m]
            cells.append(f"{statistics.median(values):.1f}" if values else "-")
        print(f"| {intro} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
