"""A deterministic numpy synthesiser: Song → float32 stereo PCM, and a content-hash render cache.

The song is rendered in blocks at fixed places (SongRenderer): each note's samples (voices.py)
added into the block's mix, a convolution reverb built from seeded noise by overlap-add across
blocks, a soft limiter keeping the result inside [-1, 1]. The same Song, rate and seed always give
the same samples, whether the blocks are rendered from the start or from anywhere.
"""

from __future__ import annotations

import hashlib
import os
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
Progress = Callable[[float], None]  # told the fraction of a render done, 0..1


@dataclass(frozen=True)
class SynthSettings:
    """What a render depends on besides the Song; part of the cache key."""

    rate: int = DEFAULT_RATE
    seed: int = DEFAULT_SEED
    reverb: float = 0.22  # wet level of the reverb send
    reverb_s: float = 2.4  # RT60-like length of the reverb tail
    tail_s: float = TAIL_S
    reverb_fft: int = 0  # the reverb's FFT length (a power of two, 2 responses or more); 0: auto


def render_length(song: Song, settings: SynthSettings = SynthSettings()) -> int:
    """Number of frames render_song returns for `song`: its duration plus the tail."""
    return int(np.ceil((song.duration + settings.tail_s) * settings.rate))


def render_song(
    song: Song, settings: SynthSettings = SynthSettings(), progress: Progress | None = None
) -> np.ndarray:
    """Render `song` to a (frames, 2) float32 array in [-1, 1]: all its blocks in order (see
    SongRenderer); `progress(fraction)` is told how far it is after each block."""
    renderer = SongRenderer(song, settings)
    pcm = np.empty((renderer.frames, 2), dtype=np.float32)
    for k in range(renderer.count):
        if progress is not None:
            progress(k / renderer.count)
        start = k * renderer.block
        pcm[start : start + renderer.block] = renderer.render_block(k)
    if progress is not None:
        progress(1.0)
    return pcm


def reverb_fft_size(settings: SynthSettings) -> int:
    """The reverb's FFT length: `settings.reverb_fft`, else the smallest power of two at least
    twice the response (so a block's ringing reaches into the next block only)."""
    if settings.reverb_fft:
        return settings.reverb_fft
    return 1 << int(np.ceil(np.log2(max(2 * reverb_length(settings), 2))))


def reverb_length(settings: SynthSettings) -> int:
    """Frames of the reverb's impulse responses."""
    return int(settings.reverb_s * settings.rate)


def block_frames(settings: SynthSettings) -> int:
    """Frames of one block of SongRenderer: what one FFT adds to the song beyond its response."""
    return reverb_fft_size(settings) - max(reverb_length(settings), 1) + 1


