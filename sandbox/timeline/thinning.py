"""From what a controller recorded to a few keys: thinning and snapping to the beat grid (pure).

A recording is (time, value) samples, one per frame a mapped control moved. Keys are the few of
them that keep the curve: Ramer-Douglas-Peucker keeps the sample farthest from the line between
the ends when it is farther than `tolerance`, and goes on in both halves. Then each key's time
goes to the nearest line of the beat grid (beats divided into `division` steps); two keys on one
line become one, and a key's value is the recorded curve's value at its new time, so a snapped
key still lies on what was played.
"""

from __future__ import annotations

import itertools
from bisect import bisect_left
from collections.abc import Sequence

Sample = tuple[float, float]  # (seconds, value)


def rdp(samples: Sequence[Sample], tolerance: float) -> list[int]:
    """Indices of the samples Ramer-Douglas-Peucker keeps (the first and the last always).
    Distances are in value units, measured vertically (time is not commensurable with value)."""
    if len(samples) <= 2:
        return list(range(len(samples)))
    keep = {0, len(samples) - 1}
    spans = [(0, len(samples) - 1)]
    while spans:  # a stack, not recursion: a long recording would go deep
        first, last = spans.pop()
        (t0, v0), (t1, v1) = samples[first], samples[last]
        worst, index = -1.0, -1
        for i in range(first + 1, last):
            t, v = samples[i]
            line = v0 if t1 == t0 else v0 + (v1 - v0) * (t - t0) / (t1 - t0)
            distance = abs(v - line)
            if distance > worst:
                worst, index = distance, i
        if index >= 0 and worst > tolerance:
            keep.add(index)
            spans += [(first, index), (index, last)]
    return sorted(keep)


def value_at(samples: Sequence[Sample], t: float) -> float:
    """The recorded curve at time t: linear between samples, held before and after them."""
    times = [s[0] for s in samples]
    i = bisect_left(times, t)
    if i == 0:
        return samples[0][1]
    if i == len(samples):
        return samples[-1][1]
    (ta, va), (tb, vb) = samples[i - 1], samples[i]
    return vb if tb == ta else va + (vb - va) * (t - ta) / (tb - ta)


def grid_lines(beats: Sequence[float], division: int) -> list[float]:
    """The beat times with `division` - 1 lines between each two (a beat's 16ths: 4)."""
    lines: list[float] = []
    for a, b in itertools.pairwise(beats):
        lines += [a + (b - a) * k / division for k in range(division)]
    return [*lines, beats[-1]] if beats else lines


def snap(t: float, lines: Sequence[float]) -> float:
    """The grid line nearest to t (t itself without lines)."""
    if not lines:
        return t
    i = bisect_left(lines, t)
    near = [lines[j] for j in (i - 1, i) if 0 <= j < len(lines)]
    return min(near, key=lambda line: abs(line - t))


def changes(samples: Sequence[Sample]) -> list[int]:
    """Indices of the first sample and of each that differs from the one before (a stepped
    value, an int or a bool, is kept at every change)."""
    return [i for i in range(len(samples)) if i == 0 or samples[i][1] != samples[i - 1][1]]


def thin(
    samples: Sequence[Sample],
    tolerance: float,
    beats: Sequence[float] = (),
    division: int = 4,
    stepped: bool = False,
) -> list[Sample]:
    """The keys for a recording: thinned to `tolerance` (`stepped`: every change kept, and each
    key keeps its own value), on the grid of `beats` / `division` (without beats, at the
    samples' own times). Sorted by time, one key per time."""
    ordered = sorted(samples)
    if not ordered:
        return []
    lines = grid_lines(sorted(beats), max(1, division)) if beats else []
    keys: dict[float, tuple[float, float]] = {}  # snapped time -> (distance moved, value)
    for i in changes(ordered) if stepped else rdp(ordered, tolerance):
        t = ordered[i][0]
        at = snap(t, lines)
        moved = abs(at - t)
        if at not in keys or moved < keys[at][0]:  # the key nearest its line stays
            on_curve = lines and not stepped
            keys[at] = (moved, value_at(ordered, at) if on_curve else ordered[i][1])
    return [(t, keys[t][1]) for t in sorted(keys)]
