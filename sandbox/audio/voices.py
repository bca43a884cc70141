"""The synthesiser's instruments: General MIDI programs → voice families, ADSR envelopes, drums.

Every function returns one note's mono samples as a numpy array that starts and ends at zero, so
notes can be summed into the mix without clicks. Nothing here loops over samples in Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

import numpy as np

from sandbox.procgen import lcg

TABLE_SIZE = 2048


@dataclass(frozen=True)
class Voice:
    """A harmonic instrument: wavetable spectrum, ADSR (seconds; sustain is a level), modulation."""

    name: str
    harmonics: tuple[float, ...]  # amplitude of harmonic 1, 2, 3, …
    attack: float
    decay: float
    sustain: float
    release: float
    detune_cents: tuple[float, ...] = (0.0,)  # unison copies, spread across the stereo field
    vibrato_hz: float = 0.0
    vibrato_cents: float = 0.0
    vibrato_delay: float = 0.0  # seconds before the vibrato fades in, as a player would do
    gain: float = 1.0


def _saw(n: int, tilt: float = 1.0) -> tuple[float, ...]:
    return tuple(1.0 / k**tilt for k in range(1, n + 1))


PIANO = Voice("piano", _saw(12, 1.6), 0.004, 1.4, 0.0, 0.35, gain=0.9)
BELL = Voice("bell", (1.0, 0.0, 0.35, 0.0, 0.0, 0.2, 0.0, 0.12), 0.002, 1.8, 0.0, 0.6, gain=0.7)
ORGAN = Voice("organ", (1.0, 0.8, 0.5, 0.4, 0.0, 0.25, 0.0, 0.2), 0.02, 0.1, 0.9, 0.1, gain=0.5)
PLUCK = Voice("pluck", _saw(10, 1.4), 0.003, 0.6, 0.0, 0.15, gain=0.8)
BASS = Voice("bass", _saw(14, 1.25), 0.008, 0.3, 0.7, 0.09, gain=1.1)
STRINGS = Voice(
    "strings", _saw(24, 1.0), 0.12, 0.3, 0.85, 0.35, (-9.0, 0.0, 9.0), 5.5, 10.0, 0.3, gain=0.45
)
CHOIR = Voice(
    "choir", (1.0, 0.55, 0.7, 0.25, 0.12, 0.06), 0.35, 0.4, 0.9, 0.6, (-7.0, 7.0), 5.0, 9.0,
    0.2, gain=0.5,
)  # fmt: skip
BRASS = Voice("brass", _saw(20, 0.9), 0.05, 0.25, 0.75, 0.15, (-5.0, 5.0), gain=0.45)
REED = Voice("reed", (1.0, 0.15, 0.55, 0.1, 0.25, 0.05), 0.04, 0.1, 0.9, 0.12, (0.0,), 5.0, 8.0)
THEREMIN = Voice(
    "theremin", (1.0, 0.18, 0.08, 0.03), 0.09, 0.2, 0.9, 0.3, (0.0,), 6.2, 28.0, 0.12, gain=0.8
)
PAD = Voice("pad", _saw(16, 1.6), 0.8, 1.0, 0.9, 1.2, (-11.0, -4.0, 4.0, 11.0), 0.3, 6.0, 0.0, 0.5)

# General MIDI program ranges (exclusive upper bound) → voice.
_PROGRAM_RANGES: tuple[tuple[int, Voice], ...] = (
    (8, PIANO),  # pianos
    (16, BELL),  # chromatic percussion: celesta, glockenspiel, music box, …
    (24, ORGAN),
    (32, PLUCK),  # guitars
    (40, BASS),
    (52, STRINGS),  # solo strings and string ensembles
    (56, CHOIR),  # choir, voice, synth voice, orchestra hit
    (64, BRASS),
    (80, REED),  # reeds and pipes
    (88, THEREMIN),  # synth leads
    (104, PAD),  # synth pads and effects
    (128, PLUCK),  # ethnic, percussive, sound effects
)


def voice_for_program(program: int) -> Voice:
    """The voice a General MIDI program (0-127) plays with."""
    for end, voice in _PROGRAM_RANGES:
        if program < end:
            return voice
    return PLUCK


@lru_cache(maxsize=256)
def wavetable(harmonics: tuple[float, ...], count: int) -> np.ndarray:
    """One cycle of the first `count` harmonics (band-limited), peak-normalised, TABLE_SIZE + 1."""
    phase = np.arange(TABLE_SIZE + 1) * (2 * np.pi / TABLE_SIZE)
    table = np.zeros(TABLE_SIZE + 1)
    for k, amp in enumerate(harmonics[: max(1, count)], start=1):
        if amp:
            table += amp * np.sin(k * phase)
    peak = np.abs(table).max()
    return table / peak if peak > 0 else table


def tone_frames(gate: float, voice: Voice, rate: int) -> int:
    """How many frames `tone` returns for a note held `gate` seconds: through its release."""
    return int(np.ceil((gate + max(voice.release, 5e-3)) * rate)) + 1


def adsr(gate: float, voice: Voice, rate: int) -> np.ndarray:
    """Envelope for a note held `gate` seconds: 0 → attack → decay → sustain → release → 0."""
    a, d, s, r = max(voice.attack, 1e-3), max(voice.decay, 1e-3), voice.sustain, voice.release
    r = max(r, 5e-3)
    n = tone_frames(gate, voice, rate)
    t = np.arange(n) / rate
    held = np.where(t < a, t / a, s + (1.0 - s) * np.exp(-(t - a) * (3.0 / d)))
    level_at_gate = gate / a if gate < a else s + (1.0 - s) * np.exp(-(gate - a) * (3.0 / d))
    fall = np.clip(1.0 - (t - gate) / r, 0.0, 1.0) ** 2
    env = np.where(t < gate, held, level_at_gate * fall)
    env[-1] = 0.0
    return env


def tone(pitch: int, gate: float, voice: Voice, rate: int) -> tuple[np.ndarray, np.ndarray]:
    """(left, right) samples of one harmonic note, with unison detune spread across the field."""
    env = adsr(gate, voice, rate)
    n = len(env)
    freq = 440.0 * 2.0 ** ((pitch - 69) / 12.0)
    t = np.arange(n) / rate
    if voice.vibrato_cents:
        fade = np.clip((t - voice.vibrato_delay) / 0.4, 0.0, 1.0)
        bend = fade * voice.vibrato_cents * np.sin(2 * np.pi * voice.vibrato_hz * t)
        cycles = np.cumsum(freq * 2.0 ** (bend / 1200.0)) / rate
    else:
        cycles = freq * t
    spread = max(voice.detune_cents, key=abs) + voice.vibrato_cents
    count = int(0.45 * rate / (freq * 2 ** (abs(spread) / 1200)))
    table = wavetable(voice.harmonics, count)
    # pos may round up to TABLE_SIZE in float32: the table's extra entry and slope cover it.
    slope = np.diff(table, append=table[1]).astype(np.float32)
    table = table.astype(np.float32)
    left = np.zeros(n, dtype=np.float32)
    right = np.zeros(n, dtype=np.float32)
    copies = len(voice.detune_cents)
    for i, cents in enumerate(voice.detune_cents):
        # Phase offsets per copy avoid the comb-filter flam of identical starting phases.
        phase = (cycles * 2.0 ** (cents / 1200.0) + i * 0.37) % 1.0  # float64: long notes
        pos = (phase * TABLE_SIZE).astype(np.float32)
        i0 = pos.astype(np.int32)
        wave = table[i0] + slope[i0] * (pos - i0)
        p = 0.5 if copies == 1 else i / (copies - 1)
        left += wave * np.float32(np.cos(p * np.pi / 2))
        right += wave * np.float32(np.sin(p * np.pi / 2))
    scale = (env * (voice.gain / np.sqrt(copies))).astype(np.float32)
    return left * scale, right * scale


# -- noise -----------------------------------------------------------------------------------------


class NoiseSource(Protocol):
    """What the drums draw their noise from: LcgNoise, or any numpy Generator in tests."""

    def standard_normal(self, size: int) -> np.ndarray: ...


_LCG_MASK = np.uint64(lcg.M - 1)
_lcg_steps: tuple[np.ndarray, np.ndarray] = (np.ones(0, np.uint64), np.zeros(0, np.uint64))


def _lcg_jumps(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(a_k, c_k) for k = 1..n with X(k) = a_k·X(0) + c_k (mod 2^32), so n LCG steps are one
    vectorised expression; uint64 wraps modulo 2^64, a multiple of 2^32. Grown and kept."""
    global _lcg_steps
    if len(_lcg_steps[0]) < n:
        size = 1 << max(16, (n - 1).bit_length())
        a_k = np.cumprod(np.full(size, lcg.A, dtype=np.uint64))
        powers = np.concatenate(([np.uint64(1)], a_k[:-1]))  # a^0 .. a^(k-1)
        c_k = np.uint64(lcg.C) * np.cumsum(powers, dtype=np.uint64)
        _lcg_steps = (a_k & _LCG_MASK, c_k & _LCG_MASK)
    return _lcg_steps[0][:n], _lcg_steps[1][:n]


