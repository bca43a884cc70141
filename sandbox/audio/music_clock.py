"""The music as a pure function of time, for shaders: beats, bars and a note envelope per
MIDI channel (`u_beat`, `u_bar`, `u_channel[16]` of every object program).

- beat: quarter-note beats since the song's start (fractional; 0 before it), through the tempo
  map, so a shader can pulse on the beat: `fract(u_beat)`;
- bar: bars since the start (fractional, 0-based: bar "5:1" of a scene file is u_bar = 4.0),
  through the time signatures;
- channel[c]: a decaying envelope of the notes of MIDI channel c (0-based; the drums are 9):
  each note-on lifts it to velocity/127 if that is higher than what is left of the last one,
  then it falls as exp(-age / `music.envelope_decay` s). So `u_channel[9]` pulses with the kick.

Everything is float64 in a fixed order of operations; the player's render/music.c computes
the same from the same notes (its MIDI parser gives the same note-on times) and the tempo and
meter tables the release writes (`TempoMap.tables`).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

from sandbox.audio.midi import Song
from sandbox.core.params import ParamSpec

CHANNELS = 16
MUSIC_PARAMS = [
    ParamSpec("music.envelope_decay", "float", 0.2, 0.01, 4.0,
              "Note envelope decay (s) of u_channel"),
]  # fmt: skip


@dataclass(frozen=True)
class MusicValues:
    """The music uniforms at one instant."""

    beat: float = 0.0
    bar: float = 0.0
    channels: tuple[float, ...] = (0.0,) * CHANNELS


SILENCE = MusicValues()


@dataclass(frozen=True)
class _Envelope:
    """One channel's note-ons (seconds, sorted) and the envelope's height at each."""

    onsets: tuple[float, ...]
    peaks: tuple[float, ...]


class MusicClock:
    """Beats, bars and channel envelopes of `song` (None: silence, all zero) at any time."""

    def __init__(self, song: Song | None, decay: float):
        self.song = song
        self.decay = float(decay)
        self._envelopes = [_envelope(song, c, self.decay) for c in range(CHANNELS)]

    def at(self, t: float) -> MusicValues:
        if self.song is None:
            return SILENCE
        beat, bar = self.song.tempo_map.position_at(t)
        return MusicValues(beat, bar, tuple(_level(e, t, self.decay) for e in self._envelopes))


def _envelope(song: Song | None, channel: int, decay: float) -> _Envelope:
    if song is None or not len(song.notes):
        return _Envelope((), ())
    notes = song.notes[song.notes["channel"] == channel]
    onsets: list[float] = []
    peaks: list[float] = []
    for start, velocity in zip(notes["start_s"].tolist(), notes["velocity"].tolist(),
                               strict=True):  # fmt: skip
        level = velocity / 127.0
        if onsets and start == onsets[-1]:  # a chord: the loudest of its notes
            peaks[-1] = max(peaks[-1], level)
            continue
        if onsets:
            level = max(level, peaks[-1] * math.exp(-(start - onsets[-1]) / decay))
        onsets.append(start)
        peaks.append(level)
    return _Envelope(tuple(onsets), tuple(peaks))


def _level(envelope: _Envelope, t: float, decay: float) -> float:
    k = bisect_right(envelope.onsets, t) - 1
    if k < 0:
        return 0.0
    return envelope.peaks[k] * math.exp(-(t - envelope.onsets[k]) / decay)


def as_floats(values: MusicValues) -> np.ndarray:
    """The channel envelopes as the float32 array `u_channel` is written from."""
    return np.asarray(values.channels, dtype=np.float32)
