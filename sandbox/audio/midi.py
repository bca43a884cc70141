"""MIDI files → a Song: a tempo map (ticks ↔ seconds, bars and beats) and timed note events.

mido parses the bytes; everything musical (tempo changes merged over all tracks, note pairing,
bar/beat arithmetic across time-signature changes) is done here so that it is pure and testable.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import mido
import numpy as np

from sandbox.core.errors import MidiError, SandboxError

DEFAULT_TEMPO = 500_000  # microseconds per quarter note: 120 BPM, the MIDI default
DRUM_CHANNEL = 9  # "channel 10" as musicians count
# The longest song accepted: well past any 64k intro's, and its whole PCM (the sandbox and the
# player synthesise the song ahead) still fits in memory: 10 min of float32 stereo is 230 MB.
MAX_SONG_SECONDS = 600

NOTE_DTYPE = np.dtype(
    [
        ("start_s", np.float64),
        ("end_s", np.float64),
        ("channel", np.uint8),
        ("program", np.uint8),
        ("pitch", np.uint8),
        ("velocity", np.uint8),
        ("volume", np.uint8),  # controller 7 at the note-on, 100 by default
        ("pan", np.uint8),  # controller 10 at the note-on, 64 (centre) by default
    ]
)


@dataclass(frozen=True)
class TimeSignature:
    """A time signature starting at `tick`, numerator/denominator as written (6/8 → 6, 8)."""

    tick: int
    numerator: int
    denominator: int


class GridLine(NamedTuple):
    """One beat of the bar/beat grid: its time, 1-based bar and beat, whether it starts a bar."""

    seconds: float
    bar: int
    beat: int
    is_bar_start: bool


@dataclass(frozen=True)
class _MeterSegment:
    tick: int  # first tick of the segment (always a bar start)
    bar: int  # 1-based number of that bar
    ticks_per_beat: float  # one beat of the denominator's note value
    beats_per_bar: int


class TempoMap:
    """Converts between ticks, seconds and (bar, beat) over tempo and time-signature changes."""

    def __init__(
        self,
        ticks_per_beat: int,
        tempos: list[tuple[int, int]],
        time_signatures: list[TimeSignature] | None = None,
    ):
        """`tempos` holds (tick, microseconds per quarter) in any order, from any tracks."""
        if ticks_per_beat <= 0:
            raise ValueError("ticks_per_beat must be positive")
        self.ticks_per_beat = ticks_per_beat
        by_tick: dict[int, int] = {0: DEFAULT_TEMPO}
        for tick, tempo in sorted(tempos, key=lambda tt: tt[0]):  # stable: the last one wins
            by_tick[int(tick)] = int(tempo)
        ticks = sorted(by_tick)
        self._ticks = np.array(ticks, dtype=np.float64)
        self._sec_per_tick = np.array([by_tick[t] for t in ticks], dtype=np.float64) / (
            1e6 * ticks_per_beat
        )
        spans = np.diff(self._ticks) * self._sec_per_tick[:-1]
        self._seconds = np.concatenate([[0.0], np.cumsum(spans)])
        self.tempos = [(t, by_tick[t]) for t in ticks]
        self.time_signatures = _normalise_signatures(time_signatures or [])
        self._meter = self._meter_segments()

    # -- ticks ↔ seconds -------------------------------------------------------------------
    def ticks_to_seconds(self, ticks: float | np.ndarray) -> float | np.ndarray:
        """Seconds at `ticks` (scalar or array); negative ticks extrapolate the first tempo."""
        arr = np.asarray(ticks, dtype=np.float64)
        i = np.clip(np.searchsorted(self._ticks, arr, side="right") - 1, 0, None)
        out = self._seconds[i] + (arr - self._ticks[i]) * self._sec_per_tick[i]
        return float(out) if out.ndim == 0 else out

    def seconds_to_ticks(self, seconds: float | np.ndarray) -> float | np.ndarray:
        """Ticks (fractional) at `seconds`, the inverse of ticks_to_seconds."""
        arr = np.asarray(seconds, dtype=np.float64)
        i = np.clip(np.searchsorted(self._seconds, arr, side="right") - 1, 0, None)
        out = self._ticks[i] + (arr - self._seconds[i]) / self._sec_per_tick[i]
        return float(out) if out.ndim == 0 else out

    def bpm_at(self, seconds: float) -> float:
        """Quarter notes per minute at `seconds`."""
        i = max(0, int(np.searchsorted(self._seconds, seconds, side="right")) - 1)
        return 60.0 / (self._sec_per_tick[i] * self.ticks_per_beat)

    # -- bars and beats --------------------------------------------------------------------
    def _meter_segments(self) -> list[_MeterSegment]:
        segments: list[_MeterSegment] = []
        for sig in self.time_signatures:
            tpb = self.ticks_per_beat * 4 / sig.denominator
            if segments:
                prev = segments[-1]
                prev_bar_ticks = prev.ticks_per_beat * prev.beats_per_bar
                # A change in the middle of a bar starts a new bar there.
                bar = prev.bar + math.ceil((sig.tick - prev.tick) / prev_bar_ticks - 1e-9)
            else:
                bar = 1
            segments.append(_MeterSegment(sig.tick, bar, tpb, sig.numerator))
        return segments

    def bar_beat_to_ticks(self, bar: int, beat: float = 1.0) -> float:
        """Tick of a 1-based bar and 1-based (fractional) beat, as musicians write them."""
        if bar < 1 or beat < 1:
            raise SandboxError(f"bar and beat count from 1, got bar {bar} beat {beat}")
        seg = self._meter[0]
        for candidate in self._meter:
            if candidate.bar <= bar:
                seg = candidate
        bar_ticks = seg.ticks_per_beat * seg.beats_per_bar
        return seg.tick + (bar - seg.bar) * bar_ticks + (beat - 1) * seg.ticks_per_beat

    def bar_beat_to_seconds(self, bar: int, beat: float = 1.0) -> float:
        """Seconds of a 1-based bar and 1-based beat, honouring time-signature changes."""
        return float(self.ticks_to_seconds(self.bar_beat_to_ticks(bar, beat)))

    def bar_beat_at(self, seconds: float) -> tuple[int, float]:
        """(1-based bar, 1-based fractional beat) at `seconds`; times before 0 clamp to bar 1."""
        tick = max(0.0, float(self.seconds_to_ticks(seconds)))
        seg = self._meter[0]
        for candidate in self._meter:
            if candidate.tick <= tick:
                seg = candidate
        beats = (tick - seg.tick) / seg.ticks_per_beat
        bars, beat = divmod(beats, seg.beats_per_bar)
        return seg.bar + int(bars), beat + 1.0

    def position_at(self, seconds: float) -> tuple[float, float]:
        """(quarter-note beats, bars) since the start at `seconds`, both fractional and
        0-based (bar "5:1" is 4.0); 0 before the start. What shaders get as u_beat, u_bar."""
        tick = max(0.0, float(self.seconds_to_ticks(seconds)))
        seg = self._meter[0]
        for candidate in self._meter:
            if candidate.tick <= tick:
                seg = candidate
        bars = (seg.bar - 1) + (tick - seg.tick) / (seg.ticks_per_beat * seg.beats_per_bar)
        return tick / self.ticks_per_beat, bars

    def tables(self) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]]]:
        """(tempo rows: tick, seconds, seconds per tick; meter rows: tick, bar, ticks per beat,
        beats per bar), the float64 values `position_at` computes with (for the player)."""
        tempo = [
            (float(a), float(b), float(c))
            for a, b, c in zip(self._ticks, self._seconds, self._sec_per_tick, strict=True)
        ]
        meter = [(float(m.tick), float(m.bar), float(m.ticks_per_beat), float(m.beats_per_bar))
                 for m in self._meter]  # fmt: skip
        return tempo, meter

    def beat_grid(self, start: float, end: float) -> list[GridLine]:
        """Every beat with `start` <= seconds <= `end`, for the timeline's ticks."""
        lines: list[GridLine] = []
        if end < start:
            return lines
        for k, seg in enumerate(self._meter):
            seg_end_tick = self._meter[k + 1].tick if k + 1 < len(self._meter) else math.inf
            first = max(0.0, float(self.seconds_to_ticks(start)), seg.tick)
            n = math.ceil((first - seg.tick) / seg.ticks_per_beat - 1e-9)
            while True:
                tick = seg.tick + n * seg.ticks_per_beat
                if tick >= seg_end_tick - 1e-9:
                    break
                sec = float(self.ticks_to_seconds(tick))
                if sec > end + 1e-9:
                    return lines
                bars, beat = divmod(n, seg.beats_per_bar)
                lines.append(GridLine(sec, seg.bar + bars, beat + 1, beat == 0))
                n += 1
        return lines


