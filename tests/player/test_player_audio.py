"""The C player's soundtrack equals the sandbox's: the samples the shipped intro hands to ALSA
(recorded from outside, tests/player/capture.c) and `intro --wav F.wav` (the checked build)
against `sandbox audio --midi M --out F.wav` for the same MIDI bytes: the bundled theme, a small
song made here that touches every voice family, the drum kit, tempo changes and the parser's
corners, and a project without music (no song in the sandbox, an empty WAV from the player).

The bar is the same format and length to the sample and a correlation of at least 0.999; the
synthesis is the same maths in the same precision, so the samples are in fact (nearly) all
identical and the largest difference is held to one or two 16-bit steps.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
import wave
from pathlib import Path

import mido
import numpy as np
import pytest

from sandbox.audio.midi import load_midi
from sandbox.audio.wav import read_wav
from sandbox.core.project import MUSIC_FILE, bundled_project_dir, new_project
from sandbox.release.devbuild import build_unpacked
from tests.player.conftest import run_player

pytestmark = pytest.mark.gl

MIN_CORRELATION = 0.999
MAX_STEPS = 2  # 16-bit steps: libm and numpy may round a transcendental differently by an ulp
BAR_BEAT_TIME = re.compile(r'^(\s*(?:start|end)\s*=\s*)"(\d+):(\d+(?:\.\d+)?)"', re.MULTILINE)


def wav_format(path: Path) -> tuple[int, int, int, int]:
    """(channels, sample width, rate, frames) from the WAV header."""
    with wave.open(str(path), "rb") as wav:
        return wav.getnchannels(), wav.getsampwidth(), wav.getframerate(), wav.getnframes()


def sandbox_audio(midi: Path, out: Path) -> Path:
    """What `sandbox audio --midi MIDI --out OUT` writes."""
    command = [sys.executable, "-m", "sandbox", "audio", "--midi", str(midi), "--out", str(out)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return out


def assert_same_soundtrack(player_wav: Path, sandbox_wav: Path, label: str) -> None:
    assert wav_format(player_wav) == wav_format(sandbox_wav)
    ours, rate = read_wav(player_wav)
    theirs, sandbox_rate = read_wav(sandbox_wav)
    assert rate == sandbox_rate and ours.shape == theirs.shape
    steps = np.abs(ours.astype(np.float64) - theirs) * 32767.0
    correlation = float(np.corrcoef(ours.ravel(), theirs.ravel())[0, 1])
    identical = float(np.mean(ours == theirs))
    print(
        f"\n{label}: {len(ours)} frames at {rate} Hz, correlation {correlation:.12f}, "
        f"max abs difference {steps.max() / 32767.0:.3g} ({steps.max():.0f} steps of 1/32767), "
        f"{identical:.6%} of samples identical"
    )
    assert np.abs(theirs).max() > 0.05, "the sandbox's render is silent"
    assert correlation >= MIN_CORRELATION
    assert steps.max() <= MAX_STEPS + 1e-6


def test_the_shipped_intro_plays_the_sandbox_soundtrack(
    size_player: Path, checked_player: Path, shipped, tmp_path: Path
) -> None:
    """What the shipped intro gives the sound device, to the sample, from its first frame."""
    played = tmp_path / "played.wav"
    shipped.frames(size_player, [], tmp_path / "shipped", wav=played)
    written = tmp_path / "written.wav"
    run_player(checked_player, "--wav", str(written))
    assert played.read_bytes() == written.read_bytes()
    theirs = sandbox_audio(bundled_project_dir() / "music" / MUSIC_FILE, tmp_path / "sandbox.wav")
    assert_same_soundtrack(played, theirs, "shipped intro")


def test_bundled_theme_matches_sandbox_audio(checked_player: Path, tmp_path: Path) -> None:
    player_wav = tmp_path / "player.wav"
    run_player(checked_player, "--wav", str(player_wav))
    theirs = sandbox_audio(bundled_project_dir() / "music" / MUSIC_FILE, tmp_path / "sandbox.wav")
    channels, width, rate, frames = wav_format(player_wav)
    assert (channels, width, rate) == (2, 2, 44100)
    assert frames > 70 * rate  # the whole ~75 s theme, not a prefix
    assert_same_soundtrack(player_wav, theirs, "bundled theme")


def small_song(path: Path) -> Path:
    """Six seconds at 96 ticks per beat, format 1 over four tracks: a tempo change, one note
    of every voice family (program changes on one channel), overlapping notes of one pitch
    (paired first in, first out), a note-on of velocity 0 as note-off, volume and pan
    controllers, pitch wheel, aftertouch and sysex to skip, every drum group on channel 10 and
    a note that is never released."""
    tpb = 96
    mid = mido.MidiFile(type=1, ticks_per_beat=tpb)

    def track(events: list[tuple[float, mido.Message | mido.MetaMessage]]) -> mido.MidiTrack:
        out, now = mido.MidiTrack(), 0
        for beat, msg in sorted(events, key=lambda e: e[0]):  # stable: equal beats keep order
            tick = round(beat * tpb)
            out.append(msg.copy(time=tick - now))
            now = tick
        return out

    meta = [
        (0, mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(100))),
        (0, mido.MetaMessage("time_signature", numerator=3, denominator=4)),
        (4, mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(150))),
    ]
    melodic: list[tuple[float, mido.Message]] = [
        (0, mido.Message("control_change", channel=0, control=7, value=90)),
        (0, mido.Message("control_change", channel=0, control=10, value=30)),
        (0, mido.Message("sysex", data=[0x7E, 0x7F, 0x09, 0x01])),
    ]
    for i, program in enumerate((0, 9, 19, 25, 33, 48, 52, 61, 71, 81, 89, 120)):
        on = 0.5 + i * 0.5
        pitch = 48 + (i * 5) % 24
        melodic.append((on, mido.Message("program_change", channel=0, program=program)))
        melodic.append((on, mido.Message("note_on", channel=0, note=pitch, velocity=70 + i * 4)))
        melodic.append((on + 0.45, mido.Message("note_on", channel=0, note=pitch, velocity=0)))
    melodic += [
        (1.0, mido.Message("pitchwheel", channel=0, pitch=2000)),
        (1.1, mido.Message("aftertouch", channel=0, value=40)),
    ]
    strings = [
        (0, mido.Message("program_change", channel=1, program=48)),
        (0, mido.Message("control_change", channel=1, control=10, value=110)),
        (1, mido.Message("note_on", channel=1, note=57, velocity=90)),
        (1.5, mido.Message("note_on", channel=1, note=57, velocity=60)),  # same pitch again
        (3, mido.Message("note_off", channel=1, note=57)),  # ends the first one
        (5, mido.Message("note_off", channel=1, note=57)),  # ends the second one
        (2, mido.Message("note_on", channel=1, note=64, velocity=80)),  # never released
    ]
    drums = []
    for i, key in enumerate((36, 38, 42, 46, 37, 45, 49, 51, 75, 36, 40, 57)):
        drums.append((0.25 + i * 0.5, mido.Message("note_on", channel=9, note=key, velocity=100)))
        drums.append((0.35 + i * 0.5, mido.Message("note_off", channel=9, note=key)))
    for events in (meta, melodic, strings, drums):
        mid.tracks.append(track(events))
    mid.save(path)
    return path


def bar_beat_as_seconds(project: Path) -> None:
    """Rewrite the project's scene times written as "bar:beat" as the seconds they stand for
    under its music now, so that the scenes stay where they are when the music is replaced."""
    tempo_map = load_midi(project / "music" / MUSIC_FILE).tempo_map
    for scene in (project / "scenes").glob("*.toml"):
        text = scene.read_text()
        scene_start = tomllib.loads(text)["scene"]["start"]

        def seconds(match: re.Match[str], scene_start: float = scene_start) -> str:
            bar, beat = int(match.group(2)), float(match.group(3))
            return f"{match.group(1)}{tempo_map.bar_beat_to_seconds(bar, beat) - scene_start!r}"

        scene.write_text(BAR_BEAT_TIME.sub(seconds, text))


def project_with_music(root: Path, midi: Path | None) -> Path:
    """A copy of the bundled project (as `sandbox new` makes it) with its music replaced, or
    removed. Scene times written as "bar:beat" follow the music's tempo map, so they are first
    written as the seconds they stand for under the bundled theme: the scenes stay where they
    were whatever the new music's bars are."""
    project = new_project(root).root
    theme = project / "music" / MUSIC_FILE
    bar_beat_as_seconds(project)
    theme.unlink()
    if midi is not None:
        theme.write_bytes(midi.read_bytes())
    return project


