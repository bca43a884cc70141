"""The sound output's own process: it holds the whole soundtrack and plays what it is told to.

Why a process of its own: moderngl holds the GIL through every GL call, and llvmpipe compiles a
shader for up to a second inside one. miniaudio calls its stream generator from its own thread,
and that generator needs the GIL: in the app's process it would starve and the sound would drop
out. Here no other thread competes for the interpreter, so a stalled frame loop cannot reach it.

Run by `sandbox.audio.playback.ProcessBackend` as `python output_process.py PCM_FILE RATE
CHANNELS`. PCM_FILE is raw interleaved little-endian int16; it is read once and deleted. This file
imports nothing from the sandbox package, so it starts fast. Commands on stdin, one a line:

    play POSITION WALL   the PCM at POSITION seconds is heard at monotonic time WALL, and on
    pause                silence from the next buffer on
    loop START END       past END, wrap back to START (as the app's clock does); `loop -` clears
    quit                 (or the end of stdin: the app went away)

Answers on stdout, one line: `ready BACKEND` once the device runs, or `error KIND: DETAIL` with
KIND `missing` (the miniaudio package) or `device` (no output could be opened); then it exits.

Timing: time.monotonic is CLOCK_MONOTONIC on Linux, one clock for every process, so WALL means
the same here as in the app. When a buffer is heard is worked out from when the device asks
for buffers (see HeardClock); the PCM is then read from a cursor that only jumps when it is more
than JUMP_TOLERANCE_S off, so steady playback is sample-continuous and a seek or a drifting
device is corrected at the next buffer.
"""

from __future__ import annotations

import collections
import contextlib
import os
import sys
import threading
import time
from collections.abc import Iterator

import numpy as np

PERIOD_MS = 10  # one device period (miniaudio asks for this much at a time)
PERIODS = 3
NICE = -11  # what PulseAudio gives itself: a busy machine must not starve the sound
JUMP_TOLERANCE_S = 0.003  # closer than this to where it should be: keep the stream continuous
ESTIMATE_WINDOW_S = 0.5  # how much callback history the heard-time estimate looks at


class HeardClock:
    """When the device plays the frames it is handed, from the monotonic times of its requests.

    A device asks for the next buffer when it is about to need it, or later when this process is
    slow to be scheduled, never earlier; so over the recent requests, the smallest `request time
    - frames handed so far / rate` is when frame 0 would have been heard. (Measured through
    PulseAudio into a null sink: a request's first frame is heard 2 ms after it. A sound card
    adds its own buffer, which miniaudio does not report.) The very first request is the
    pre-fill before the stream runs and says nothing about time, so it is left out. A short
    window lets the estimate follow a device whose clock drifts from the system's, or a stream
    that was held up (an underrun delays every frame after it).
    """

    def __init__(self, rate: int):
        self.rate = rate
        self.frames = 0  # frames handed to the device so far
        self._requests = 0
        self._recent: collections.deque[tuple[float, float]] = collections.deque()

    def request(self, now: float, frames: int) -> float | None:
        """Note a request for `frames` at `now`; when the first of them is heard (or None yet)."""
        first = self.frames
        self.frames += frames
        self._requests += 1
        if self._requests == 1:
            return None
        recent = self._recent
        recent.append((now, now - first / self.rate))
        while recent[0][0] < now - ESTIMATE_WINDOW_S:
            recent.popleft()
        start = min(epoch for _, epoch in recent)
        return start + first / self.rate


