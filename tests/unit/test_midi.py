"""MIDI loading: tempo map, bars and beats, note pairing, corrupt files, the committed theme."""

from __future__ import annotations

import importlib.util
import itertools
import random
from pathlib import Path

import mido
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sandbox.audio.midi import TempoMap, TimeSignature, load_midi, parse_midi
from sandbox.core.errors import MidiError, SandboxError

ROOT = Path(__file__).resolve().parents[2]
THEME = ROOT / "music" / "theme.mid"


def meta(kind: str, time: int = 0, **kw) -> mido.MetaMessage:
    return mido.MetaMessage(kind, time=time, **kw)


def note(kind: str, pitch: int, time: int, ch: int = 0, vel: int = 100) -> mido.Message:
    return mido.Message(kind, note=pitch, velocity=vel, time=time, channel=ch)


def save(tmp_path: Path, mid: mido.MidiFile, name: str = "t.mid") -> Path:
    path = tmp_path / name
    mid.save(path)
    return path


# -- tempo map: hand-computed values ---------------------------------------------------------------


def test_ticks_to_seconds_by_hand_across_tempo_change():
    # 480 ticks per beat; 120 BPM for two beats (1 s), then 60 BPM.
    tm = TempoMap(480, [(0, 500_000), (960, 1_000_000)])
    assert tm.ticks_to_seconds(0) == 0.0
    assert tm.ticks_to_seconds(480) == pytest.approx(0.5)
    assert tm.ticks_to_seconds(960) == pytest.approx(1.0)
    assert tm.ticks_to_seconds(1440) == pytest.approx(2.0)
    assert tm.seconds_to_ticks(2.0) == pytest.approx(1440)
    assert tm.seconds_to_ticks(0.25) == pytest.approx(240)
    np.testing.assert_allclose(tm.ticks_to_seconds(np.array([0, 960, 1920])), [0.0, 1.0, 3.0])
    assert tm.bpm_at(0.5) == pytest.approx(120)
    assert tm.bpm_at(1.5) == pytest.approx(60)


def test_default_tempo_is_120_bpm_and_last_tempo_at_a_tick_wins():
    assert TempoMap(96, []).ticks_to_seconds(96) == pytest.approx(0.5)
    tm = TempoMap(100, [(0, 2_000_000), (0, 1_000_000)])
    assert tm.ticks_to_seconds(100) == pytest.approx(1.0)


def test_tempo_events_merge_from_every_track(tmp_path):
    conductor = mido.MidiTrack([meta("set_tempo", tempo=500_000), meta("end_of_track")])
    # The second tempo change lives in the instrument track, as some sequencers write it.
    part = mido.MidiTrack(
        [
            note("note_on", 60, 0),
            note("note_off", 60, 960),
            meta("set_tempo", tempo=250_000),
            note("note_on", 62, 960),
            note("note_off", 62, 480),
        ]
    )
    path = save(tmp_path, mido.MidiFile(type=1, ticks_per_beat=480, tracks=[conductor, part]))
    song = load_midi(path)
    assert song.format == 1
    # 960 ticks at 120 BPM = 1 s; 960 more at 240 BPM = 0.5 s; then 480 at 240 BPM = 0.25 s.
    np.testing.assert_allclose(song.notes["start_s"], [0.0, 1.5])
    np.testing.assert_allclose(song.notes["end_s"], [1.0, 1.75])
    assert song.duration == pytest.approx(1.75)


# -- tempo map: against mido's own clock -----------------------------------------------------------


def random_file(seed: int, file_format: int) -> mido.MidiFile:
    """Several tracks, tempo changes in the middle of tracks, overlapping notes."""
    rng = random.Random(seed)
    tpb = rng.choice([96, 384, 480, 960])
    n_tracks = 1 if file_format == 0 else rng.randint(2, 4)
    mid = mido.MidiFile(type=file_format, ticks_per_beat=tpb)
    for t in range(n_tracks):
        track = mido.MidiTrack()
        for _ in range(rng.randint(5, 25)):
            delta = rng.randint(0, 3 * tpb)
            if rng.random() < 0.25:
                bpm = rng.uniform(40, 220)
                track.append(meta("set_tempo", time=delta, tempo=mido.bpm2tempo(bpm)))
            else:
                pitch = rng.randint(30, 90)
                track.append(note("note_on", pitch, delta, ch=t))
                track.append(note("note_off", pitch, rng.randint(1, tpb), ch=t))
        mid.tracks.append(track)
    return mid


def mido_onsets(mid: mido.MidiFile) -> list[tuple[float, int, int]]:
    """(seconds, channel, pitch) of every note-on, timed by mido's own tempo handling."""
    now = 0.0
    out = []
    for msg in mid:  # iteration yields delta times in seconds (mido's tick2second per message)
        now += msg.time
        if msg.type == "note_on" and msg.velocity > 0:
            out.append((now, msg.channel, msg.note))
    return out


