"""A small progress bar for long commands (render, bake): done/total, rate and time remaining.

Writes to stderr. On a terminal it redraws one line at most every `interval` seconds; otherwise
(a log file, CI) it prints a full line every `log_interval` seconds and at the end, so logs stay
readable. The wall clock is used only for the display, never for what is being computed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

BAR_WIDTH = 24


def format_duration(seconds: float) -> str:
    """`75.4` → `1:15`, `3725` → `1:02:05`."""
    whole = max(0, round(seconds))
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class Progress:
    """Progress of `total` steps of `unit` (e.g. frames), shown under `label`."""

    def __init__(
        self,
        total: int,
        label: str = "",
        unit: str = "it",
        stream: TextIO | None = None,
        interval: float = 0.1,
        log_interval: float = 5.0,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.total = max(0, total)
        self.label = label
        self.unit = unit
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self._clock = clock
        self._started = clock()
        self._last_draw = -float("inf")
        is_tty = getattr(self.stream, "isatty", None)
        self.tty = bool(is_tty and is_tty())
        self._interval = interval if self.tty else log_interval
        self._closed = False

    @property
    def elapsed(self) -> float:
        return self._clock() - self._started

    @property
    def rate(self) -> float:
        """Steps per second so far (0 before anything is done)."""
        elapsed = self.elapsed
        return self.done / elapsed if elapsed > 0 else 0.0

    @property
    def remaining(self) -> float | None:
        """Estimated seconds left, or None while there is no rate to go by."""
        rate = self.rate
        return (self.total - self.done) / rate if rate > 0 else None

    def text(self) -> str:
        """The status line, without line ending."""
        fraction = self.done / self.total if self.total else 1.0
        filled = round(fraction * BAR_WIDTH)
        bar = "#" * filled + "-" * (BAR_WIDTH - filled)
        eta = self.remaining
        eta_text = format_duration(eta) if eta is not None else "?"
        label = f"{self.label} " if self.label else ""
        return (
            f"{label}[{bar}] {self.done}/{self.total} {fraction:4.0%}  "
            f"{self.rate:.1f} {self.unit}/s  elapsed {format_duration(self.elapsed)}  "
            f"left {eta_text}"
        )

    def advance(self, n: int = 1) -> None:
        """Record `n` more steps done and redraw when due."""
        self.done = min(self.total, self.done + n)
        now = self._clock()
        if now - self._last_draw >= self._interval:
            self._draw()
            self._last_draw = now

    def close(self) -> None:
        """Draw the final state and end the line (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._draw()
        if self.tty:
            self.stream.write("\n")
        self.stream.flush()

    def _draw(self) -> None:
        if self.tty:
            self.stream.write("\r\x1b[2K" + self.text())
        else:
            self.stream.write(self.text() + "\n")
        self.stream.flush()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
