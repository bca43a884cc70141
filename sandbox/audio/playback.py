"""Playback that follows the clock: the clock owns time, the audio stream is kept near it.

`AudioPlayer.update(clock_time, playing, speed, loop)` is called once per frame. It starts,
pauses and seeks an output backend so that what is heard matches the clock: a jump of the clock
(a seek, a loop) resyncs at once; slow drift is measured, smoothed, and resynced past ~20 ms.
Audio is heard only at speed 1; at other speeds, paused, or outside the song the stream is paused.

Backends: a process of its own playing through miniaudio (`ProcessBackend`: a stalled frame loop
cannot starve it), otherwise a silent position tracker, so a machine without a sound device
behaves exactly like one with it, minus sound.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

DRIFT_TOLERANCE_S = 0.02
SETTLE_S = 0.1  # after a (re)start, positions from a real device need a moment to be meaningful
DRIFT_SMOOTHING = 0.25  # weight of the newest drift sample: device positions are jittery
OUTPUT_PROCESS = Path(__file__).with_name("output_process.py")
MISSING_MINIAUDIO = "the miniaudio package is missing (`pip install miniaudio`)"
NO_DEVICE_HINT = "on Linux it plays through PulseAudio or PipeWire (libpulse0) or ALSA (libasound2)"


@dataclass(frozen=True)
class PcmFile:
    """Raw interleaved little-endian int16 PCM in a file: `frames` frames of `channels`."""

    path: Path
    frames: int
    channels: int = 2


def to_int16(pcm: np.ndarray) -> np.ndarray:
    """float PCM in [-1, 1] as the int16 samples the output plays."""
    return (np.clip(pcm, -1.0, 1.0) * 32767.0).astype("<i2")


def write_pcm_file(pcm: np.ndarray) -> PcmFile:
    """`pcm` in a new temporary file (the caller removes it)."""
    handle, name = tempfile.mkstemp(prefix="sandbox-pcm-", suffix=".raw")
    with os.fdopen(handle, "wb") as out:
        to_int16(pcm).tofile(out)
    return PcmFile(Path(name), len(pcm), pcm.shape[1])


def empty_pcm_file(frames: int, channels: int = 2) -> PcmFile:
    """A new temporary file of `frames` frames of silence, to be filled (the caller removes it)."""
    handle, name = tempfile.mkstemp(prefix="sandbox-pcm-", suffix=".raw")
    os.ftruncate(handle, frames * channels * 2)  # sparse: reads as zeros until written
    os.close(handle)
    return PcmFile(Path(name), frames, channels)


class Backend(Protocol):
    """An output stream that can start, pause, jump and report what is being heard."""

    name: str

    def play(self) -> None:
        """Start or continue the stream from its current position."""

    def pause(self) -> None:
        """Stop the stream, keeping its position."""

    def seek(self, seconds: float) -> None:
        """Jump to `seconds` (playing or not)."""

    def set_loop(self, region: tuple[float, float] | None) -> None:
        """Wrap from region's end back to its start (None: no loop), as the clock does."""

    def position(self) -> float:
        """Seconds into the PCM that the listener hears now."""

    def failure(self) -> str | None:
        """Once, why the output stopped working (the caller then goes silent); else None."""

    def close(self) -> None:
        """Release the device."""


class SilentBackend:
    """No device: a position tracker on a monotonic clock, so the player logic runs unchanged."""

    name = "silent"

    def __init__(self, now: Callable[[], float] = time.monotonic):
        self._now = now
        self._base = 0.0
        self._since: float | None = None

    def play(self) -> None:
        """Start counting."""
        if self._since is None:
            self._since = self._now()

    def pause(self) -> None:
        """Stop counting."""
        self._base = self.position()
        self._since = None

    def seek(self, seconds: float) -> None:
        """Jump."""
        self._base = seconds
        if self._since is not None:
            self._since = self._now()

    def set_loop(self, region: tuple[float, float] | None) -> None:
        """The player resyncs at the clock's wrap; nothing to do here."""

    def position(self) -> float:
        """Where a device would be."""
        return self._base + (0.0 if self._since is None else self._now() - self._since)

    def failure(self) -> str | None:
        """Silence cannot fail."""
        return None

    def close(self) -> None:
        """Nothing to release."""


