"""Playback that follows the clock: the clock owns time, the audio stream is kept near it.

`AudioPlayer.update(clock_time, playing, speed)` is called once per frame. It starts, pauses and
seeks an output backend so that what is heard matches the clock: a jump of the clock (a seek,
a loop) resyncs at once; slow drift is measured, smoothed, and resynced past ~20 ms. Audio is
heard only at speed 1; at other speeds, paused, or outside the song the stream is paused.

Backends: pyglet's media player when pyglet finds a real audio driver, otherwise a silent
position tracker, so a machine without a sound card behaves exactly like one with it, minus sound.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np

DRIFT_TOLERANCE_S = 0.02
SETTLE_S = 0.1  # after a (re)start, positions from a real device need a moment to be meaningful
DRIFT_SMOOTHING = 0.25  # weight of the newest drift sample: device positions are jittery


class Backend(Protocol):
    """An output stream that can start, pause, jump and report what is being heard."""

    name: str

    def play(self) -> None:
        """Start or continue the stream from its current position."""

    def pause(self) -> None:
        """Stop the stream, keeping its position."""

    def seek(self, seconds: float) -> None:
        """Jump to `seconds` (playing or not)."""

    def position(self) -> float:
        """Seconds into the PCM that the listener hears now."""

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

    def position(self) -> float:
        """Where a device would be."""
        return self._base + (0.0 if self._since is None else self._now() - self._since)

    def close(self) -> None:
        """Nothing to release."""


class PygletBackend:
    """pyglet's media Player over the rendered PCM held in memory (16-bit stereo)."""

    name = "pyglet"

    def __init__(self, pcm: np.ndarray, rate: int):
        import pyglet.media
        from pyglet.media.codecs.base import AudioFormat, StaticMemorySource

        ints = (np.clip(pcm, -1.0, 1.0) * 32767.0).astype("<i2")
        source = StaticMemorySource(ints.tobytes(), AudioFormat(ints.shape[1], 16, rate))
        self._player = pyglet.media.Player()
        self._player.loop = True  # keeps the source queued after its end; update() pauses there
        self._player.queue(source)

    def play(self) -> None:
        """Start the device."""
        self._player.play()

    def pause(self) -> None:
        """Pause the device."""
        self._player.pause()

    def seek(self, seconds: float) -> None:
        """Seek the source."""
        self._player.seek(max(0.0, seconds))

    def position(self) -> float:
        """pyglet's estimate of the heard position."""
        return float(self._player.time)

    def close(self) -> None:
        """Free the device."""
        self._player.delete()


def open_backend(pcm: np.ndarray, rate: int) -> tuple[Backend, str | None]:
    """The best available output and, when it is silent, a one-line reason to show the user."""
    if "pyglet.window" not in sys.modules:
        # pyglet.media imports pyglet.gl, which makes a GL context of its own and makes it
        # current: the caller's rendering (an EGL or other non-pyglet window) would then go to
        # pyglet's context. Only a pyglet window's app may use pyglet's audio.
        return SilentBackend(), "audio: playing silently (not a pyglet window)"
    try:
        import pyglet.media
        from pyglet.media.drivers.silent.adaptation import SilentDriver

        driver = pyglet.media.get_audio_driver()
        if driver is None or isinstance(driver, SilentDriver):
            return SilentBackend(), "audio: no sound device found, playing silently"
        return PygletBackend(pcm, rate), None
    # Audio must never take the app down: any failure to open a device means silence.
    except Exception as exc:
        return SilentBackend(), f"audio: cannot open output ({exc}), playing silently"


class AudioPlayer:
    """Keeps an audio backend in step with the application's clock."""

    def __init__(
        self,
        pcm: np.ndarray,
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
        self.duration = len(pcm) / rate
        self.tolerance = tolerance
        self.seeks = 0  # how often the stream was moved to the clock (starts included)
        self._now = now
        self._message_pending = self.message is not None
        self._running = False
        self._last: tuple[float, float] | None = None  # (clock time, monotonic) of last update
        self._drift = 0.0
        self._settle_until = 0.0

    def update(self, clock_time: float, playing: bool, speed: float = 1.0) -> str | None:
        """Follow the clock for one frame; returns the silent-output message on the first call."""
        message, self._message_pending = (self.message if self._message_pending else None), False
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

    def _resync(self, clock_time: float, now: float) -> None:
        self.backend.seek(clock_time)
        self.seeks += 1
        self._drift = 0.0
        self._settle_until = now + SETTLE_S
