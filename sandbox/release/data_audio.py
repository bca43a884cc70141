"""The audio part of the release's C data (declared in the player's data/audio.h): the project's
music as the note stream the player's synthesiser reads (audio/midi.c), made here from the song
`sandbox audio` plays (sandbox/audio/midi.py), so the player carries no MIDI parser.

The stream holds ticks, not seconds: the tempo map (ticks per beat, each change's tick and
tempo) and each note's start and length in ticks, from which the player works out seconds with
the sandbox's own arithmetic (TempoMap.ticks_to_seconds: the same float64 operations in the
same order), so every note starts and ends at exactly the second the sandbox has. The notes are
in the song's order (a drum hit's noise is seeded by its index), one column per field, each a
run of small numbers that the packer codes in few bits:

    ticks_per_beat, tempo_count, (tick delta, tempo) * tempo_count, length_ticks,
    note_count, start delta * n (zigzag: a 0 bpm stretch may reorder), length * n,
    channel * n, then program, pitch, velocity, volume, pan * n each

the counts and ticks as unsigned LEB128 varints (7 bits a byte, the low ones first), the
channels as bytes, and each of the last five fields as a byte: its change (mod 256) from the
same channel's previous note (a channel mostly keeps its program, volume and pan, and its
melody moves in small steps), which packs in half the bytes the MIDI file does.
"""

from __future__ import annotations

import numpy as np

from sandbox.audio.midi import Song, TempoMap, parse_midi
from sandbox.core.errors import SandboxError
from sandbox.release.c_literal import c_bytes
from sandbox.release.part import DataPart

FIELDS = ("program", "pitch", "velocity", "volume", "pan")  # after the channel, per channel


def varint(value: int) -> bytes:
    """`value` (>= 0) as an unsigned LEB128 varint."""
    out = bytearray()
    while True:
        low, value = value & 0x7F, value >> 7
        out.append(low | (0x80 if value else 0))
        if not value:
            return bytes(out)


def zigzag(value: int) -> int:
    """A signed number as an unsigned one: 0, -1, 1, -2, ... → 0, 1, 2, 3, ..."""
    return value * 2 if value >= 0 else -value * 2 - 1


def ticks_of(tempo_map: TempoMap, seconds: np.ndarray) -> np.ndarray:
    """The whole ticks that `seconds` were computed from, checked: converting them back gives
    `seconds` bit for bit, as the player will."""
    ticks = np.rint(np.asarray(tempo_map.seconds_to_ticks(seconds), dtype=np.float64))
    back = np.asarray(tempo_map.ticks_to_seconds(ticks), dtype=np.float64)
    if not np.array_equal(back, seconds):
        raise SandboxError("the music's note times are not whole ticks of its tempo map")
    return ticks.astype(np.int64)


def note_stream(song: Song) -> bytes:
    """The note stream of `song` (see the module docstring)."""
    tempo_map = song.tempo_map
    out = bytearray(varint(tempo_map.ticks_per_beat) + varint(len(tempo_map.tempos)))
    previous = 0
    for tick, tempo in tempo_map.tempos:
        out += varint(tick - previous) + varint(tempo)
        previous = tick
    notes = song.notes
    out += varint(int(ticks_of(tempo_map, np.array([song.duration]))[0]))
    out += varint(len(notes))
    starts = ticks_of(tempo_map, notes["start_s"])
    ends = ticks_of(tempo_map, notes["end_s"])
    deltas = np.diff(starts, prepend=0)
    out += b"".join(varint(zigzag(int(d))) for d in deltas)
    out += b"".join(varint(int(n)) for n in ends - starts)
    out += notes["channel"].astype(np.uint8).tobytes()
    out += channel_deltas(notes)
    return bytes(out)


def channel_deltas(notes: np.ndarray) -> bytes:
    """Each of FIELDS, note by note, as its change from the same channel's previous note."""
    columns = {field: bytearray() for field in FIELDS}
    previous: dict[int, np.void] = {}
    for note in notes:
        channel = int(note["channel"])
        before = previous.get(channel)
        for field, column in columns.items():
            column.append(
                (int(note[field]) - (int(before[field]) if before is not None else 0)) & 0xFF
            )
        previous[channel] = note
    return b"".join(bytes(column) for column in columns.values())


def part(inputs) -> DataPart:
    """`intro_notes[]` and `intro_notes_size` (0 when the project has no music)."""
    stream = note_stream(parse_midi(inputs.midi)) if inputs.midi else b""
    return DataPart("audio", c_bytes("intro_notes", stream), len(stream))