@pytest.mark.parametrize("file_format", [0, 1])
@pytest.mark.parametrize("seed", range(6))
def test_note_times_agree_with_mido_iteration(tmp_path, seed, file_format):
    mid = random_file(seed, file_format)
    song = load_midi(save(tmp_path, mid))
    n = song.notes
    ours = sorted(zip(n["start_s"], n["channel"], n["pitch"], strict=True))
    theirs = sorted(mido_onsets(mid))
    assert len(ours) == len(theirs) > 0
    for (s1, c1, p1), (s2, c2, p2) in zip(ours, theirs, strict=True):
        assert (c1, p1) == (c2, p2)
        assert s1 == pytest.approx(s2, abs=1e-9)
    assert song.duration == pytest.approx(mid.length, abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_seconds_to_ticks_inverts_ticks_to_seconds(seed):
    rng = random.Random(seed)
    tempos = [(rng.randint(0, 10_000), rng.randint(200_000, 2_000_000)) for _ in range(8)]
    tm = TempoMap(480, tempos)
    ticks = np.linspace(0, 12_000, 97)
    np.testing.assert_allclose(tm.seconds_to_ticks(tm.ticks_to_seconds(ticks)), ticks, atol=1e-6)


# -- bars and beats --------------------------------------------------------------------------------


def meter_map() -> TempoMap:
    """120 BPM: 2 bars of 4/4 (2 s each), 2 bars of 3/4 (1.5 s), then 6/8 (eighth beats)."""
    sigs = [TimeSignature(0, 4, 4), TimeSignature(3840, 3, 4), TimeSignature(3840 + 2880, 6, 8)]
    return TempoMap(480, [(0, 500_000)], sigs)


def test_bar_beat_to_seconds_honours_time_signature_changes():
    tm = meter_map()
    assert tm.bar_beat_to_seconds(1, 1) == 0.0
    assert tm.bar_beat_to_seconds(1, 3) == pytest.approx(1.0)
    assert tm.bar_beat_to_seconds(2, 1) == pytest.approx(2.0)
    assert tm.bar_beat_to_seconds(3, 1) == pytest.approx(4.0)
    assert tm.bar_beat_to_seconds(3, 3) == pytest.approx(5.0)
    assert tm.bar_beat_to_seconds(4, 1) == pytest.approx(5.5)
    assert tm.bar_beat_to_seconds(5, 1) == pytest.approx(7.0)
    assert tm.bar_beat_to_seconds(5, 2) == pytest.approx(7.25)  # 6/8: a beat is an eighth
    assert tm.bar_beat_to_seconds(6, 1) == pytest.approx(8.5)
    assert tm.bar_beat_to_seconds(2, 2.5) == pytest.approx(2.75)


def test_bar_beat_with_tempo_change_inside_a_bar():
    # 4/4, 120 BPM for two beats, then 60 BPM: bar 1 = 1 s + 2 s, bar 2 beat 2 = 3 s + 1 s.
    tm = TempoMap(480, [(0, 500_000), (960, 1_000_000)], [TimeSignature(0, 4, 4)])
    assert tm.bar_beat_to_seconds(2, 1) == pytest.approx(3.0)
    assert tm.bar_beat_to_seconds(2, 2) == pytest.approx(4.0)


def test_time_signature_change_mid_bar_starts_a_new_bar():
    tm = TempoMap(480, [], [TimeSignature(0, 4, 4), TimeSignature(480 * 6, 3, 4)])
    assert tm.bar_beat_to_seconds(2, 1) == pytest.approx(2.0)
    assert tm.bar_beat_to_seconds(3, 1) == pytest.approx(3.0)  # the change at beat 3 of bar 2


def test_bar_beat_rejects_zero():
    with pytest.raises(SandboxError):
        meter_map().bar_beat_to_seconds(0, 1)
    with pytest.raises(SandboxError):
        meter_map().bar_beat_to_seconds(1, 0.5)


def test_beat_grid_matches_bar_beat_to_seconds():
    tm = meter_map()
    grid = tm.beat_grid(0.0, 8.5)
    # 2 bars x 4 + 2 bars x 3 + one bar of 6 eighths + the downbeat of bar 6.
    assert len(grid) == 8 + 6 + 6 + 1
    for line in grid:
        assert line.seconds == pytest.approx(tm.bar_beat_to_seconds(line.bar, line.beat))
        assert line.is_bar_start == (line.beat == 1)
        assert tm.bar_beat_at(line.seconds) == (line.bar, pytest.approx(line.beat))
    assert [g.bar for g in grid if g.is_bar_start] == [1, 2, 3, 4, 5, 6]
    assert all(b.seconds > a.seconds for a, b in itertools.pairwise(grid))
    window = tm.beat_grid(4.9, 5.6)
    assert [(g.bar, g.beat) for g in window] == [(3, 3), (4, 1)]
    assert tm.beat_grid(3.0, 2.0) == []


# -- notes -----------------------------------------------------------------------------------------


def test_note_pairing_programs_and_controllers(tmp_path):
    track = mido.MidiTrack(
        [
            mido.Message("program_change", channel=2, program=33),
            mido.Message("control_change", channel=2, control=10, value=20),
            note("note_on", 40, 0, ch=2, vel=90),
            note("note_on", 40, 240, ch=2, vel=50),  # the same pitch again, overlapping
            note("note_on", 40, 240, ch=2, vel=0),  # velocity 0 is a note-off: ends the first
            note("note_off", 40, 480, ch=2),
            note("note_on", 36, 0, ch=9),  # a drum that is never released
            meta("end_of_track", time=480),
        ]
    )
    song = load_midi(save(tmp_path, mido.MidiFile(type=0, ticks_per_beat=480, tracks=[track])))
    n = song.notes
    assert len(n) == 3
    first, second, drum = n[0], n[1], n[2]
    assert (first["start_s"], first["end_s"], first["velocity"]) == (0.0, 0.5, 90)
    assert (second["start_s"], second["end_s"], second["velocity"]) == (0.25, 1.0, 50)
    assert first["program"] == 33 and first["pan"] == 20 and first["volume"] == 100
    assert drum["channel"] == 9 and drum["end_s"] == pytest.approx(1.5)
    assert song.duration == pytest.approx(1.5)
    assert song.first_note_s == 0.0


# -- corrupt files ---------------------------------------------------------------------------------


def test_missing_file(tmp_path):
    with pytest.raises(MidiError) as err:
        load_midi(tmp_path / "nope.mid")
    assert "nope.mid" in str(err.value)


def test_directory_is_not_a_midi_file(tmp_path):
    with pytest.raises(MidiError):
        load_midi(tmp_path)


@pytest.mark.parametrize(
    "data",
    [
        b"",
        b"hello, this is a text file\nnot MIDI\n",
        bytes(random.Random(1).randrange(256) for _ in range(300)),
        b"MThd\x00\x00\x00\x06\x00\x01\x00\x02",  # header cut short
        b"MThd\x00\x00\x00\x06\x00\x00\x00\x01\xe7\x28",  # SMPTE time division
    ],
    ids=["empty", "text", "garbage", "short-header", "smpte"],
)
def test_bad_files_raise_midi_error_naming_the_file(tmp_path, data):
    path = tmp_path / "bad.mid"
    path.write_bytes(data)
    with pytest.raises(MidiError) as err:
        load_midi(path)
    assert str(err.value).startswith(str(path))


@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_truncated_theme_raises_midi_error(tmp_path, fraction):
    data = THEME.read_bytes()
    path = tmp_path / "cut.mid"
    path.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(MidiError):
        load_midi(path)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(0, 255)), min_size=1, max_size=6))
