"""`sandbox play` on a fresh project: how long after its first frame the intro runs and its first
note sounds, from a cold cache (the soundtrack synthesised while the window plays).

Runs the play window (no panel) in moderngl-window's headless window (EGL) with audio on, on a
new copy of the bundled project (nothing cached), and times from the first frame drawn:
- the clock starts (the intro is seen to play),
- the music of the first note is ready (the block of the synthesis that holds it is in the file
  the sound output plays; negative: before the first frame, the synthesis starts with the app),
- all of the music is ready (the last block written),
- the first note is due with the music playing: the clock at the song's first note, a sound
  output running and the note's block in its file, so it is heard then (`late`: how much after
  its place in the intro).
With `--busy N`, N processes spin beside it (a busy machine). On a machine without a sound card
the output is silent, with the same timing code path (tests/e2e/test_sound.py listens through a
real PulseAudio).

    python bench/bench_first_sound.py [--busy 0] [--size 320x180] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchlib import parse_size

from sandbox.audio.loader import READY
from sandbox.audio.midi import load_midi
from sandbox.core.project import new_project
from sandbox.live.app import create_window

TIMEOUT_S = 300.0


def measure(size: tuple[int, int]) -> dict:
    """Seconds from the first frame to the clock's start, the music and the first note."""
    with tempfile.TemporaryDirectory() as temp:
        project = new_project(Path(temp) / "intro")
        first_note = load_midi(project.music / "theme.mid").first_note_s
        os.environ["SANDBOX_AUDIO"] = "1"
        os.environ.pop("SANDBOX_TIME", None)
        options = argparse.Namespace(preset=None, set=[], size=size, fullscreen=False)
        launched = time.perf_counter()
        app = create_window(project, options, panel=False, window="headless")
        first_frame = clock_start = ready = note = previous = None
        ready = all_ready = None
        music = app.music
        while (note is None or all_ready is None) and time.perf_counter() - launched < TIMEOUT_S:
            now = time.perf_counter()
            if ready is None and music.ready_until(first_note) > first_note:
                ready = now  # before the frame: the synthesis may be there before the first one
            app.wnd.use()
            app.on_render(now, now - (previous or now))
            app.ctx.finish()
            first_frame = first_frame or now
            if clock_start is None and app.clock.playing:
                clock_start = now
            if all_ready is None and music.state == READY:
                all_ready = now
            playing = app.audio is not None and app.clock.playing and ready is not None
            if note is None and playing and app.clock.time >= first_note:
                note = now
            previous = now
        state = app.music.state
        app.on_close()
        app.wnd.destroy()
    if None in (note, first_frame, clock_start, ready, all_ready):
        raise RuntimeError(f"the first note was not reached in {TIMEOUT_S:g} s (music {state})")
    return {
        "launch_to_first_frame_s": first_frame - launched,
        "clock_start_s": clock_start - first_frame,
        "music_ready_s": ready - first_frame,
        "all_music_ready_s": all_ready - first_frame,
        "first_note_s": first_note,
        "first_note_heard_s": note - first_frame,
        "late_s": note - first_frame - first_note,
        # The clock runs at 1x while it plays: the rest of the way to the note it was held.
        "held_s": note - clock_start - first_note,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=parse_size, default=(320, 180))
    parser.add_argument("--busy", type=int, default=0, help="spinning processes beside it")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    spin = [sys.executable, "-c", "while True: pass"]
    busy = [subprocess.Popen(spin) for _ in range(args.busy)]
    try:
        result = measure(args.size)
    finally:
        for process in busy:
            process.kill()
            process.wait()
    result["busy"] = args.busy
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"| {args.busy} busy | value |")
    print("|---|---:|")
    for key, label in (
        ("launch_to_first_frame_s", "launch → first frame"),
        ("clock_start_s", "first frame → the intro plays"),
        ("music_ready_s", "first frame → the first note's music ready"),
        ("all_music_ready_s", "first frame → all the music ready"),
        ("first_note_heard_s", f"first frame → first note (due at {result['first_note_s']:g} s)"),
        ("late_s", "first note late by"),
        ("held_s", "clock held for the music"),
    ):
        print(f"| {label} | {result[key]:.2f} s |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
