"""A deterministic numpy synthesiser: Song → float32 stereo PCM, and a content-hash render cache.

Each note is rendered as one vectorised block (voices.py) and added into the mix; a convolution
reverb built from seeded noise glues it together; a soft limiter keeps the result inside [-1, 1].
The same Song, rate and seed always give the same samples.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.audio import voices
from sandbox.audio.midi import DRUM_CHANNEL, Song, parse_midi
from sandbox.core.errors import MidiError

DEFAULT_RATE = 44100
DEFAULT_SEED = 1996
TAIL_S = 1.5  # rendered after the song's last event so releases and the reverb can ring out
MASTER_GAIN = 0.32
LIMIT_KNEE = 0.7
_KEY_LEN = 24
REVERB_STREAM = 0x5EB
NOTES_SHARE = 0.8  # of a render's time, measured on the bundled theme (the reverb: the rest)
Progress = Callable[[float], None]  # told the fraction of a render done, 0..1


@dataclass(frozen=True)
class SynthSettings:
    """What a render depends on besides the Song; part of the cache key."""

    rate: int = DEFAULT_RATE
    seed: int = DEFAULT_SEED
    reverb: float = 0.22  # wet level of the reverb send
    reverb_s: float = 2.4  # RT60-like length of the reverb tail
    tail_s: float = TAIL_S


def render_length(song: Song, settings: SynthSettings = SynthSettings()) -> int:
    """Number of frames render_song returns for `song`: its duration plus the tail."""
    return int(np.ceil((song.duration + settings.tail_s) * settings.rate))


def render_song(
    song: Song, settings: SynthSettings = SynthSettings(), progress: Progress | None = None
) -> np.ndarray:
    """Render `song` to a (frames, 2) float32 array in [-1, 1]; `progress(fraction)` is told
    how far it is, now and then (the notes are most of the work, the reverb the rest)."""
    rate = settings.rate
    frames = render_length(song, settings)
    mix = np.zeros((frames, 2))
    every = max(1, len(song.notes) // 100)
    tones = _ToneCache(song)
    for index, note in enumerate(song.notes):
        if progress is not None and index % every == 0:
            progress(NOTES_SHARE * index / len(song.notes))
        start = int(note["start_s"] * rate + 0.5)
        if start >= frames:
            continue
        level = (note["velocity"] / 127.0) ** 1.5 * (note["volume"] / 127.0)
        if note["channel"] == DRUM_CHANNEL:
            noise = voices.LcgNoise(noise_seed(settings.seed, index))
            hit, pan = voices.drum(int(note["pitch"]), noise, rate)
            pan = 0.5 * pan + 0.5 * (note["pan"] / 127.0)
            left = hit * np.cos(pan * np.pi / 2)
            right = hit * np.sin(pan * np.pi / 2)
        else:
            left, right = tones.take(index, rate)
            pan = note["pan"] / 127.0
            # Equal-power pan scaled so the centre keeps unity gain on each side.
            left = left * np.cos(pan * np.pi / 2) * np.sqrt(2)
            right = right * np.sin(pan * np.pi / 2) * np.sqrt(2)
        n = min(len(left), frames - start)
        mix[start : start + n, 0] += level * left[:n]
        mix[start : start + n, 1] += level * right[:n]
    if progress is not None:
        progress(NOTES_SHARE)
    if settings.reverb > 0 and frames:
        wet = reverb(mix.mean(axis=1), settings)
        # The FFT leaves ~1e-17 of round-off everywhere: keep the silence before the music exact.
        sounding = np.flatnonzero(mix.any(axis=1))
        wet[: sounding[0] if len(sounding) else frames] = 0.0
        mix += settings.reverb * wet
    pcm = soft_limit(mix * MASTER_GAIN).astype(np.float32)
    if progress is not None:
        progress(1.0)
    return pcm


ToneKey = tuple[int, float, voices.Voice]  # (pitch, gate in seconds, voice): a tone's inputs


def tone_key(note: np.void) -> ToneKey:
    """What `voices.tone` makes of a (non-drum) note: equal keys give identical samples."""
    gate = max(float(note["end_s"] - note["start_s"]), 0.02)
    return int(note["pitch"]), gate, voices.voice_for_program(int(note["program"]))


class _ToneCache:
    """Each distinct tone of a song synthesised once (a song repeats its notes: the bundled
    theme has 189 distinct tones in 477) and dropped after the last note that plays it, so the
    render holds only the tones still to come. The samples are the very same arrays, so the mix
    is byte-identical to synthesising every note."""

    def __init__(self, song: Song):
        self._keys: dict[int, ToneKey] = {}
        self._last: dict[ToneKey, int] = {}
        for index, note in enumerate(song.notes):
            if note["channel"] != DRUM_CHANNEL:
                key = self._keys[index] = tone_key(note)
                self._last[key] = index
        self._tones: dict[ToneKey, tuple[np.ndarray, np.ndarray]] = {}

    def take(self, index: int, rate: int) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) of note `index`'s tone (read-only: the next notes share it)."""
        key = self._keys[index]
        tone = self._tones.get(key)
        if tone is None:
            tone = voices.tone(*key, rate)
        if self._last[key] == index:
            self._tones.pop(key, None)
        else:
            self._tones[key] = tone
        return tone


