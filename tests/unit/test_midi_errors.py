"""A MIDI file that cannot be read says what is wrong and where (track, byte offset)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.audio.midi import load_midi, parse_midi
from sandbox.core.errors import MidiError

THEME = Path(__file__).resolve().parents[2] / "music" / "theme.mid"


def message(data: bytes) -> str:
    with pytest.raises(MidiError) as err:
        parse_midi(data, "cut.mid")
    assert str(err.value).startswith("cut.mid: not a valid MIDI file: ")
    return str(err.value).removeprefix("cut.mid: not a valid MIDI file: ")


def chunk_offsets(data: bytes) -> list[int]:
    offsets, offset = [], 0
    while offset < len(data):
        offsets.append(offset)
        offset += 8 + int.from_bytes(data[offset + 4 : offset + 8], "big")
    return offsets


def test_every_cut_names_the_track_and_the_byte_offset():
    data = THEME.read_bytes()
    offsets = chunk_offsets(data)
    tracks = len(offsets) - 1
    for cut in range(14, len(data), 97):
        text = message(data[:cut])
        track = sum(1 for o in offsets if o < cut) - 1  # the chunk the cut falls in
        if cut - offsets[track] < 8 and track > 0:  # inside a chunk header: before that track
            before = f"the file is cut short before track {track} of {tracks}"
            assert text == f"{before} (it ends at byte offset {cut})"
        elif track == 0:
            assert text.startswith(f"the file is cut short before track 1 of {tracks}")
        else:
            start = offsets[track]
            length = int.from_bytes(data[start + 4 : start + 8], "big")
            assert text == (
                f"the file is cut short in track {track} of {tracks}: its chunk at byte offset "
                f"{start} declares {length} bytes, the file ends after {cut - start - 8} of them "
                f"(at byte offset {cut})"
            )


def test_a_cut_header_and_a_file_that_is_not_midi():
    assert message(THEME.read_bytes()[:10]) == "the header is cut short (10 of 14 bytes)"
    assert message(b"hello, not MIDI at all\n").startswith("MThd not found")


def test_bad_data_names_the_track_and_the_byte_offset():
    data = bytearray(THEME.read_bytes())
    second = chunk_offsets(bytes(data))[2]
    data[second + 8 + 1] = 0xF4  # the first status byte of track 2: undefined in MIDI
    assert (
        message(bytes(data)) == f"undefined status byte 0xf4 (track 2, byte offset {second + 10})"
    )
    data = bytearray(THEME.read_bytes())
    data[14:18] = b"XXXX"
    assert message(bytes(data)) == "no MTrk header at start of track (track 1, byte offset 22)"


def test_the_message_reaches_the_user_with_the_path(tmp_path):
    path = tmp_path / "theme.mid"
    path.write_bytes(THEME.read_bytes()[:500])
    with pytest.raises(MidiError) as err:
        load_midi(path)
    assert str(err.value).startswith(
        f"{path}: not a valid MIDI file: the file is cut short in track"
    )
