"""The frame hitch when the music starts, in the real app (the thesis's intro dipped at 8 s).

Plays the intro in moderngl-window's headless window (EGL) with audio on, from a fresh copy of
the bundled project (nothing cached, so the soundtrack is synthesised by the app's child process
while frames are drawn, block by block from the playhead, playing as it comes). Times every frame
from 5 s of intro time until 11 s and 2 s past the end of the synthesis, and reports:
the median frame while the synthesis runs and after it, and the worst frame within ±0.5 s of
the first note (8 s) as a ratio to the median (the target is below 2). On a machine without a
sound card the player runs silently, with the same timing code path.

    python bench/bench_music_start.py [--size 640x360] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from benchlib import parse_size

from sandbox.audio.loader import SYNTHESISING
from sandbox.core.project import new_project
from sandbox.live.app import create_window

START_S, END_S, FIRST_NOTE_S = 5.0, 11.0, 8.0


def measure(size: tuple[int, int]) -> dict:
    with tempfile.TemporaryDirectory() as temp:
        project = new_project(Path(temp) / "intro")
        os.environ["SANDBOX_AUDIO"] = "1"
        os.environ["SANDBOX_TIME"] = str(START_S)
        options = argparse.Namespace(preset=None, set=[], size=size, fullscreen=False)
        app = create_window(project, options, panel=False, window="headless")
        samples: list[tuple[float, float, bool]] = []  # (intro time, frame ms, synth running)
        last = time.perf_counter()
        # Until 11 s and for 2 s of intro time after the synthesis finished (at most to 40 s).
        done_at = None
        while app.clock.time < END_S or done_at is None or app.clock.time < done_at + 2.0:
            if app.clock.time > 40.0:
                break
            synthesising = app.music.state == SYNTHESISING
            if done_at is None and not synthesising:
                done_at = app.clock.time
            started = time.perf_counter()
            app.wnd.use()
            app.on_render(started, started - last)
            app.ctx.finish()
            last = time.perf_counter()
            samples.append((app.clock.time, (last - started) * 1000, synthesising))
        audio = app.audio
        app.on_close()
        app.wnd.destroy()
    during = [ms for _, ms, busy in samples if busy]
    after = [ms for _, ms, busy in samples if not busy]
    median = statistics.median(ms for _, ms, _ in samples)
    near = [ms for t, ms, _ in samples if abs(t - FIRST_NOTE_S) <= 0.5]
    return {
        "frames": len(samples),
        "median_ms": median,
        "median_while_synthesising_ms": statistics.median(during) if during else None,
        "median_after_ms": statistics.median(after) if after else None,
        "frames_while_synthesising": len(during),
        "worst_near_first_note_ratio": max(near) / median if near else None,
        "player": None if audio is None else audio.backend.name,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    result = measure(parse_size(args.size))
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"{result['frames']} frames at {args.size}, intro time {START_S:g}–{END_S:g} s")
    print("| what | value |")
    print("|---|---:|")
    print(f"| median frame | {result['median_ms']:.1f} ms |")
    for key, label in (
        ("median_while_synthesising_ms", "median frame while the music is synthesised"),
        ("median_after_ms", "median frame after"),
    ):
        value = result[key]
        print(f"| {label} | {'-' if value is None else f'{value:.1f} ms'} |")
    print(f"| frames drawn during synthesis | {result['frames_while_synthesising']} |")
    ratio = result["worst_near_first_note_ratio"]
    print(f"| worst frame within ±0.5 s of the first note / median | {ratio:.2f} |")
    print(f"| audio output | {result['player']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