class LcgNoise:
    """Near-Gaussian white noise from the thesis's LCG (sandbox/procgen/lcg.py), so that the C
    player draws the very same values: each value is the sum of four uniform draws (the high 24
    bits of a step, exact in float64), centred and scaled to unit variance."""

    DRAWS = 4

    def __init__(self, seed: int) -> None:
        self.state = lcg.Lcg(seed).state

    def standard_normal(self, size: int) -> np.ndarray:
        """The next `size` values of the stream."""
        if size <= 0:
            return np.zeros(0)
        a_k, c_k = _lcg_jumps(size * self.DRAWS)
        states = (a_k * np.uint64(self.state) + c_k) & _LCG_MASK
        self.state = int(states[-1])
        uniform = (states >> np.uint64(8)).astype(np.float64) / float(1 << 24)
        # Variance of a sum of four U(0, 1) is 1/3; the sums are exact in any order.
        return (uniform.reshape(size, self.DRAWS).sum(axis=1) - 2.0) * math.sqrt(3.0)


# -- drums (General MIDI percussion key map, channel 10) -------------------------------------------


def _fade(x: np.ndarray, rate: int, fade_in: float = 0.001, fade_out: float = 0.01) -> np.ndarray:
    """Force a hit to start and end at zero."""
    n_in = max(2, int(fade_in * rate))
    n_out = max(2, int(fade_out * rate))
    x[:n_in] *= np.linspace(0.0, 1.0, n_in)
    x[-n_out:] *= np.linspace(1.0, 0.0, n_out)
    return x