def test_a_small_song_of_every_voice_matches_sandbox_audio(tmp_path: Path) -> None:
    midi = small_song(tmp_path / "small.mid")
    project = project_with_music(tmp_path / "project", midi)
    player = build_unpacked(tmp_path / "build" / "intro", project=str(project), checked=True)
    player_wav = tmp_path / "player.wav"
    run_player(player, "--wav", str(player_wav))
    theirs = sandbox_audio(midi, tmp_path / "sandbox.wav")
    assert_same_soundtrack(player_wav, theirs, "small song")


def test_an_intro_without_music_writes_an_empty_wav(tmp_path: Path) -> None:
    from sandbox.core.project import open_project
    from sandbox.engine.engine import Engine
    from sandbox.gl.context import headless_context

    project = project_with_music(tmp_path / "project", None)
    engine = Engine(headless_context(), open_project(project))
    engine.load()
    assert engine.song is None and not engine.problems()  # the sandbox plays silence
    player = build_unpacked(tmp_path / "build" / "intro", project=str(project), checked=True)
    player_wav = tmp_path / "player.wav"
    run_player(player, "--wav", str(player_wav))
    assert wav_format(player_wav) == (2, 2, 44100, 0)
    assert player_wav.stat().st_size == 44  # the header alone, as `wave` writes it
