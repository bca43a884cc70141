"""`sandbox play` in a real window under Xvfb: the intro plays, the picture moves, it exits at
the end with status 0; a machine without a sound card plays silently and says so once."""

from __future__ import annotations

import mido
import numpy as np
import pytest

from tests.player.test_player_audio import bar_beat_as_seconds

pytestmark = pytest.mark.e2e


def test_play_runs_to_the_end_and_exits(launch, small_intro, tmp_path):
    root = small_intro
    app = launch(root, "--size", "480x270", command="play", env={"SANDBOX_TIME": "71.0"})
    first = app.wait_for(lambda s: s.get("frames", 0) >= 2, 60, "the first frames")
    assert first["playing"] is True and first["panel"] is False
    before = app.screenshot(tmp_path / "before.png")
    assert before.std() > 3, "the window must show the intro, not a flat colour"
    app.wait_for(lambda s: s["time"] >= first["time"] + 1.0, 30, "a second of playback")
    after = app.screenshot(tmp_path / "after.png")
    assert np.abs(after.astype(int) - before.astype(int)).mean() > 0.5, "the picture must move"
    assert app.process.wait(timeout=60) == 0
    last = app.status()
    assert last["closing"] is True and last["time"] >= 74.9


def test_play_without_a_sound_card_is_silent_and_says_so(launch, small_intro, tmp_path):
    root = small_intro
    # A one-note song synthesises in a blink, so the notice comes long before the intro ends
    # (the full theme takes seconds on a busy machine, and nothing is cached in a fresh copy).
    song = mido.MidiFile(ticks_per_beat=480)
    song.tracks.append(
        mido.MidiTrack(
            [
                mido.Message("note_on", note=57, velocity=90, time=0),
                mido.Message("note_off", note=57, velocity=0, time=480),
            ]
        )
    )
    bar_beat_as_seconds(root)  # the finale's bar:beat times would follow the one-note song
    song.save(root / "music" / "theme.mid")
    app = launch(
        root, "--size", "320x180", command="play",
        env={"SANDBOX_TIME": "50.0", "SANDBOX_AUDIO": "1"},
    )  # fmt: skip
    status = app.wait_for(lambda s: "audio" in (s.get("notice") or ""), 90, "the audio notice")
    assert "no sound device" in status["notice"] or "playing silently" in status["notice"]
    assert app.process.poll() is None, "no sound card must not stop the intro"
    # Opening the audio output must not take the picture away (pyglet.media brings GL along).
    before = app.screenshot(tmp_path / "with-audio-1.png")
    app.wait_for(lambda s: s["time"] >= status["time"] + 1.0, 30, "a second of playback")
    after = app.screenshot(tmp_path / "with-audio-2.png")
    assert before.std() > 3 and np.abs(after.astype(int) - before.astype(int)).mean() > 0.5