def _highpass(x: np.ndarray, times: int = 1) -> np.ndarray:
    for _ in range(times):
        x = np.diff(x, prepend=0.0)
    return x


def _smooth(x: np.ndarray, width: int) -> np.ndarray:
    return np.convolve(x, np.ones(width) / width, mode="same")


LONGEST_DRUM_S = 2.6  # a crash: no hit lasts longer (a song renders in blocks: what reaches one)


def drum(pitch: int, rng: NoiseSource, rate: int) -> tuple[np.ndarray, float]:
    """(mono samples, pan 0..1) of one percussion hit for a General MIDI drum key."""

    def env(length: float, tau: float) -> tuple[np.ndarray, np.ndarray]:
        t = np.arange(int(length * rate)) / rate
        return t, np.exp(-t / tau)

    if pitch in (35, 36):  # kicks
        t, e = env(0.45, 0.12)
        freq = 44.0 + 110.0 * np.exp(-t * 28.0)
        body = np.sin(2 * np.pi * np.cumsum(freq) / rate) * e
        click = _highpass(rng.standard_normal(t.size)) * np.exp(-t / 0.004) * 0.3
        return _fade(body + click, rate), 0.5
    if pitch in (38, 40, 37, 39):  # snares, side stick, clap
        t, e = env(0.3, 0.07 if pitch != 37 else 0.02)
        noise = _smooth(_highpass(rng.standard_normal(t.size)), 3) * e
        body = np.sin(2 * np.pi * np.cumsum(175.0 + 60.0 * np.exp(-t * 40.0)) / rate)
        body *= np.exp(-t / 0.05)
        return _fade(0.8 * noise + 0.5 * body, rate), 0.45
    if pitch in (42, 44, 46):  # hi-hats: closed, pedal, open
        t, e = env(0.5 if pitch == 46 else 0.12, 0.18 if pitch == 46 else 0.03)
        return _fade(_highpass(rng.standard_normal(t.size), 2) * e * 0.22, rate), 0.65
    if pitch in (41, 43, 45, 47, 48, 50):  # toms, low to high
        t, e = env(0.7, 0.22)
        base = 70.0 * 2 ** ((pitch - 41) / 9.0)
        body = np.sin(2 * np.pi * np.cumsum(base + base * 0.6 * np.exp(-t * 18.0)) / rate) * e
        return _fade(body * 0.9, rate), 0.25 + (pitch - 41) * 0.055
    if pitch in (49, 52, 55, 57):  # crash, china, splash, crash 2
        t, e = env(LONGEST_DRUM_S if pitch != 55 else 1.0, 0.7 if pitch != 55 else 0.25)
        noise = _highpass(rng.standard_normal(t.size)) * e * 0.4
        return _fade(noise, rate, fade_out=0.05), 0.35 if pitch == 49 else 0.7
    if pitch in (51, 53, 59):  # rides, bell
        t, e = env(1.2, 0.35)
        ping = np.sin(2 * np.pi * 3200.0 * t) * np.exp(-t / 0.15) * 0.08
        noise = _highpass(rng.standard_normal(t.size), 2) * e * 0.12
        return _fade(ping + noise, rate, fade_out=0.05), 0.7
    t, e = env(0.15, 0.03)  # everything else: a short filtered tick
    return _fade(_smooth(_highpass(rng.standard_normal(t.size)), 2) * e * 0.3, rate), 0.5
