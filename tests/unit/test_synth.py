"""The synthesiser: determinism, length, range, silence, onset timing, clicks, cache, WAV."""

from __future__ import annotations

import wave
from pathlib import Path

import mido
import numpy as np
import pytest

from sandbox.audio import voices
from sandbox.audio.midi import load_midi
from sandbox.audio.synth import (
    SynthSettings,
    _ToneCache,
    render_cached,
    render_length,
    render_song,
    soft_limit,
    tone_key,
)
from sandbox.audio.wav import read_wav, write_wav
from sandbox.core.errors import MidiError

RATE = 22050  # half rate keeps the tests fast; the code path is the same


def write_song(path: Path, notes: list[tuple[float, float, int, int, int]], bpm: float = 120):
    """notes: (start beat, length in beats, channel, program, pitch), one track per channel."""
    tpb = 480
    mid = mido.MidiFile(type=1, ticks_per_beat=tpb)
    mid.tracks.append(mido.MidiTrack([mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm))]))
    for ch in sorted({n[2] for n in notes}):
        events = []
        for start, length, c, program, pitch in notes:
            if c == ch:
                on, off = round(start * tpb), round((start + length) * tpb)
                events.append((on, 1, mido.Message("program_change", channel=ch, program=program)))
                events.append(
                    (on, 2, mido.Message("note_on", channel=ch, note=pitch, velocity=110))
                )
                events.append((off, 0, mido.Message("note_off", channel=ch, note=pitch)))
        track, now = mido.MidiTrack(), 0
        for tick, _, msg in sorted(events, key=lambda e: e[:2]):
            track.append(msg.copy(time=tick - now))
            now = tick
        mid.tracks.append(track)
    mid.save(path)
    return path


@pytest.fixture
def small_song(tmp_path):
    """Two seconds: a bass line, a pad chord, a lead, drums; the first note at beat 1 (0.5 s)."""
    notes = [(1 + i * 0.5, 0.4, 0, 33, 38 + (i % 3) * 7) for i in range(5)]
    notes += [(1, 2, 1, 89, p) for p in (57, 62, 65)]
    notes += [(2, 1, 2, 80, 69), (3, 0.5, 2, 80, 68)]
    notes += [(1 + i * 0.5, 0.1, 9, 0, k) for i, k in enumerate((36, 42, 38, 42, 49, 45))]
    return load_midi(write_song(tmp_path / "small.mid", notes))


def test_render_is_deterministic_and_the_right_shape(small_song):
    settings = SynthSettings(rate=RATE)
    a = render_song(small_song, settings)
    b = render_song(small_song, settings)
    assert a.dtype == np.float32 and a.shape == (render_length(small_song, settings), 2)
    assert a.shape[0] == int(np.ceil((small_song.duration + settings.tail_s) * RATE))
    np.testing.assert_array_equal(a, b)
    c = render_song(small_song, SynthSettings(rate=RATE, seed=7))
    assert not np.array_equal(a, c)  # the seed drives the drums' noise