class ProcessBackend:
    """The soundtrack played by a process of its own (`output_process.py`, miniaudio).

    moderngl holds the GIL through GL calls, so audio fed from a thread of this process starves
    while a frame is inside GL; the child maps the PCM's file and plays it on its own. This side
    only sends where the clock is: `play POSITION WALL` (monotonic, the same clock in both
    processes on Linux), `pause`, `loop START END`. Its position is tracked here exactly as the
    child computes it, so it never drifts from what it was told. The child's answer (`ready` or
    an error) arrives asynchronously: `failure()` reports an error once, and the caller falls
    back to silence.
    """

    name = "miniaudio"

    def __init__(
        self, pcm: np.ndarray | PcmFile, rate: int, now: Callable[[], float] = time.monotonic
    ):
        self._now = now
        self._tracker = SilentBackend(now)
        self._playing = False
        self._failure: str | None = None
        self._reported = False
        self._answer = b""
        # A file carries the PCM: the child maps it and plays what is there. A PcmFile is being
        # filled by the synthesis as it plays (its owner removes it); an array is written to a
        # temporary file of this backend's own (13 MB for the intro), removed at `close`.
        self._pcm_path: PcmFile | None = None
        if isinstance(pcm, np.ndarray):
            pcm = self._pcm_path = write_pcm_file(pcm)
        self._child = subprocess.Popen(
            [sys.executable, str(OUTPUT_PROCESS), str(pcm.path), str(rate), str(pcm.channels)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
        )
        assert self._child.stdout is not None
        os.set_blocking(self._child.stdout.fileno(), False)

    def play(self) -> None:
        """Play from the tracked position, heard from now on."""
        self._tracker.play()
        self._playing = True
        self._send_position()

    def pause(self) -> None:
        """Silence from the child's next buffer."""
        self._tracker.pause()
        self._playing = False
        self._send("pause")

    def seek(self, seconds: float) -> None:
        """Jump (the child follows at its next buffer when playing)."""
        self._tracker.seek(seconds)
        if self._playing:
            self._send_position()

    def set_loop(self, region: tuple[float, float] | None) -> None:
        """Let the child wrap at the loop's end itself, sample-exactly, as the clock does."""
        self._send("loop -" if region is None else f"loop {region[0]!r} {region[1]!r}")

    def position(self) -> float:
        """Where the child is told to be."""
        return self._tracker.position()

    def failure(self) -> str | None:
        """Once, a one-line reason when the child could not play (or died); else None."""
        if self._failure is None:
            self._read_answer()
        if self._failure is None or self._reported:
            return None
        self._reported = True
        return self._failure

    def close(self) -> None:
        """Stop the child and remove the PCM file."""
        self._send("quit")
        with contextlib.suppress(OSError):
            self._child.stdin.close()  # type: ignore[union-attr]
        try:
            self._child.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            self._child.kill()
            self._child.wait()
        self._child.stdout.close()  # type: ignore[union-attr]
        if self._pcm_path is not None:
            self._pcm_path.path.unlink(missing_ok=True)

    def _send_position(self) -> None:
        self._send(f"play {self._tracker.position()!r} {self._now()!r}")

    def _send(self, line: str) -> None:
        try:
            self._child.stdin.write(line.encode() + b"\n")  # type: ignore[union-attr]
            self._child.stdin.flush()  # type: ignore[union-attr]
        except (OSError, ValueError):  # the child has gone: failure() says why
            pass

    def _read_answer(self) -> None:
        exited = self._child.poll() is not None  # before reading: then all it wrote is there
        with contextlib.suppress(BlockingIOError, OSError):
            self._answer += os.read(self._child.stdout.fileno(), 4096)  # type: ignore[union-attr]
        first = self._answer.split(b"\n", 1)[0].decode(errors="replace")
        kind, _, detail = first.partition(":")
        if kind == "error missing":
            self._failure = f"audio: {MISSING_MINIAUDIO} ({detail.strip()}), playing silently"
        elif kind == "error device":
            self._failure = (
                f"audio: no sound device found (miniaudio: {detail.strip()}); {NO_DEVICE_HINT}, "
                "playing silently"
            )
        elif exited:
            status = self._child.returncode
            self._failure = f"audio: the sound output stopped (status {status}), playing silently"


def open_backend(pcm: np.ndarray | PcmFile, rate: int) -> tuple[Backend, str | None]:
    """The best available output and, when it is silent from the start, the reason to show.

    A device that turns out to be missing is reported later, by the backend's `failure()`.
    """
    if importlib.util.find_spec("miniaudio") is None:
        return SilentBackend(), f"audio: {MISSING_MINIAUDIO}, playing silently"
    try:
        return ProcessBackend(pcm, rate), None
    # Audio must never take the app down: any failure to start the output means silence.
    except OSError as exc:
        return SilentBackend(), f"audio: cannot start the sound output ({exc}), playing silently"


class AudioPlayer:
    """Keeps an audio backend in step with the application's clock."""

    def __init__(
        self,
        pcm: np.ndarray | PcmFile,
        rate: int,
        backend: Backend | None = None,
        *,
        tolerance: float = DRIFT_TOLERANCE_S,
        now: Callable[[], float] = time.monotonic,
    ):
        """Without `backend`, open the best output there is (see open_backend)."""
        if backend is None:
            backend, self.message = open_backend(pcm, rate)
        else:
            self.message = None
        self.backend = backend
        self.duration = (pcm.frames if isinstance(pcm, PcmFile) else len(pcm)) / rate
        self.tolerance = tolerance
        self.seeks = 0  # how often the stream was moved to the clock (starts included)
        self._now = now
        self._message_pending = self.message is not None
        self._running = False
        self._last: tuple[float, float] | None = None  # (clock time, monotonic) of last update
        self._drift = 0.0
        self._settle_until = 0.0
        self._loop: tuple[float, float] | None = None

    def update(
        self,
        clock_time: float,
        playing: bool,
        speed: float = 1.0,
        loop: tuple[float, float] | None = None,
    ) -> str | None:
        """Follow the clock (looping over `loop`, if any) for one frame.

        Returns the silent-output message once: on the first call, or when the output fails.
        """
        failure = self.backend.failure()
        if failure is not None:
            self._fall_silent(failure)
        message, self._message_pending = (self.message if self._message_pending else None), False
        if loop != self._loop:
            self.backend.set_loop(loop)
            self._loop = loop
        now = self._now()
        audible = playing and abs(speed - 1.0) < 1e-3 and 0.0 <= clock_time < self.duration
        jumped = self._jumped(clock_time, now, speed if playing else 0.0)
        self._last = (clock_time, now)
        if not audible:
            if self._running:
                self.backend.pause()
                self._running = False
            return message
        if not self._running:
            self._resync(clock_time, now)
            self.backend.play()
            self._running = True
        elif jumped:
            self._resync(clock_time, now)
        elif now >= self._settle_until:
            drift = self.backend.position() - clock_time
            self._drift += DRIFT_SMOOTHING * (drift - self._drift)
            if abs(self._drift) > self.tolerance:
                self._resync(clock_time, now)
        return message

    @property
    def position(self) -> float:
        """What the backend is playing, in seconds."""
        return self.backend.position()

    @property
    def silent(self) -> bool:
        """True when there is no real output device."""
        return isinstance(self.backend, SilentBackend)

    def close(self) -> None:
        """Stop and release the output."""
        if self._running:
            self.backend.pause()
            self._running = False
        self.backend.close()

    def _jumped(self, clock_time: float, now: float, speed: float) -> bool:
        """Did the clock move other than by the wall time passed (a seek, a loop)?"""
        if self._last is None:
            return True
        last_clock, last_now = self._last
        expected = last_clock + (now - last_now) * speed
        return abs(clock_time - expected) > self.tolerance

    def _fall_silent(self, message: str) -> None:
        """The output failed: go on with a silent tracker, restarted at the next update."""
        self.backend.close()
        self.backend = SilentBackend(self._now)
        self.message, self._message_pending = message, True
        self._running = False
        self._loop = None

    def _resync(self, clock_time: float, now: float) -> None:
        self.backend.seek(clock_time)
        self.seeks += 1
        self._drift = 0.0
        self._settle_until = now + SETTLE_S
