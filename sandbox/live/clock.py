"""Time for the frame loop. The clock owns time; pictures and music follow it.

`Clock` is driven by a monotonic source in the window; offline rendering uses a fixed step
instead (`sandbox.engine.offline.frame_numbers`), so a video is repeatable frame for frame.
Time is never accumulated from frame deltas while paused or seeking: `seek(t)` sets it, and
the timeline renders any t as a pure function.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

SPEED_RANGE = (0.1, 4.0)


@dataclass
class LoopRegion:
    start: float
    end: float

    def wrap(self, t: float) -> float:
        span = self.end - self.start
        if span <= 0:
            return self.start
        return self.start + (t - self.start) % span if t >= self.end else t


class Clock:
    """Play/pause/seek/speed/loop over [0, duration] with an injectable time source."""

    def __init__(
        self,
        duration: float,
        source: Callable[[], float] = time.monotonic,
        loop_whole: bool = False,
    ):
        self.duration = duration
        self.source = source
        self.playing = False
        self.speed = 1.0
        self.loop: LoopRegion | None = None
        self.loop_whole = loop_whole
        self._anchor_time = 0.0  # intro time at the last anchor
        self._anchor_source = source()

    @property
    def time(self) -> float:
        """The current intro time (advances while playing, wraps inside the loop region)."""
        t = self._anchor_time
        if self.playing:
            t += (self.source() - self._anchor_source) * self.speed
        if self.loop is not None and t >= self.loop.end:
            t = self.loop.wrap(t)
            self._anchor(t)
        elif t >= self.duration:
            if self.loop_whole and self.duration > 0:
                t %= self.duration
                self._anchor(t)
            else:
                t = self.duration
        return max(0.0, t)

    @property
    def at_end(self) -> bool:
        return self.loop is None and not self.loop_whole and self.time >= self.duration

    def _anchor(self, t: float) -> None:
        self._anchor_time = t
        self._anchor_source = self.source()

    def seek(self, t: float) -> None:
        self._anchor(min(max(0.0, t), self.duration))

    def play(self) -> None:
        if not self.playing:
            if self.at_end:
                self._anchor(0.0)
            else:
                self._anchor(self.time)
            self.playing = True

    def pause(self) -> None:
        if self.playing:
            self._anchor(self.time)
            self.playing = False

    def toggle(self) -> None:
        self.pause() if self.playing else self.play()

    def set_speed(self, speed: float) -> None:
        self._anchor(self.time)
        self.speed = min(max(speed, SPEED_RANGE[0]), SPEED_RANGE[1])

    def set_loop(self, region: LoopRegion | None) -> None:
        self.loop = region
        if region is not None and not region.start <= self.time < region.end:
            self.seek(region.start)
