"""Channels: one animated value of one target, evaluated at any t in O(log events).

A channel holds its segments (events, and the values scene files set at a scene's start) sorted
by start time. At load time it walks them once and stores the value the channel has at each
segment's start; evaluating at t is then a bisect for the last segment started by t and one call
of its action. Seeking backwards, forwards or playing from 0 give the same value, and the cost
does not depend on t or on how many events lie in the past.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sandbox.timeline.actions import ActionSpec
from sandbox.timeline.easing import Easing, ease
from sandbox.timeline.model import Event


@dataclass(frozen=True)
class EventSegment:
    """An event bound to its action and easing curve."""

    event: Event
    spec: ActionSpec
    curve: Easing
    params: tuple[float, ...]  # with the schema's defaults filled in

    @property
    def start(self) -> float:
        return self.event.start

    def progress(self, t: float) -> float:
        """Raw progress in [0, 1]: an event with no duration is complete from its start."""
        duration = self.event.end - self.event.start
        if duration <= 0.0:
            return 1.0 if t >= self.event.start else 0.0
        return min(max((t - self.event.start) / duration, 0.0), 1.0)

    def value_at(self, start_value: Any, t: float) -> Any:
        e = ease(self.curve, self.progress(t))
        return self.spec.apply(start_value, self.params, e, self.event)


@dataclass(frozen=True)
class SetSegment:
    """A value a scene file gives a carried-over channel (camera, sun) at the scene's start."""

    start: float
    value: Any

    def value_at(self, start_value: Any, t: float) -> Any:
        return self.value


Segment = EventSegment | SetSegment


def apply_segment(segment: Segment, start_value: Any, t: float) -> Any:
    """The channel's value at t, given the segment that is active (or last ended) at t."""
    return segment.value_at(start_value, t)


class Channel:
    """The value of one (target, channel) pair as a function of time."""

    def __init__(self, initial: Any, segments: Sequence[Segment]):
        # A stable sort: segments starting together keep their file order; the last one wins.
        self.initial = initial
        self.segments: tuple[Segment, ...] = tuple(sorted(segments, key=lambda s: s.start))
        self._starts = [s.start for s in self.segments]
        values: list[Any] = []
        value = initial
        for previous, segment in zip((None, *self.segments), self.segments, strict=False):
            if previous is not None:
                value = apply_segment(previous, value, segment.start)
            values.append(value)
        self._start_values = tuple(values)

    def value(self, t: float) -> Any:
        """The channel's value at absolute time t."""
        i = bisect_right(self._starts, t) - 1
        if i < 0:
            return self.initial
        return apply_segment(self.segments[i], self._start_values[i], t)
