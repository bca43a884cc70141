"""The audio part of the release's C data (declared in the player's data_audio.h): the MIDI
bytes of the project's music, which the player synthesises as `sandbox audio` does."""

from __future__ import annotations

from sandbox.release.c_literal import c_bytes
from sandbox.release.part import DataPart


def part(inputs) -> DataPart:
    """`intro_midi[]` and `intro_midi_size` (0 when the project has no music)."""
    return DataPart("audio", c_bytes("intro_midi", inputs.midi), len(inputs.midi))