def noise_seed(seed: int, stream: int) -> int:
    """The LCG seed of one noise stream: a drum hit's is its note index, the reverb's
    REVERB_STREAM (the same (seed, stream) pairs as the numpy generators this replaced)."""
    return (seed << 16) + stream


def reverb(send: np.ndarray, settings: SynthSettings) -> np.ndarray:
    """Stereo wet signal: `send` convolved with two decorrelated, decaying noise responses."""
    rate = settings.rate
    noise = voices.LcgNoise(noise_seed(settings.seed, REVERB_STREAM))
    length = int(settings.reverb_s * rate)
    t = np.arange(length) / rate
    decay = np.exp(-t * (6.91 / settings.reverb_s))  # -60 dB at reverb_s
    predelay = int(0.025 * rate)
    ir = noise.standard_normal(2 * length).reshape(2, length) * decay
    # Darken the tail: a moving average removes the fizz of white noise.
    kernel = np.ones(6) / 6
    ir = np.stack([np.convolve(ch, kernel, mode="same") for ch in ir])
    ir[:, :predelay] = 0.0
    ir /= np.sqrt((ir**2).sum(axis=1, keepdims=True))
    size = 1 << int(np.ceil(np.log2(len(send) + length)))
    spectrum = np.fft.rfft(send, size)
    wet = np.fft.irfft(spectrum[None, :] * np.fft.rfft(ir, size, axis=1), size, axis=1)
    return wet[:, : len(send)].T


def soft_limit(x: np.ndarray, knee: float = LIMIT_KNEE) -> np.ndarray:
    """Linear below `knee`, tanh-shaped above it, within [-1, 1]; NaN becomes silence."""
    x = np.nan_to_num(x, nan=0.0, posinf=1.0, neginf=-1.0)
    mag = np.abs(x)
    over = mag > knee
    shaped = knee + (1.0 - knee) * np.tanh((mag - knee) / (1.0 - knee))
    return np.where(over, np.sign(x) * shaped, x)


# -- cache -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Rendered:
    """A render: the PCM, its rate, the Song it came from and whether it came from the cache."""

    pcm: np.ndarray
    rate: int
    song: Song
    from_cache: bool


def _code_hash() -> bytes:
    """The synthesiser's own source is part of the key: changing a voice re-renders."""
    digest = hashlib.sha256()
    for source in (Path(voices.__file__), Path(__file__)):
        digest.update(source.read_bytes())
    return digest.digest()


def cache_key(data: bytes, settings: SynthSettings = SynthSettings()) -> str:
    """Hex key of a render: the .mid bytes, the settings and the synthesiser's code."""
    digest = hashlib.sha256(data)
    digest.update(repr(settings).encode())
    digest.update(_code_hash())
    return digest.hexdigest()[:_KEY_LEN]


def render_cached(
    path: str | Path,
    cache_dir: str | Path,
    settings: SynthSettings = SynthSettings(),
    progress: Progress | None = None,
) -> Rendered:
    """Render `path`, or load the render of identical content from `cache_dir`; `progress` as
    for `render_song` (told 1.0 at once for a render from the cache).

    Older renders of the same file name are removed so the cache holds one render per song.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MidiError(f"cannot read MIDI file: {exc.strerror or exc}", path) from exc
    song = parse_midi(data, path)
    cache_dir = Path(cache_dir)
    target = cache_dir / f"{path.stem}-{cache_key(data, settings)}.npy"
    if target.exists():
        try:
            pcm = np.load(target, allow_pickle=False)
            if pcm.dtype == np.float32 and pcm.shape == (render_length(song, settings), 2):
                if progress is not None:
                    progress(1.0)
                return Rendered(pcm, settings.rate, song, True)
        except (OSError, ValueError, EOFError):
            pass  # a damaged cache entry is rendered again below
    pcm = render_song(song, settings, progress)
    cache_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=cache_dir, suffix=".tmp")
    with os.fdopen(fd, "wb") as fh:
        np.save(fh, pcm, allow_pickle=False)
    os.replace(tmp, target)
    for old in cache_dir.glob(f"{path.stem}-*.npy"):
        key = old.name[len(path.stem) + 1 : -len(".npy")]
        if old != target and len(key) == _KEY_LEN and all(c in "0123456789abcdef" for c in key):
            old.unlink(missing_ok=True)
    return Rendered(pcm, settings.rate, song, False)


# The child renders into the cache and prints its progress, one `progress FRACTION` a line.
_CHILD = (
    "import sys; from sandbox.audio.synth import render_cached; "
    "render_cached(*sys.argv[1:], progress=lambda f: print('progress', f, flush=True))"
)


def render_cached_in_child(
    path: str | Path, cache_dir: str | Path, progress: Progress | None = None
) -> Rendered:
    """`render_cached` with the synthesis in a child process, for callers with a frame loop;
    `progress(fraction)` is called on this thread as the child reports.

    A thread is not enough: moderngl holds the GIL through its GL calls (a glFinish on a
    software renderer lasts most of a frame), so a synthesis thread starves and the music comes
    late. The child fills the cache and this process loads it; whatever made the child fail,
    this call then reports it (a bad file) or does the work itself.
    """
    with subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(path), str(cache_dir)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    ) as child:
        assert child.stdout is not None
        for line in child.stdout:
            word, _, value = line.partition(" ")
            if word == "progress" and progress is not None:
                with contextlib.suppress(ValueError):
                    progress(float(value))
    return render_cached(path, cache_dir)