class SongRenderer:
    """A song rendered in blocks at fixed places: block k is frames [k·block, (k+1)·block).

    A block is the dry mix of the notes that reach it (each sample sums its notes in the song's
    order, as a whole render would), plus the reverb by overlap-add: the block's send convolved
    by one FFT of `reverb_fft_size` frames, with the ringing the previous block carried in, then
    the soft limiter. Every step is the same computation on the same numbers whichever block is
    asked for first, so any block, alone or in sequence, has the very samples of the whole render
    (`render_song` is all blocks in order). Asked for out of order, a block first works out what
    the previous one rings into it (its dry mix and FFT): the response is shorter than a block.
    """

    def __init__(self, song: Song, settings: SynthSettings = SynthSettings()):
        self.song, self.settings = song, settings
        self.frames = render_length(song, settings)
        self.length = reverb_length(settings)
        self.fft = reverb_fft_size(settings)
        self.block = block_frames(settings)
        if self.block < self.length:
            raise ValueError(f"reverb_fft {self.fft} is shorter than two responses")
        self.count = -(-self.frames // self.block)
        rate, notes = settings.rate, song.notes
        self._starts = (notes["start_s"] * rate + 0.5).astype(np.int64)
        drum_frames = int(np.ceil(voices.LONGEST_DRUM_S * rate)) + 1
        lengths = [
            drum_frames
            if note["channel"] == DRUM_CHANNEL
            else voices.tone_frames(*tone_key(note)[1:], rate)
            for note in notes
        ]
        self._ends = self._starts + np.array(lengths, dtype=np.int64)
        last_blocks = np.minimum((self._ends - 1) // self.block, self.count - 1)
        self.tones = _ToneCache(song, last_blocks)
        self._hits: dict[int, tuple[np.ndarray, float]] = {}  # drum hits still to be heard
        self._response: np.ndarray | None = None  # the responses' spectra, made at first use
        # (block k, what block k - 1 rings into it): kept for the next block in order
        self._carry: tuple[int, np.ndarray | None] | None = None

    def render_block(self, k: int) -> np.ndarray:
        """Block `k` as (frames, 2) float32 (the last block is shorter)."""
        mix = self.dry(k)
        if self.settings.reverb > 0 and self.length > 0:
            carried = self._carry[1] if self._carry and self._carry[0] == k else self._ring(k - 1)
            own = self._wet(mix)
            self._carry = (k + 1, None if own is None else own[self.block :])
            wet = np.zeros_like(mix)
            if carried is not None:
                wet[: len(carried)] += carried[: len(mix)]
            if own is not None:
                wet += own[: len(mix)]
            mix += self.settings.reverb * wet
        self.tones.release(k)
        for index in [i for i in self._hits if self._ends[i] <= (k + 1) * self.block]:
            del self._hits[index]
        return soft_limit(mix * MASTER_GAIN).astype(np.float32)

    def render(self, start: int, stop: int) -> np.ndarray:
        """Frames [start, stop) as (frames, 2) float32, from the blocks that hold them."""
        start, stop = max(start, 0), min(stop, self.frames)
        if start >= stop:
            return np.zeros((0, 2), dtype=np.float32)
        first, last = start // self.block, (stop - 1) // self.block
        parts = [self.render_block(k) for k in range(first, last + 1)]
        offset = first * self.block
        return np.concatenate(parts)[start - offset : stop - offset]

    def dry(self, k: int) -> np.ndarray:
        """The notes' mix over block `k`, float64 (frames, 2)."""
        rate, seed = self.settings.rate, self.settings.seed
        low = k * self.block
        high = min(low + self.block, self.frames)
        mix = np.zeros((max(high - low, 0), 2))
        for index in np.flatnonzero((self._starts < high) & (self._ends > low)):
            note, start = self.song.notes[index], int(self._starts[index])
            level = (note["velocity"] / 127.0) ** 1.5 * (note["volume"] / 127.0)
            if note["channel"] == DRUM_CHANNEL:
                if index not in self._hits:
                    noise = voices.LcgNoise(noise_seed(seed, int(index)))
                    self._hits[index] = voices.drum(int(note["pitch"]), noise, rate)
                hit, pan = self._hits[index]
                pan = 0.5 * pan + 0.5 * (note["pan"] / 127.0)
                gains = (np.cos(pan * np.pi / 2), np.sin(pan * np.pi / 2), 1.0)
                left = right = hit
            else:
                left, right = self.tones.take(index, rate)
                pan = note["pan"] / 127.0
                # Equal-power pan scaled so the centre keeps unity gain on each side.
                gains = (np.cos(pan * np.pi / 2), np.sin(pan * np.pi / 2), np.sqrt(2))
            a, b = max(start, low), min(start + len(left), high)
            if b <= a:
                continue
            part = slice(a - start, b - start)
            mix[a - low : b - low, 0] += level * (left[part] * gains[0] * gains[2])
            mix[a - low : b - low, 1] += level * (right[part] * gains[1] * gains[2])
        return mix

    def _ring(self, k: int) -> np.ndarray | None:
        """What block `k`'s reverb rings into block k + 1 (None: nothing)."""
        if k < 0:
            return None
        own = self._wet(self.dry(k))
        return None if own is None else own[self.block :]

    def _wet(self, mix: np.ndarray) -> np.ndarray | None:
        """The reverb of one block's mix over `fft` frames (None where the block is silent)."""
        send = mix.mean(axis=1)
        sounding = np.flatnonzero(send)
        if not len(sounding):
            return None
        if self._response is None:
            self._response = np.fft.rfft(impulse_responses(self.settings), self.fft, axis=1)
        wet = np.fft.irfft(np.fft.rfft(send, self.fft)[None, :] * self._response, self.fft, axis=1)
        # The convolution is zero before the block's first sound: keep it exact (the FFT leaves
        # ~1e-17 of round-off there, which would break the silence before the music).
        wet[:, : sounding[0]] = 0.0
        return wet.T


ToneKey = tuple[int, float, voices.Voice]  # (pitch, gate in seconds, voice): a tone's inputs


def tone_key(note: np.void) -> ToneKey:
    """What `voices.tone` makes of a (non-drum) note: equal keys give identical samples."""
    gate = max(float(note["end_s"] - note["start_s"]), 0.02)
    return int(note["pitch"]), gate, voices.voice_for_program(int(note["program"]))


class _ToneCache:
    """Each distinct tone of a song synthesised once (a song repeats its notes: the bundled
    theme has 189 distinct tones in 477) and kept until the last block that hears it, so a
    render holds only the tones still to come. The samples are the very same arrays, so the mix
    is byte-identical to synthesising every note."""

    def __init__(self, song: Song, last_blocks: np.ndarray):
        self._keys: dict[int, ToneKey] = {}
        self._last: dict[ToneKey, int] = {}
        for index, note in enumerate(song.notes):
            if note["channel"] != DRUM_CHANNEL:
                key = self._keys[index] = tone_key(note)
                self._last[key] = max(self._last.get(key, 0), int(last_blocks[index]))
        self._tones: dict[ToneKey, tuple[np.ndarray, np.ndarray]] = {}

    def take(self, index: int, rate: int) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) of note `index`'s tone (read-only: the next notes share it)."""
        key = self._keys[index]
        tone = self._tones.get(key)
        if tone is None:
            tone = self._tones[key] = voices.tone(*key, rate)
        return tone

    def release(self, block: int) -> None:
        """Drop the tones no block after `block` hears (a later seek back makes them again)."""
        for key in [key for key in self._tones if self._last[key] <= block]:
            del self._tones[key]


def noise_seed(seed: int, stream: int) -> int:
    """The LCG seed of one noise stream: a drum hit's is its note index, the reverb's
    REVERB_STREAM (the same (seed, stream) pairs as the numpy generators this replaced)."""
    return (seed << 16) + stream


def impulse_responses(settings: SynthSettings) -> np.ndarray:
    """The reverb's two decorrelated, decaying noise responses, (2, reverb_length)."""
    rate = settings.rate
    noise = voices.LcgNoise(noise_seed(settings.seed, REVERB_STREAM))
    length = reverb_length(settings)
    t = np.arange(length) / rate
    decay = np.exp(-t * (6.91 / settings.reverb_s))  # -60 dB at reverb_s
    predelay = int(0.025 * rate)
    ir = noise.standard_normal(2 * length).reshape(2, length) * decay
    # Darken the tail: a moving average removes the fizz of white noise.
    kernel = np.ones(6) / 6
    ir = np.stack([np.convolve(ch, kernel, mode="same") for ch in ir])
    ir[:, :predelay] = 0.0
    ir /= np.sqrt((ir**2).sum(axis=1, keepdims=True))
    return ir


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


def read_song(path: str | Path) -> tuple[bytes, Song]:
    """The .mid file's bytes and its Song; MidiError (naming the file) when it cannot be."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MidiError(f"cannot read MIDI file: {exc.strerror or exc}", path) from exc
    return data, parse_midi(data, path)


def cache_path(path: Path, data: bytes, cache_dir: Path, settings: SynthSettings) -> Path:
    """Where the render of `data` (the content of `path`) is kept in `cache_dir`."""
    return cache_dir / f"{path.stem}-{cache_key(data, settings)}.npy"


def load_cached(target: Path, song: Song, settings: SynthSettings) -> np.ndarray | None:
    """The render kept at `target`, or None where there is none (or a damaged one)."""
    if not target.exists():
        return None
    try:
        pcm = np.load(target, allow_pickle=False)
    except (OSError, ValueError, EOFError):
        return None  # a damaged cache entry is rendered again
    if pcm.dtype == np.float32 and pcm.shape == (render_length(song, settings), 2):
        return pcm
    return None


def store_cached(target: Path, pcm: np.ndarray) -> None:
    """Keep `pcm` at `target` (atomically) and remove older renders of the same file name, so
    the cache holds one render per song."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, suffix=".tmp")
    with os.fdopen(fd, "wb") as fh:
        np.save(fh, pcm, allow_pickle=False)
    os.replace(tmp, target)
    stem = target.name[: -len(".npy") - _KEY_LEN - 1]
    for old in target.parent.glob(f"{stem}-*.npy"):
        key = old.name[len(stem) + 1 : -len(".npy")]
        if old != target and len(key) == _KEY_LEN and all(c in "0123456789abcdef" for c in key):
            old.unlink(missing_ok=True)


def render_cached(
    path: str | Path,
    cache_dir: str | Path,
    settings: SynthSettings = SynthSettings(),
    progress: Progress | None = None,
) -> Rendered:
    """Render `path`, or load the render of identical content from `cache_dir`; `progress` as
    for `render_song` (told 1.0 at once for a render from the cache)."""
    path = Path(path)
    data, song = read_song(path)
    target = cache_path(path, data, Path(cache_dir), settings)
    pcm = load_cached(target, song, settings)
    if pcm is not None:
        if progress is not None:
            progress(1.0)
        return Rendered(pcm, settings.rate, song, True)
    pcm = render_song(song, settings, progress)
    store_cached(target, pcm)
    return Rendered(pcm, settings.rate, song, False)
