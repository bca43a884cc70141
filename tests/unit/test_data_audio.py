"""The release's note stream (sandbox/release/data_audio.py) read back here as the player's
audio/midi.c reads it: the tempo map and every note, times to the bit. (The player's own reading
is compared with `sandbox audio` sample by sample in tests/player/test_player_audio.py.)"""

from __future__ import annotations

import io

import mido
import numpy as np

from sandbox.audio.midi import parse_midi
from sandbox.core.project import bundled_project_dir
from sandbox.release.data_audio import FIELDS, note_stream, varint, zigzag


class Reader:
    def __init__(self, data: bytes) -> None:
        self.data, self.at = data, 0

    def varint(self) -> int:
        value = shift = 0
        while True:
            byte = self.data[self.at]
            self.at += 1
            value |= (byte & 0x7F) << shift
            shift += 7
            if byte < 0x80:
                return value

    def bytes(self, n: int) -> bytes:
        self.at += n
        return self.data[self.at - n : self.at]


def read_stream(data: bytes) -> tuple[list[tuple[int, int]], int, list[dict[str, int]]]:
    """(tempo changes, length in ticks, notes with ticks and fields) of a note stream."""
    r = Reader(data)
    r.varint()  # ticks per beat
    tempos, tick = [], 0
    for _ in range(r.varint()):
        tick += r.varint()
        tempos.append((tick, r.varint()))
    length, count = r.varint(), r.varint()
    starts, start = [], 0
    for _ in range(count):
        zig = r.varint()
        start += -(zig >> 1) - 1 if zig & 1 else zig >> 1
        starts.append(start)
    lengths = [r.varint() for _ in range(count)]
    notes = [{"on": s, "off": s + n} for s, n in zip(starts, lengths, strict=True)]
    for note, channel in zip(notes, r.bytes(count), strict=True):
        note["channel"] = channel
    for field in FIELDS:
        last: dict[int, int] = {}
        for note, change in zip(notes, r.bytes(count), strict=True):
            value = (last.get(note["channel"], 0) + change) & 0xFF
            note[field] = last[note["channel"]] = value
    assert r.at == len(data)
    return tempos, length, notes


def test_varints_and_zigzag():
    assert [varint(v) for v in (0, 1, 127, 128, 300)] == [
        b"\x00",
        b"\x01",
        b"\x7f",
        b"\x80\x01",
        b"\xac\x02",
    ]
    assert [zigzag(v) for v in (0, -1, 1, -2, 2)] == [0, 1, 2, 3, 4]


def test_the_bundled_theme_reads_back_note_for_note():
    song = parse_midi((bundled_project_dir() / "music" / "theme.mid").read_bytes())
    stream = note_stream(song)
    tempos, length, notes = read_stream(stream)
    assert tempos == song.tempo_map.tempos and len(notes) == len(song.notes) > 500
    to_seconds = song.tempo_map.ticks_to_seconds
    assert float(to_seconds(length)) == song.duration
    on = np.array([n["on"] for n in notes], dtype=np.float64)
    off = np.array([n["off"] for n in notes], dtype=np.float64)
    assert np.array_equal(to_seconds(on), song.notes["start_s"])  # bit for bit
    assert np.array_equal(to_seconds(off), song.notes["end_s"])
    for field in ("channel", *FIELDS):
        assert [n[field] for n in notes] == song.notes[field].tolist()
    assert len(stream) < 1.1 * len(song.notes) * 9  # a few bytes a note, before packing


def test_programs_and_controllers_change_per_channel():
    """Two channels, each changing program and pan mid-song, notes interleaved."""
    mid = mido.MidiFile(ticks_per_beat=96)
    track = mido.MidiTrack()
    mid.tracks.append(track)
    track += [
        mido.Message("program_change", channel=0, program=40, time=0),
        mido.Message("program_change", channel=3, program=7, time=0),
        mido.Message("note_on", channel=0, note=60, velocity=90, time=0),
        mido.Message("note_on", channel=3, note=50, velocity=30, time=10),
        mido.Message("note_off", channel=0, note=60, time=50),
        mido.Message("control_change", channel=3, control=10, value=5, time=0),
        mido.Message("program_change", channel=0, program=41, time=0),
        mido.Message("note_on", channel=0, note=62, velocity=91, time=0),
        mido.Message("note_off", channel=3, note=50, time=20),
        mido.Message("note_on", channel=3, note=48, velocity=31, time=0),
    ]
    buffer = io.BytesIO()
    mid.save(file=buffer)
    song = parse_midi(buffer.getvalue())
    _, _, notes = read_stream(note_stream(song))
    assert [(n["channel"], n["program"], n["pan"]) for n in notes] == [
        (0, 40, 64),
        (3, 7, 64),
        (0, 41, 64),
        (3, 7, 5),
    ]
    assert [n["off"] - n["on"] for n in notes][:2] == [60, 70]