def test_mutated_files_either_load_or_raise_midi_error(edits):
    data = bytearray(THEME.read_bytes())
    for where, value in edits:  # anywhere after the header chunk's magic and length
        data[8 + int(where * (len(data) - 9))] = value
    try:
        song = parse_midi(bytes(data), "fuzz.mid")
    except MidiError as exc:
        assert exc.path == "fuzz.mid"
    else:
        assert np.isfinite(song.duration)


# -- the committed theme ---------------------------------------------------------------------------


def test_theme_shape():
    song = load_midi(THEME)
    assert song.format == 1
    assert THEME.stat().st_size < 16_000
    assert 72.0 <= song.duration <= 78.0
    assert song.first_note_s == pytest.approx(8.0, abs=0.5)
    assert len(song.tempo_map.tempos) >= 2
    assert len(song.time_signatures) >= 2
    channels = set(song.notes["channel"].tolist())
    assert 9 in channels and len(channels) >= 5
    # It builds up: more notes per second in the second half of the music than in the first.
    starts = song.notes["start_s"]
    mid = (8.0 + song.duration) / 2
    assert (starts >= mid).sum() > (starts < mid).sum()


def test_compose_script_reproduces_the_committed_theme(tmp_path):
    spec = importlib.util.spec_from_file_location("compose_theme", ROOT / "tools/compose_theme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path / "theme.mid"
    assert module.main(["--out", str(out)]) == 0
    assert out.read_bytes() == THEME.read_bytes()