def _normalise_signatures(sigs: list[TimeSignature]) -> list[TimeSignature]:
    """Sorted, one per tick (the last wins), with 4/4 at tick 0 unless the file says otherwise."""
    by_tick: dict[int, TimeSignature] = {0: TimeSignature(0, 4, 4)}
    for sig in sorted(sigs, key=lambda s: s.tick):
        if sig.numerator > 0 and sig.denominator > 0:
            by_tick[sig.tick] = sig
    return [by_tick[t] for t in sorted(by_tick)]


@dataclass(frozen=True)
class Song:
    """A loaded MIDI file: its tempo map, notes (a NOTE_DTYPE array sorted by start) and length."""

    path: str
    format: int
    tempo_map: TempoMap
    notes: np.ndarray
    duration: float  # seconds to the last event of any track

    @property
    def time_signatures(self) -> list[TimeSignature]:
        """The time signatures in play order (4/4 at tick 0 when the file has none there)."""
        return self.tempo_map.time_signatures

    @property
    def first_note_s(self) -> float:
        """Start of the first note in seconds, or the duration when there are no notes."""
        return float(self.notes["start_s"].min()) if len(self.notes) else self.duration


def load_midi(path: str | Path) -> Song:
    """Read and parse a .mid file; every failure becomes a MidiError naming the file."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise MidiError(f"cannot read MIDI file: {exc.strerror or exc}", path) from exc
    return parse_midi(data, path)


def parse_midi(data: bytes, path: str | Path = "<bytes>") -> Song:
    """Parse MIDI bytes; `path` only names the source in errors."""
    if not data:
        raise MidiError("empty file, not a MIDI file", path)
    stream = io.BytesIO(data)
    try:
        mid = mido.MidiFile(file=stream)
    # mido has no error type of its own: truncation, bad headers and bad data bytes surface as
    # OSError, EOFError, ValueError, KeyError, IndexError or struct.error, so catch them all.
    except Exception as exc:
        reason = _cut_short(data) or _bad_data(data, exc, stream.tell())
        raise MidiError(f"not a valid MIDI file: {reason}", path) from exc
    if mid.ticks_per_beat <= 0:
        raise MidiError("SMPTE time division is not supported (ticks per beat <= 0)", path)
    return _song_from(mid, str(path))


def _chunks(data: bytes) -> list[tuple[int, int]]:
    """(byte offset, declared length) of each chunk header in the file, in order."""
    chunks, offset = [], 0
    while offset + 8 <= len(data):
        length = int.from_bytes(data[offset + 4 : offset + 8], "big")
        chunks.append((offset, length))
        offset += 8 + length
    return chunks


def _cut_short(data: bytes) -> str | None:
    """Where the file ends before its chunks say it should, in words; None if it does not."""
    if not data.startswith(b"MThd"):
        return None  # not a MIDI file at all: mido says so
    if len(data) < 14:
        return f"the header is cut short ({len(data)} of 14 bytes)"
    chunks = _chunks(data)
    tracks = int.from_bytes(data[10:12], "big")
    for index, (offset, length) in enumerate(chunks[1:], start=1):
        if offset + 8 + length > len(data):
            got = len(data) - offset - 8
            return (
                f"the file is cut short in track {index} of {tracks}: its chunk at byte offset "
                f"{offset} declares {length} bytes, the file ends after {got} of them (at byte "
                f"offset {len(data)})"
            )
    if len(chunks) - 1 < tracks:
        return (
            f"the file is cut short before track {len(chunks)} of {tracks} (it ends at byte "
            f"offset {len(data)})"
        )
    return None


def _bad_data(data: bytes, exc: Exception, offset: int) -> str:
    """mido's complaint with where it was reading: which track, at which byte offset."""
    what = str(exc) or type(exc).__name__
    starts = [start for start, _ in _chunks(data) if start < offset]
    where = f"track {len(starts) - 1}, " if len(starts) > 1 else ""
    return f"{what} ({where}byte offset {offset})"


