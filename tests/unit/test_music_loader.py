"""The window's music loader: what it knows before the synthesis is done."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from sandbox.audio.loader import FAILED, READY, SYNTHESISING, MusicLoader
from tests.unit.test_synth import write_song


def wait(loader: MusicLoader, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while loader.state == SYNTHESISING and time.monotonic() < deadline:
        time.sleep(0.05)


def test_it_knows_until_when_the_song_is_silent_before_the_render(tmp_path: Path):
    midi = write_song(tmp_path / "late.mid", [(3, 1, 0, 0, 60), (4, 1, 0, 0, 64)])  # 120 bpm
    loader = MusicLoader(midi, tmp_path / "cache")
    loader.start()
    assert loader.silent_until_s == 1.5  # at once, while the child synthesises
    wait(loader)
    assert loader.state == READY
    rendered = loader.take()
    assert rendered is not None
    first = round(loader.silent_until_s * rendered.rate)
    assert not rendered.pcm[:first].any() and rendered.pcm[first : first + 2000].any()
    assert np.abs(rendered.pcm).max() > 0.01


def test_a_broken_file_gives_no_silent_opening(tmp_path: Path):
    midi = tmp_path / "bad.mid"
    midi.write_text("not midi")
    loader = MusicLoader(midi, tmp_path / "cache")
    loader.start()
    assert loader.silent_until_s == 0.0  # a player waiting for it holds at once
    wait(loader)
    assert loader.state == FAILED and "bad.mid" in loader.message
