"""The soundtrack synthesised block by block into a file that the sound output plays as it fills.

Run by `sandbox.audio.loader.MusicLoader` as `python -m sandbox.audio.stream MIDI CACHE_DIR
PCM_FILE START_FRAME` (a process of its own: moderngl holds the GIL through its GL calls, so a
synthesis thread in the app would starve). PCM_FILE already has the song's length, all zeros;
each block of `SongRenderer` is written into it as interleaved little-endian int16, the format
`output_process.py` plays, from the block that holds START_FRAME to the end, then the blocks
before it. A block is the whole render's very samples wherever the work starts, so the file ends
up holding exactly the cached render, which is then kept in CACHE_DIR; a cached render is copied
in at once.

On stdin, one a line: `from FRAME` (the person moved the playhead: the block that holds it
next, then on from there). On stdout, one a line: `opened` (it holds the file open: its name may
go), `ready K` (block K is in the file), `progress FRACTION`, then `done`; or `error MESSAGE` (a
file that cannot be read or parsed).
"""

from __future__ import annotations

import queue
import sys
import threading
from pathlib import Path
from typing import BinaryIO

import numpy as np

from sandbox.audio.playback import to_int16
from sandbox.audio.synth import (
    SongRenderer,
    SynthSettings,
    cache_path,
    load_cached,
    read_song,
    store_cached,
)
from sandbox.core.errors import SandboxError

CHANNELS = 2
SAMPLE_BYTES = 2  # int16


def say(line: str) -> None:
    """One line to the app."""
    print(line, flush=True)


def read_commands(asked: queue.SimpleQueue[int | None]) -> None:
    """Frames the app asks for next (`from FRAME`), then None at the end of stdin."""
    for line in sys.stdin:
        word, _, value = line.partition(" ")
        if word == "from" and value.strip().isdigit():
            asked.put(int(value))
    asked.put(None)


def write_block(out: BinaryIO, frame: int, pcm: np.ndarray) -> None:
    """`pcm` into the file at `frame`."""
    out.seek(frame * CHANNELS * SAMPLE_BYTES)
    out.write(to_int16(pcm).tobytes())
    out.flush()


def synthesise(
    midi: Path,
    cache_dir: Path,
    out: BinaryIO,
    start_frame: int,
    asked: queue.SimpleQueue[int | None],
    settings: SynthSettings | None = None,
) -> None:
    """Fill `pcm_file` block by block from `start_frame` (see the module's docstring)."""
    settings = settings or SynthSettings()
    data, song = read_song(midi)
    target = cache_path(midi, data, cache_dir, settings)
    renderer = SongRenderer(song, settings)
    cached = load_cached(target, song, settings)
    if cached is not None:
        write_block(out, 0, cached)
        for k in range(renderer.count):
            say(f"ready {k}")
        say("progress 1.0")
        return
    blocks: list[np.ndarray | None] = [None] * renderer.count
    k = min(max(start_frame, 0) // renderer.block, max(renderer.count - 1, 0))
    for done in range(renderer.count):
        while not asked.empty():
            frame = asked.get()
            if frame is not None and 0 <= frame < renderer.frames:
                k = frame // renderer.block
        while blocks[k] is not None:  # on from there, then around to the start
            k = (k + 1) % renderer.count
        blocks[k] = pcm = renderer.render_block(k)
        write_block(out, k * renderer.block, pcm)
        say(f"ready {k}")
        say(f"progress {(done + 1) / renderer.count!r}")
    if renderer.count:
        store_cached(target, np.concatenate(blocks))  # type: ignore[arg-type]


def main(argv: list[str]) -> int:
    """`MIDI CACHE_DIR PCM_FILE START_FRAME`: fill the file, say `done` or `error ...`."""
    midi, cache_dir, pcm_file, start = Path(argv[0]), Path(argv[1]), Path(argv[2]), argv[3]
    asked: queue.SimpleQueue[int | None] = queue.SimpleQueue()
    threading.Thread(target=read_commands, args=(asked,), daemon=True).start()
    with open(pcm_file, "r+b") as out:
        say("opened")  # the file may lose its name now (see output_process.py)
        try:
            synthesise(midi, cache_dir, out, int(start), asked)
        except SandboxError as exc:
            say(f"error {exc}")
            return 1
    say("done")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