def _song_from(mid: mido.MidiFile, path: str) -> Song:
    tempos: list[tuple[int, int]] = []
    signatures: list[TimeSignature] = []
    length_ticks, last_track = 0, 0
    events: list[tuple[int, int, int, mido.Message]] = []  # (tick, track, index, message)
    for track_no, track in enumerate(mid.tracks):
        tick = 0
        for index, msg in enumerate(track):
            tick += msg.time
            if msg.type == "set_tempo":
                tempos.append((tick, msg.tempo))
            elif msg.type == "time_signature":
                signatures.append(TimeSignature(tick, msg.numerator, msg.denominator))
            elif not msg.is_meta:
                events.append((tick, track_no, index, msg))
        if tick > length_ticks:
            length_ticks, last_track = tick, track_no
    tempo_map = TempoMap(mid.ticks_per_beat, tempos, signatures)
    length_s = float(tempo_map.ticks_to_seconds(length_ticks))
    if length_s > MAX_SONG_SECONDS:  # before pairing notes that may last as long
        raise MidiError(
            f"the song lasts {length_s:,.0f} s (track {last_track} ends at tick "
            f"{length_ticks:,}), more than the limit of {MAX_SONG_SECONDS} s: is a delta time "
            "wrong?",
            path,
        )
    events.sort(key=lambda e: e[:3])  # play order; ties keep track order, like mido.merge_tracks
    notes = _pair_notes(events, length_ticks)
    rows = np.zeros(len(notes), dtype=NOTE_DTYPE)
    if notes:
        arr = np.array(notes, dtype=np.int64)
        rows["start_s"] = tempo_map.ticks_to_seconds(arr[:, 0])
        rows["end_s"] = tempo_map.ticks_to_seconds(arr[:, 1])
        for col, name in enumerate(("channel", "program", "pitch", "velocity", "volume", "pan")):
            rows[name] = arr[:, col + 2]
        rows = rows[np.argsort(rows["start_s"], kind="stable")]
    duration = length_s
    if len(rows):
        duration = max(duration, float(rows["end_s"].max()))
    return Song(path, mid.type, tempo_map, rows, duration)