class Stream:
    """The PCM and what to play of it: the anchor, the loop region, the read cursor."""

    def __init__(self, pcm: np.ndarray, rate: int, clock: HeardClock):
        self.pcm = pcm
        self.rate = rate
        self.clock = clock
        # Written by the command loop, read (and re-anchored at a wrap) by the device's thread.
        self._lock = threading.Lock()
        self._anchor: tuple[float, float] | None = None  # (position s, wall s); None: paused
        self._loop: tuple[int, int] | None = None  # frames [start, end)
        self._cursor: int | None = None  # the next frame to read (device thread only)

    def command(self, line: str) -> bool:
        """Apply one command line; False on quit."""
        words = line.split()
        if not words or words[0] == "quit":
            return not words  # a blank line is ignored
        with self._lock:
            if words[0] == "play":
                self._anchor = (float(words[1]), float(words[2]))
            elif words[0] == "pause":
                self._anchor = None
            elif words[0] == "loop":
                region = None
                if words[1] != "-":
                    region = (
                        round(float(words[1]) * self.rate),
                        round(float(words[2]) * self.rate),
                    )
                self._loop = region if region is not None and region[1] > region[0] else None
        return True

    def render(self, frames: int, now: float) -> np.ndarray:
        """The next `frames` frames for the device, asked for at monotonic time `now`."""
        heard = self.clock.request(now, frames)
        with self._lock:
            target = None if heard is None else self._target(heard)
            loop = self._loop
        if target is None:
            self._cursor = None
            return np.zeros((frames, self.pcm.shape[1]), dtype=self.pcm.dtype)
        if self._cursor is None or abs(self._cursor - target) > JUMP_TOLERANCE_S * self.rate:
            self._cursor = target
        out = self._read(self._cursor, frames, loop)
        self._cursor = _wrap(self._cursor + frames, loop)
        return out

    def _target(self, heard: float) -> int | None:
        """The frame heard at monotonic `heard`; wraps and re-anchors there as the clock does."""
        if self._anchor is None:
            return None
        position, wall = self._anchor
        frame = round((position + heard - wall) * self.rate)
        if self._loop is not None and frame >= self._loop[1]:
            frame = _wrap(frame, self._loop)
            self._anchor = (frame / self.rate, heard)  # so that clearing the loop goes on from here
        return frame

    def _read(self, cursor: int, frames: int, region: tuple[int, int] | None) -> np.ndarray:
        """`frames` frames from `cursor`, wrapping at the loop's end, silence outside the PCM."""
        parts = []
        while frames > 0:
            stop = cursor + frames
            if region is not None and cursor < region[1] < stop:
                stop = region[1]
            parts.append(self._slice(cursor, stop))
            frames -= stop - cursor
            cursor = _wrap(stop, region)
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def _slice(self, start: int, stop: int) -> np.ndarray:
        inside = self.pcm[max(start, 0) : max(stop, 0)]
        if len(inside) == stop - start:
            return inside
        out = np.zeros((stop - start, self.pcm.shape[1]), dtype=self.pcm.dtype)
        offset = max(0, -start)
        out[offset : offset + len(inside)] = inside
        return out


def _wrap(frame: int, region: tuple[int, int] | None) -> int:
    """A frame index past the loop region's end brought back inside it."""
    if region is not None and frame >= region[1]:
        start, end = region
        return start + (frame - start) % (end - start)
    return frame


def generator(stream: Stream) -> Iterator[np.ndarray | bytes]:
    """miniaudio's stream protocol: it sends the frame count wanted, we yield the samples."""
    frames = yield b""
    while True:
        frames = yield stream.render(frames, time.monotonic())


@contextlib.contextmanager
def quiet_stderr() -> Iterator[None]:
    """ALSA prints a screenful when it finds no card; the error line says it in one sentence."""
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def open_device(stream: Stream, rate: int, channels: int) -> tuple[object, str]:
    """Start a playback device fed by `stream`; (device, backend name)."""
    import miniaudio

    # miniaudio's Null backend "plays" into nothing: a machine with no device must be told so.
    unwanted = (miniaudio.Backend.NULL, miniaudio.Backend.CUSTOM)
    backends = [backend for backend in miniaudio.Backend if backend not in unwanted]
    with quiet_stderr():
        device = miniaudio.PlaybackDevice(
            output_format=miniaudio.SampleFormat.SIGNED16,
            nchannels=channels,
            sample_rate=rate,
            buffersize_msec=PERIOD_MS,
            callback_periods=PERIODS,
            backends=backends,
            app_name="intro sandbox",
        )
        feed = generator(stream)
        next(feed)
        device.start(feed)
    return device, device.backend


def main(argv: list[str]) -> int:
    """Load the PCM, open the device, follow commands until quit."""
    path, rate, channels = argv[0], int(argv[1]), int(argv[2])
    pcm = np.fromfile(path, dtype="<i2").reshape(-1, channels)
    os.unlink(path)
    stream = Stream(pcm, rate, HeardClock(rate))
    with contextlib.suppress(OSError):  # allowed for root or with RLIMIT_NICE; best effort
        os.setpriority(os.PRIO_PROCESS, 0, NICE)
    try:
        device, backend = open_device(stream, rate, channels)
    except ImportError as exc:
        print(f"error missing: {exc}", flush=True)
        return 1
    except Exception as exc:  # miniaudio's own error type: (message, result code) in its args
        message, *code = exc.args or (type(exc).__name__,)
        print(f"error device: {message}{f' (code {code[0]})' if code else ''}", flush=True)
        return 1
    print(f"ready {backend}", flush=True)
    try:
        for line in sys.stdin:
            if not stream.command(line):
                break
    finally:
        device.close()  # type: ignore[attr-defined]
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
