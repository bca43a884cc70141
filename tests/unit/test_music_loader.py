"""The window's music loader: the song synthesised block by block into the file the sound
output plays, from the playhead, to the very bytes of the whole render (and of the cache)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from sandbox.audio.loader import FAILED, READY, SYNTHESISING, MusicLoader
from sandbox.audio.midi import load_midi
from sandbox.audio.playback import to_int16
from sandbox.audio.synth import render_cached, render_song
from sandbox.core.project import MUSIC_FILE, bundled_project_dir
from tests.unit.test_synth import write_song

THEME = bundled_project_dir() / "music" / MUSIC_FILE


def wait(loader: MusicLoader, until=lambda: False, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while loader.state == SYNTHESISING and not until() and time.monotonic() < deadline:
        time.sleep(0.005)


def file_pcm(loader: MusicLoader) -> np.ndarray:
    assert loader.pcm is not None
    return np.fromfile(loader.pcm.path, dtype="<i2").reshape(-1, 2)


def test_the_file_fills_with_the_whole_render_and_the_cache_keeps_it(tmp_path: Path):
    midi = write_song(tmp_path / "late.mid", [(3, 1, 0, 0, 60), (4, 1, 0, 0, 64)])  # 120 bpm
    loader = MusicLoader(midi, tmp_path / "cache")
    loader.start()
    assert loader.silent_until_s == 1.5  # at once, while the child synthesises
    assert loader.ready_until(0.0) == 1.5 or loader.state == READY  # the silence is there
    wait(loader, lambda: loader._opened)
    pcm = loader.take()  # as soon as the child holds it open: the player maps it at once
    assert pcm is not None and loader.take() is None  # once
    wait(loader)
    assert loader.state == READY and loader.take_finished() and not loader.take_finished()
    assert loader.ready_until(0.0) == float("inf")
    whole = render_song(load_midi(midi))
    assert pcm.frames == len(whole)
    assert file_pcm(loader).tobytes() == to_int16(whole).tobytes()
    cached = render_cached(midi, tmp_path / "cache")
    assert cached.from_cache and cached.pcm.tobytes() == whole.tobytes()
    first = round(loader.silent_until_s * 44100)
    assert not whole[:first].any() and whole[first : first + 2000].any()
    again = MusicLoader(midi, tmp_path / "cache")  # from the cache: the same file at once
    again.start()
    wait(again)
    assert again.state == READY and file_pcm(again).tobytes() == file_pcm(loader).tobytes()
    for each in (loader, again):
        path = each.pcm.path
        each.close()
        assert not path.exists()


def test_it_starts_at_the_playhead_and_a_seek_goes_first(tmp_path: Path):
    loader = MusicLoader(THEME, tmp_path / "cache")
    loader.start(from_s=30.0)
    block = loader.block_s
    wait(loader, lambda: len(loader.arrived) > 0)
    assert loader.arrived[0] == int(30.0 // block)  # the playhead's block first
    assert loader.ready_until(30.0) >= (int(30.0 // block) + 1) * block
    assert loader.ready_until(10.0) == 10.0  # not there yet: a player would hold here
    loader.want(10.0)  # the person moved the playhead back
    asked_after = len(loader.arrived)
    wait(loader)
    assert loader.state == READY
    # Only the block under way when it was asked may come between.
    assert loader.arrived.index(int(10.0 // block)) <= asked_after + 1, loader.arrived
    assert sorted(loader.arrived) == list(range(len(loader.arrived)))  # each block once
    assert file_pcm(loader).tobytes() == to_int16(render_song(load_midi(THEME))).tobytes()
    loader.close()


def test_the_file_may_lose_its_name_while_the_child_writes_on(tmp_path: Path):
    """Where no output process maps it (and removes its name), the loader does: a killed app
    leaves no file behind, and the synthesis goes on to the end and fills the cache."""
    midi = write_song(tmp_path / "song.mid", [(1, 1, 0, 0, 60), (2, 1, 9, 0, 36)])
    loader = MusicLoader(midi, tmp_path / "cache")
    loader.start()
    wait(loader, lambda: loader.take() is not None)
    path = loader.pcm.path
    loader.forget_name()
    assert not path.exists()
    wait(loader)
    assert loader.state == READY
    cached = render_cached(midi, tmp_path / "cache")
    assert cached.from_cache and cached.pcm.tobytes() == render_song(load_midi(midi)).tobytes()
    loader.close()


def test_a_broken_file_fails_naming_it(tmp_path: Path):
    midi = tmp_path / "bad.mid"
    midi.write_text("not midi")
    loader = MusicLoader(midi, tmp_path / "cache")
    loader.start()
    assert loader.silent_until_s == 0.0  # a player waiting for it holds at once
    wait(loader)
    assert loader.state == FAILED and "bad.mid" in loader.message
    loader.close()
