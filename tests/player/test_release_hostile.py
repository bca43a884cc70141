"""Strings `sandbox check` passes build: a scene named `Really??!` (a trigraph under
`-std=c11 -Werror`), a pass shader with `??!` and quotes inside `#if 0`, a shader saved with
CRLF line endings, and the player holds exactly those bytes. And the checked player (ASan,
UBSan with float-cast-overflow) fed a song of 279,621 s, which check refuses, says so and exits
1 instead of overflowing a float-to-int conversion (`audio/synth.c`'s frame count).
"""

from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path

import mido
import pytest

from sandbox.audio.midi import Song, parse_midi
from sandbox.core.project import new_project
from sandbox.release.build import build_release
from sandbox.release.c_literal import c_bytes
from sandbox.release.compile import compile_player
from sandbox.release.data import generate_parts, write_data
from sandbox.release.data_audio import note_stream
from sandbox.release.devbuild import build_unpacked
from sandbox.release.inputs import load_inputs
from sandbox.release.part import DataPart
from tests.gl.test_hostile_project import replace_line
from tests.player.conftest import SANITIZER_ENV, run_player

pytestmark = pytest.mark.gl

FAST = [f"{name}.resolution=64" for name in ("earth", "mars", "clouds", "sky", "sun")]


def test_trigraphs_quotes_and_crlf_build_and_reach_the_player(shipped, tmp_path):
    root = new_project(tmp_path / "intro").root
    replace_line(root / "scenes" / "01_sunrise.toml", "name = ", 'name = "Really??! \\"so\\""')
    stars = root / "shaders" / "textures" / "stars.glsl"
    lines = stars.read_text().split("\n")
    lines[1:1] = ["#if 0", 'what??! "quoted" \\ ??( ??/ é', "#endif"]
    stars.write_text("\n".join(lines))
    sun = root / "shaders" / "textures" / "sun.glsl"
    sun.write_bytes(sun.read_bytes().replace(b"\n", b"\r\n"))
    out = tmp_path / "dist"
    build_release(out, root, sets=FAST, progress=lambda line: None)
    # The shipped file draws (every shader compiled); the checked build of the same project
    # (the shipped one has no --state) holds the name's bytes.
    frame = shipped.frames(out / "intro.elf", [5.0], tmp_path / "frames", (64, 36))[5.0]
    assert frame.std() > 1.0
    checked = build_unpacked(tmp_path / "checked" / "intro", str(root), sets=FAST, checked=True)
    state = run_player(checked, "--state", "3").stdout
    assert 'scene 0 Really??! "so" 0 20\n' in state


LONG_SONG_TICKS = 0x0FFFFFFF + 480  # one beat's note, then the largest delta a MIDI file holds


def song_lasting(ticks: int, path: Path) -> Song:
    """A one-note song lasting `ticks`: what the note stream of long_song's file would be if
    the sandbox did not refuse its length (the player must refuse it on its own)."""
    short = parse_midi(short_song(path).read_bytes())
    return dataclasses.replace(short, duration=float(short.tempo_map.ticks_to_seconds(ticks)))


def short_song(path: Path) -> Path:
    midi = mido.MidiFile(ticks_per_beat=480)
    midi.tracks.append(mido.MidiTrack())
    midi.tracks[0] += [
        mido.Message("note_on", note=60, velocity=100, time=0),
        mido.Message("note_off", note=60, velocity=0, time=480),
    ]
    midi.save(path)
    return path


def test_the_checked_player_refuses_a_song_too_long_to_synthesise(tmp_path):
    """Data `sandbox release` would never write (check refuses the song first), compiled with
    the checked flags: no sanitizer report, a message and status 1."""
    inputs = load_inputs(None, sets=FAST)
    notes = note_stream(song_lasting(LONG_SONG_TICKS, tmp_path / "long.mid"))
    parts = [
        DataPart("audio", c_bytes("intro_notes", notes), len(notes)) if p.name == "audio" else p
        for p in generate_parts(inputs)
    ]
    inputs.engine.release()
    player = compile_player(write_data(parts, tmp_path), tmp_path / "intro", checked=True)
    result = subprocess.run(
        [str(player), "--wav", str(tmp_path / "song.wav")],
        capture_output=True,
        text=True,
        timeout=120,
        env={**SANITIZER_ENV, "PATH": "/usr/bin:/bin"},
    )
    assert "runtime error" not in result.stderr and "Sanitizer" not in result.stderr, result.stderr
    assert result.returncode == 1
    assert "intro: the song lasts 279621 s, too long to synthesise" in result.stderr
    assert not Path(tmp_path / "song.wav").exists()
