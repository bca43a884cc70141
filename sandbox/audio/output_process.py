"""The sound output's own process: it maps the soundtrack's file and plays what it is told to.

Why a process of its own: moderngl holds the GIL through every GL call, and llvmpipe compiles a
shader for up to a second inside one. miniaudio calls its stream generator from its own thread,
and that generator needs the GIL: in the app's process it would starve and the sound would drop
out. Here no other thread competes for the interpreter, so a stalled frame loop cannot reach it.

Run by `sandbox.audio.playback.ProcessBackend` as `python output_process.py PCM_FILE RATE
CHANNELS`. PCM_FILE is raw interleaved little-endian int16 of the song's whole length, mapped
(then its name removed) and read as it plays: the synthesis may still be filling it (the app
holds its clock before what is not there yet). This file imports nothing from the sandbox
package, so it starts fast. Commands on stdin, one a line:

    play POSITION WALL   the PCM at POSITION seconds is heard at monotonic time WALL, and on
    pause                silence from the next buffer on
    loop START END       past END, wrap back to START (as the app's clock does); `loop -` clears
    quit                 (or the end of stdin: the app went away)

Answers on stdout, one line: `ready BACKEND` once the device runs, or `error KIND: DETAIL` with
KIND `missing` (the miniaudio package) or `device` (no output could be opened); then it exits.

Timing: time.monotonic is CLOCK_MONOTONIC on Linux, one clock for every process, so WALL means
the same here as in the app. When a buffer is heard is worked out from when the device asks
for buffers (see HeardClock); the PCM is read from a cursor that moves to that place at a seek,
and otherwise only when it is more than DRIFT_TOLERANCE_S off (a device held up, or one whose
clock drifts), so steady playback is sample-continuous.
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

from sandbox.core.quiet import quiet_stderr

PERIOD_MS = 10  # one device period (miniaudio asks for this much at a time)
PERIODS = 3
NICE = -11  # what PulseAudio gives itself: a busy machine must not starve the sound
REALTIME_PRIORITY = 4  # just below PulseAudio's own threads (5)
# miniaudio's PulseAudio stream otherwise holds almost nothing: a callback 10 ms late is a
# dropout. Asked for this latency, PulseAudio keeps about half of it in the stream (a callback
# up to ~75 ms late is no dropout), which is then how much later than its request a buffer is
# heard (measured into a null sink). Other backends hold the device's PERIODS.
PULSE_LATENCY_MS = 150
SAME_PLACE_S = 0.003  # a `play` this close to where the stream is anyway is not a seek
DRIFT_TOLERANCE_S = 0.025  # steady playback is corrected only past this (estimates jitter ~10 ms)
ESTIMATE_WINDOW_S = 1.0  # how much callback history the heard-time estimate looks at


class HeardClock:
    """When the device plays the frames it is handed, from the monotonic times of its requests.

    A device asks for the next buffer when it has room for it, or later when this process is
    slow to be scheduled, never earlier; so over the recent requests, the smallest `request time
    - frames handed so far / rate` is when frame 0 was requested, and a frame is heard
    `latency_s` after its request (what the sound server holds of the stream; a sound card adds
    its own buffer, which miniaudio does not report). The very first request is the pre-fill
    before the stream runs and says nothing about time, so it is left out. A window of recent
    requests lets the estimate follow a device whose clock drifts from the system's, or a stream
    that was held up (an underrun delays every frame after it).
    """

    def __init__(self, rate: int, latency_s: float = 0.0):
        self.rate = rate
        self.latency_s = latency_s  # how long after its request a buffer's first frame is heard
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
        return start + first / self.rate + self.latency_s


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
        self._seek = False  # a new anchor: move the cursor at the next buffer, however little
        self._drift_frames = DRIFT_TOLERANCE_S * rate

    def command(self, line: str) -> bool:
        """Apply one command line; False on quit."""
        words = line.split()
        if not words or words[0] == "quit":
            return not words  # a blank line is ignored
        with self._lock:
            if words[0] == "play":
                self._play(float(words[1]), float(words[2]))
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
        seek, self._seek = self._seek, False
        drifted = self._cursor is not None and abs(self._cursor - target) > self._drift_frames
        if self._cursor is None or seek or drifted:
            self._cursor = target
        out = self._read(self._cursor, frames, loop)
        self._cursor = _wrap(self._cursor + frames, loop)
        return out

    def _play(self, position: float, wall: float) -> None:
        """A new anchor; the app re-sends where the clock is after each jump it sees (a loop's
        wrap that the stream made itself), so one that agrees with the anchor is no seek."""
        if self._anchor is not None:
            start, since = self._anchor
            frame = round((start + wall - since) * self.rate)
            if self._loop is not None and frame >= self._loop[1]:
                frame = _wrap(frame, self._loop)
            if abs(frame - position * self.rate) <= SAME_PLACE_S * self.rate:
                return
        self._anchor = (position, wall)
        self._seek = True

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
    realtime()  # from here on this runs on the device's thread
    while True:
        frames = yield stream.render(frames, time.monotonic())


def realtime() -> None:
    """Ask for real-time scheduling for the calling thread, as sound servers do for theirs.

    On a machine busy with other work (llvmpipe keeps every core busy) an ordinary thread can
    wait 100 ms and more for a core, far longer than the device's buffer. The callback runs for
    well under a millisecond per period, so it costs the rest of the machine nothing. Allowed
    for root or with RLIMIT_RTPRIO; otherwise the thread keeps the process's raised nice value.
    """
    with contextlib.suppress(OSError, AttributeError):  # AttributeError: not on Linux
        os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(REALTIME_PRIORITY))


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


def heard_latency(backend: str) -> float:
    """How long after its request a buffer is heard, on this backend (see PULSE_LATENCY_MS)."""
    if backend == "PulseAudio":  # PipeWire's PulseAudio server too
        try:
            return int(os.environ["PULSE_LATENCY_MSEC"]) / 2000.0
        except ValueError:  # libpulse ignores a value it cannot read, and so does this
            pass
    return PERIODS * PERIOD_MS / 1000.0


def map_pcm(path: str, channels: int) -> np.ndarray:
    """The PCM file as (frames, channels) int16, mapped, not read: the synthesis may still be
    filling it, and each buffer is read from it when it is played (zeros where nothing is yet)."""
    if os.path.getsize(path) == 0:  # a song of no frames: nothing to map
        return np.zeros((0, channels), "<i2")
    return np.memmap(path, "<i2", "r").reshape(-1, channels)


def main(argv: list[str]) -> int:
    """Load the PCM, open the device, follow commands until quit."""
    path, rate, channels = argv[0], int(argv[1]), int(argv[2])
    pcm = map_pcm(path, channels)
    # Mapped, the file needs no name: nothing is left behind if the app is killed. (The
    # synthesis has it open already; Windows keeps an open file's name: its owner removes it.)
    with contextlib.suppress(OSError):
        os.unlink(path)
    os.environ.setdefault("PULSE_LATENCY_MSEC", str(PULSE_LATENCY_MS))  # read by libpulse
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
    stream.clock.latency_s = heard_latency(backend)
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