def test_render_is_finite_bounded_and_silent_before_the_first_note(small_song):
    pcm = render_song(small_song, SynthSettings(rate=RATE))
    assert np.isfinite(pcm).all()
    assert np.abs(pcm).max() <= 1.0
    first = int(small_song.first_note_s * RATE)
    assert first == RATE // 2
    assert not pcm[:first].any()
    assert np.abs(pcm[first : first + RATE // 10]).max() > 0.01


def test_each_distinct_tone_is_synthesised_once_and_the_render_is_byte_identical(
    tmp_path, monkeypatch
):
    """The render reuses a tone for every note that plays it; against synthesising each note
    afresh (the render before the cache) every byte is the same."""
    riff = [(i * 0.5, 0.4, 0, 33, (38, 45, 38, 50)[i % 4]) for i in range(16)]  # repeats
    chords = [(i * 2, 2, 1, 89, p) for i in range(4) for p in (57, 62, 65)]
    lead = [(1 + i, 0.5 + 0.25 * (i % 2), 2, 80, 69) for i in range(6)]  # two lengths
    drums = [(i * 0.5, 0.1, 9, 0, (36, 42)[i % 2]) for i in range(16)]
    song = load_midi(write_song(tmp_path / "repeats.mid", riff + chords + lead + drums))
    settings = SynthSettings(rate=RATE)
    calls: list[tuple] = []
    tone = voices.tone
    monkeypatch.setattr(voices, "tone", lambda *args: calls.append(args) or tone(*args))
    cached = render_song(song, settings)
    distinct, tonal = len(calls), len(riff + chords + lead)
    # Once each; equal gates are equal floats (a tick grid's seconds differ in the last bits).
    assert len(set(calls)) == distinct and distinct <= tonal - 9  # the chords repeat 3 x 3

    def afresh(self, index: int, rate: int) -> tuple[np.ndarray, np.ndarray]:
        return tone(*tone_key(song.notes[index]), rate)

    monkeypatch.setattr(_ToneCache, "take", afresh)
    assert render_song(song, settings).tobytes() == cached.tobytes()


def test_dense_loud_song_stays_inside_the_limit(tmp_path):
    notes = [(0, 2, ch, 80 + ch, 30 + 5 * i) for ch in range(6) for i in range(8)]
    song = load_midi(write_song(tmp_path / "loud.mid", notes))
    pcm = render_song(song, SynthSettings(rate=RATE, reverb=0.0))
    assert np.abs(pcm).max() <= 1.0
    assert np.abs(pcm).max() > 0.8  # the limiter, not silence, keeps it in range


def onsets(pcm: np.ndarray, rate: int) -> list[float]:
    """Times where the next 5 ms hold 8 dB more energy than the previous 20 ms (1 ms hops)."""
    mono = pcm.mean(axis=1).astype(np.float64)
    hop = rate // 1000
    frames = len(mono) // hop
    energy = (mono[: frames * hop].reshape(frames, hop) ** 2).mean(axis=1) + 1e-12
    floor = energy.max() * 1e-4
    found: list[float] = []
    for i in range(20, frames - 5):
        after = energy[i : i + 5].mean()
        if after > floor and after > 6 * energy[i - 20 : i].mean():
            t = i * hop / rate
            if not found or t - found[-1] > 0.1:
                found.append(t)
    return found


@pytest.mark.parametrize("channel, program, pitch", [(0, 0, 60), (0, 33, 40), (9, 0, 38)])
def test_onsets_land_within_10_ms_of_note_ons(tmp_path, channel, program, pitch):
    beats = [0.5, 1.7, 2.6, 4.1]  # at 120 BPM: 0.25 s, 0.85 s, 1.3 s, 2.05 s
    notes = [(b, 0.3, channel, program, pitch) for b in beats]
    song = load_midi(write_song(tmp_path / "onsets.mid", notes))
    found = onsets(render_song(song, SynthSettings(rate=RATE)), RATE)
    expected = [b * 0.5 for b in beats]
    assert len(found) == len(expected), found
    for got, want in zip(found, expected, strict=True):
        assert abs(got - want) <= 0.010


def test_envelopes_and_notes_start_and_end_at_zero():
    for program in range(0, 128, 4):
        voice = voices.voice_for_program(program)
        for gate in (0.005, 0.05, 1.0):
            env = voices.adsr(gate, voice, RATE)
            assert env[0] == 0.0 and env[-1] == 0.0
            assert env.max() <= 1.0
            left, right = voices.tone(48 + program % 40, gate, voice, RATE)
            assert left[0] == right[0] == 0.0 and left[-1] == right[-1] == 0.0
    rng = np.random.default_rng(0)
    for key in range(27, 88):
        hit, pan = voices.drum(key, rng, RATE)
        assert hit[0] == 0.0 and hit[-1] == 0.0 and 0.0 <= pan <= 1.0


def test_note_edges_have_no_clicks():
    # The largest sample step in the first and last 2 ms stays far below a full-scale jump.
    for voice in (voices.BASS, voices.ORGAN, voices.PIANO, voices.THEREMIN):
        left, _ = voices.tone(45, 0.2, voice, RATE)
        edge = int(0.002 * RATE)
        steps = np.abs(np.diff(left))
        assert steps[:edge].max() < 0.1 * np.abs(left).max()
        assert steps[-edge:].max() < 0.1 * np.abs(left).max()


def test_program_families():
    assert voices.voice_for_program(0) is voices.PIANO
    assert voices.voice_for_program(19) is voices.ORGAN
    assert voices.voice_for_program(33) is voices.BASS
    assert voices.voice_for_program(48) is voices.STRINGS
    assert voices.voice_for_program(52) is voices.CHOIR
    assert voices.voice_for_program(61) is voices.BRASS
    assert voices.voice_for_program(80) is voices.THEREMIN
    assert voices.voice_for_program(89) is voices.PAD


def test_wavetables_are_band_limited():
    table = voices.wavetable(voices.BASS.harmonics, 3)
    spectrum = np.abs(np.fft.rfft(table[:-1]))
    assert spectrum[4:].max() < 1e-9 * spectrum.max()
    assert spectrum[3] > 0.01 * spectrum.max()


def test_soft_limit():
    x = np.linspace(-10, 10, 2001)
    y = soft_limit(x)
    assert np.all(np.diff(y) >= 0)  # monotonic: no fold-over distortion
    assert np.abs(y).max() <= 1.0
    assert np.abs(soft_limit(np.array([2.0]))).max() < 1.0
    small = np.abs(x) <= 0.7
    np.testing.assert_array_equal(y[small], x[small])
    assert soft_limit(np.array([np.nan]))[0] == 0.0


def test_render_cached_renders_once_per_content(tmp_path, small_song):
    settings = SynthSettings(rate=RATE)
    path = Path(small_song.path)
    cache = tmp_path / "cache"
    (cache / "other").mkdir(parents=True)
    keep = cache / "small-extra-0123456789abcdef01234567.npy"  # another song's file: left alone
    keep.write_bytes(b"x")
    first = render_cached(path, cache, settings)
    assert not first.from_cache and first.rate == RATE
    second = render_cached(path, cache, settings)
    assert second.from_cache
    np.testing.assert_array_equal(first.pcm, second.pcm)
    write_song(path, [(0, 1, 0, 0, 60)])  # the watcher reports a change: new content
    third = render_cached(path, cache, settings)
    assert not third.from_cache and third.pcm.shape != first.pcm.shape
    entries = sorted(p.name for p in cache.glob("small-*.npy"))
    assert len(entries) == 2 and keep.name in entries
    for entry in cache.glob("small-*.npy"):  # a damaged entry is rendered again
        if entry != keep:
            entry.write_bytes(b"garbage")
    assert not render_cached(path, cache, settings).from_cache


def test_render_cached_reports_bad_files(tmp_path):
    with pytest.raises(MidiError):
        render_cached(tmp_path / "missing.mid", tmp_path / "cache")
    bad = tmp_path / "bad.mid"
    bad.write_text("not midi")
    with pytest.raises(MidiError):
        render_cached(bad, tmp_path / "cache")


def test_write_wav_round_trip(tmp_path):
    t = np.arange(RATE // 10) / RATE
    pcm = np.stack([np.sin(2 * np.pi * 440 * t), 0.5 * np.cos(2 * np.pi * 220 * t)], axis=1)
    pcm[0, 0] = 3.0  # out of range: clipped, not wrapped
    path = tmp_path / "out.wav"
    write_wav(path, pcm, RATE)
    with wave.open(str(path)) as w:
        assert (w.getnchannels(), w.getsampwidth(), w.getframerate()) == (2, 2, RATE)
        assert w.getnframes() == len(pcm)
    back, rate = read_wav(path)
    assert rate == RATE
    assert back[0, 0] == pytest.approx(1.0)
    np.testing.assert_allclose(back[1:], pcm[1:], atol=1.0 / 32767)
    write_wav(tmp_path / "mono.wav", pcm[:, 0], RATE)
    assert read_wav(tmp_path / "mono.wav")[0].shape == (len(pcm), 1)