def _pair_notes(
    events: list[tuple[int, int, int, mido.Message]], length_ticks: int
) -> list[tuple[int, ...]]:
    """Match note-ons with note-offs (first in, first out per channel and pitch)."""
    program = [0] * 16
    volume = [100] * 16
    pan = [64] * 16
    open_notes: dict[tuple[int, int], list[list[int]]] = {}
    done: list[tuple[int, ...]] = []
    for tick, _track, _index, msg in events:
        kind = msg.type
        if kind == "program_change":
            program[msg.channel] = msg.program
        elif kind == "control_change" and msg.control in (7, 10):
            (volume if msg.control == 7 else pan)[msg.channel] = msg.value
        elif kind == "note_on" and msg.velocity > 0:
            ch = msg.channel
            row = [tick, -1, ch, program[ch], msg.note, msg.velocity, volume[ch], pan[ch]]
            open_notes.setdefault((ch, msg.note), []).append(row)
        elif kind in ("note_off", "note_on"):
            stack = open_notes.get((msg.channel, msg.note))
            if stack:
                row = stack.pop(0)
                row[1] = tick
                done.append(tuple(row))
    for stack in open_notes.values():  # never released: they last to the end of the song
        for row in stack:
            row[1] = max(length_ticks, row[0])
            done.append(tuple(row))
    return done
