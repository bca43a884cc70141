"""A song rendered in blocks from anywhere has the whole render's very bytes (SongRenderer).

The whole render is all blocks in order; these render from other places (a block's edge, inside
a block, the last block), in spans of several sizes and with several FFT (block) sizes, and
compare float32 bytes with the whole render: the bundled theme and a small song of every voice
family, the drum kit, tempo changes and a note never released.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sandbox.audio.midi import Song, load_midi
from sandbox.audio.synth import SongRenderer, SynthSettings, render_song
from sandbox.core.project import MUSIC_FILE, bundled_project_dir
from tests.player.test_player_audio import small_song

RATE = 22050


@pytest.fixture(scope="module")
def every_voice(tmp_path_factory: pytest.TempPathFactory) -> Song:
    return load_midi(small_song(tmp_path_factory.mktemp("song") / "small.mid"))


def starts(renderer: SongRenderer) -> list[int]:
    """Places to start from: the first frame, block edges, inside blocks, the last frames."""
    block, frames = renderer.block, renderer.frames
    places = {0, block, block + 1, 2 * block - 1, block // 3, frames - 1, frames - block // 2}
    return sorted(p for p in places if 0 <= p < frames)


@pytest.mark.parametrize(("reverb_s", "fft"), [(2.4, 0), (0.5, 0), (0.5, 1 << 16), (1.0, 0)])
def test_every_voice_from_anywhere_equals_the_whole_render(
    every_voice: Song, reverb_s: float, fft: int
) -> None:
    """fft 0: the smallest of two responses (at this rate 2^17 for 2.4 s, 2^15 for 0.5 s)."""
    settings = SynthSettings(rate=RATE, reverb_s=reverb_s, reverb_fft=fft)
    whole = render_song(every_voice, settings)
    assert np.abs(whole).max() > 0.05
    for start in starts(SongRenderer(every_voice, settings)):
        # A fresh renderer (a seek): this place to the end in one span, in order.
        renderer = SongRenderer(every_voice, settings)
        assert renderer.count > 1
        rest = renderer.render(start, renderer.frames)
        assert rest.dtype == np.float32
        assert rest.tobytes() == whole[start:].tobytes(), (fft, start)


@pytest.mark.parametrize("span", [5000, 30000, 100_000])
def test_spans_of_any_size_in_order_and_out_of_order(every_voice: Song, span: int) -> None:
    settings = SynthSettings(rate=RATE, reverb_s=0.5)
    whole = render_song(every_voice, settings)
    renderer = SongRenderer(every_voice, settings)
    pieces = list(itertools.pairwise([*range(0, renderer.frames, span), renderer.frames]))
    in_order = np.concatenate([renderer.render(a, b) for a, b in pieces])
    assert in_order.tobytes() == whole.tobytes()
    jumping = SongRenderer(every_voice, settings)  # the pieces backwards, then every other one
    for a, b in [*reversed(pieces), *pieces[::2]]:
        assert jumping.render(a, b).tobytes() == whole[a:b].tobytes(), (a, b)


def test_the_bundled_theme_from_the_playhead_equals_the_whole_render() -> None:
    song = load_midi(bundled_project_dir() / "music" / MUSIC_FILE)
    whole = render_song(song)
    renderer = SongRenderer(song)
    assert renderer.count > 4  # blocks of a few seconds in a ~76 s song
    first = int(np.flatnonzero(whole.any(axis=1))[0])
    assert not whole[:first].any()  # the opening is exact silence
    for start in (first, 3 * renderer.block + 12345, renderer.frames - 1000):
        seeked = SongRenderer(song)  # the previous block's ringing is worked out first
        stop = min(start + 2 * renderer.block, renderer.frames)
        assert seeked.render(start, stop).tobytes() == whole[start:stop].tobytes(), start


def test_a_render_from_a_block_reuses_nothing_stale(every_voice: Song) -> None:
    """Block k after block k + 3 (a seek back) is block k, not something carried."""
    settings = SynthSettings(rate=RATE, reverb_s=0.5)
    renderer = SongRenderer(every_voice, settings)
    blocks = [renderer.render_block(k) for k in range(renderer.count)]
    assert np.concatenate(blocks).tobytes() == render_song(every_voice, settings).tobytes()
    order = [3, 0, 2, 1, 1, renderer.count - 1, 2]
    for k in order:
        assert renderer.render_block(k).tobytes() == blocks[k].tobytes(), k


def test_an_fft_shorter_than_two_responses_is_refused(every_voice: Song) -> None:
    assert SongRenderer(every_voice, SynthSettings(rate=RATE)).fft == 1 << 17
    with pytest.raises(ValueError, match="shorter than two responses"):
        SongRenderer(every_voice, SynthSettings(rate=RATE, reverb_fft=1 << 16))
