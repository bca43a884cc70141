"""The packed intro.exe under Wine in a real window on Xvfb: `--window 480x270` and the
default fullscreen at the screen's size draw the intro, Esc quits, and with no sound server it
says so once and plays silently to its end; played to its end with a private PulseAudio
(Wine's waveOut reaches it through winepulse) it is heard as its own soundtrack.

The release is a short, low-resolution copy of the bundled intro (tests/e2e's short_project).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from sandbox.audio.wav import read_wav
from sandbox.release.devbuild import build_unpacked
from tests.e2e.test_player_window import (
    Intro,
    assert_draws_the_intro,
    best_lag,
    release,
    short_project,
)
from tests.player.conftest import run_player

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

WINE_VARIABLES = ("WINEPREFIX", "WINEDEBUG", "WINEDLLOVERRIDES", "HOME")


@pytest.fixture(scope="module")
def short_exe(tmp_path_factory) -> tuple[Path, float, Path]:
    """DIR/intro.exe of the short intro, its length and its project."""
    folder = tmp_path_factory.mktemp("short-windows")
    project, length = short_project(folder)
    release(project, folder / "dist", "--target", "windows")
    return folder / "dist" / "intro.exe", length, project


@pytest.fixture
def start(wine, xvfb, short_exe, tmp_path) -> Iterator:
    """Start the short intro.exe under Wine (through a two-line launcher, as Intro runs one
    program) with extra environment variables; stopped after the test."""
    launcher = tmp_path / "intro-under-wine"
    launcher.write_text(f'#!/bin/sh\nexec wine "{short_exe[0]}" "$@"\n')
    launcher.chmod(0o755)
    started: list[Intro] = []

    def run(*args: str, env: dict[str, str] | None = None) -> Intro:
        wine_env = {k: wine.env[k] for k in WINE_VARIABLES if k in wine.env}
        log = tmp_path / f"intro-{len(started)}.log"
        intro = Intro(launcher, xvfb, log, *args, env={**wine_env, **(env or {})})
        started.append(intro)
        return intro

    yield run
    for intro in started:
        intro.stop()


# No sound server: Wine's PulseAudio driver finds none, nor has ALSA a card here.
SILENT = {"PULSE_SERVER": "unix:/nonexistent/pulse/native"}


def test_window_draws_and_esc_quits(start, tmp_path):
    intro = start("--window", "480x270", env=SILENT)
    assert intro.geometry() == (480, 270)
    assert_draws_the_intro(intro.picture(tmp_path / "window.png", 480, 270), 480, 270)
    intro.key("Escape")
    assert intro.wait(30) == 0, intro.output()


def test_fullscreen_and_silent_without_a_sound_device_to_the_end(start, short_exe, tmp_path):
    """By default fullscreen at the screen's size; with no sound server it says so once and
    plays silently on the monotonic clock until the intro ends by itself."""
    intro = start(env=SILENT)
    width, height = intro.geometry("root")
    assert intro.geometry() == (width, height)
    assert_draws_the_intro(intro.picture(tmp_path / "fullscreen.png", width, height), width, height)
    assert intro.wait(short_exe[1] + 60) == 0, intro.output()
    assert intro.output().count("no sound") == 1, intro.output()
    assert "playing silently" in intro.output()


STRETCH = 0.25  # seconds of the recording matched at a time
MAX_GAP = 2.0  # seconds of silence one underrun may insert
MIN_CLEAN_SHARE = 0.6


def heard_in_order(heard: np.ndarray, reference: np.ndarray, rate: int) -> tuple[int, int, float]:
    """Match each voiced stretch of the mono recording `heard` with the mono `reference`
    (played from its start): the first stretch near the reference's first sound (the music
    repeats itself, so not anywhere), each next one at the same offset or later (an underrun
    of Wine's audio thread inserts silence and delays what follows; a sample lost or played
    twice would move it earlier). Returns (stretches, clean stretches, seconds of gaps); fails on a
    stretch heard earlier than the one before it allows."""
    size = int(STRETCH * rate)

    def voiced_stretches(signal: np.ndarray) -> list[int]:
        starts = range(0, len(signal) - size, size)
        return [at for at in starts if np.sqrt((signal[at : at + size] ** 2).mean()) > 0.01]

    voiced = voiced_stretches(heard)
    assert len(voiced) >= 8, f"only {len(voiced)} voiced quarter seconds heard"
    sound_starts = voiced_stretches(reference)[0]
    offset, first, clean = None, None, 0
    for at in voiced:
        part = heard[at : at + size]
        if offset is None:
            low, high = 0, sound_starts + int(MAX_GAP * rate) + 2 * size
        else:
            low, high = max(0, at - offset - int(MAX_GAP * rate)), at - offset + size + 2
        window = reference[low:high]
        if len(window) < size:
            continue
        lag = low + best_lag(window, part)
        correlation = float(np.corrcoef(part, reference[lag : lag + size])[0, 1])
        if correlation < 0.99:
            continue  # a stretch across a gap
        if offset is not None:
            assert at - lag >= offset - 2, f"at {at / rate:.2f} s the sound jumped ahead"
        offset = at - lag
        first = offset if first is None else first
        clean += 1
    assert offset is not None, "nothing heard matches the soundtrack"
    return len(voiced), clean, (offset - first) / rate


def test_plays_its_music_through_pulseaudio(start, wine, short_exe, sound_server, tmp_path):
    """What the sound server heard is the intro's soundtrack (the checked Linux build's
    `--wav` of the same project, which the Windows faces build matches sample for sample:
    test_windows_faces.py; intro.exe has no faces): each quarter second of it, in order,
    nothing skipped or repeated. On a busy 2-core machine Wine's audio thread (inside
    the intro's process, beside llvmpipe's) can starve for a moment: such an underrun is
    silence inserted, reported and allowed; PulseAudio is asked to hold 100 ms of the stream
    (PULSE_LATENCY_MSEC), as the Linux intro asks ALSA for."""
    _, length, project = short_exe
    wav = tmp_path / "theme.wav"
    checked = build_unpacked(tmp_path / "checked" / "intro", str(project), checked=True)
    run_player(checked, "--wav", str(wav))
    reference, rate = read_wav(wav)[:2]
    recorder = sound_server.record()
    env = {**sound_server.env, "HOME": os.environ["HOME"], "PULSE_LATENCY_MSEC": "100"}
    intro = start("--window", "320x180", env=env)
    assert intro.wait(length + 60) == 0, intro.output()
    heard = recorder.stop()
    assert "no sound" not in intro.output(), intro.output()
    assert heard.rate == rate
    voiced, clean, gaps = heard_in_order(heard.samples.mean(axis=1), reference.mean(axis=1), rate)
    print(f"\n{voiced} voiced quarter seconds, {clean} clean, {gaps:.3f} s of underruns")
    assert clean >= MIN_CLEAN_SHARE * voiced, f"only {clean} of {voiced} stretches clean"
