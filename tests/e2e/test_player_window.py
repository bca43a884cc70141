"""The released intro in a real window under Xvfb: a loading bar fills while the music is
synthesised and the textures bake, then `--window 480x270` and the default fullscreen at the
screen's size draw the intro, Esc quits, and it exits by itself at the end.

The release is built from a copy of the bundled intro whose scene and event times are scaled
down (the whole intro in a few seconds) and whose textures bake at 64 texels.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
import tomllib
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sandbox.audio.wav import read_wav
from sandbox.core.project import new_project
from sandbox.files.presets import flatten, preset_text
from tests.player.capture import capture, capture_library

LOW_RESOLUTION = 64  # texels: bakes in milliseconds on llvmpipe
TIME_SCALE = 0.15  # the bundled intro's 75 s in about 11 s
TIME_KEY = re.compile(r"^(start|end) = ([0-9.]+)$", re.MULTILINE)
TITLE = "intro"


def _scale_times(text: str, scale: float) -> str:
    """The scene with its span and event times scaled; events timed in bars and beats
    (`"24:1"`) are dropped, as they would not scale with it."""
    head, *events = text.split("\n[[events]]")
    kept = [e for e in events if not re.search(r'^(start|end) = "', e, re.MULTILINE)]
    text = "\n[[events]]".join([head, *kept])
    return TIME_KEY.sub(lambda m: f"{m[1]} = {float(m[2]) * scale:.4f}", text)


def short_project(folder: Path, time_scale: float = TIME_SCALE) -> tuple[Path, float]:
    """A low-resolution copy of the bundled intro in `folder`, its times scaled by
    `time_scale` (1: as it is), and its length."""
    project = new_project(folder / "intro")
    length = 0.0
    for scene in sorted(project.scenes.glob("*.toml")):
        if time_scale != 1.0:
            scene.write_text(_scale_times(scene.read_text(), time_scale))
        length = max(length, tomllib.loads(scene.read_text())["scene"]["end"])
    values = flatten(tomllib.loads(project.default_preset.read_text()))
    values.pop("schema", None)
    for bake in sorted((project.shaders / "textures").glob("*.glsl")):
        values[f"{bake.stem}.resolution"] = LOW_RESOLUTION
    project.default_preset.write_text(preset_text(values))
    return project.root, length


def release(project: Path, out: Path, *args: str) -> None:
    """`sandbox release PROJECT --out OUT ARGS...`, which must succeed."""
    command = [sys.executable, "-m", "sandbox", "release", str(project), "--out", str(out)]
    result = subprocess.run([*command, *args], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr


def low_resolution_release(folder: Path, time_scale: float) -> tuple[Path, float]:
    """DIR/intro of `short_project(folder, time_scale)`, and its length."""
    project, length = short_project(folder, time_scale)
    release(project, folder / "dist")
    return folder / "dist" / "intro", length


@pytest.fixture(scope="module")
def short_intro(tmp_path_factory) -> tuple[Path, float]:
    """The whole intro in about 11 s."""
    return low_resolution_release(tmp_path_factory.mktemp("short"), TIME_SCALE)


@pytest.fixture(scope="module")
def whole_intro(tmp_path_factory) -> tuple[Path, float]:
    """The intro at its own length (75 s): long enough to tell Esc from its end."""
    return low_resolution_release(tmp_path_factory.mktemp("whole"), 1.0)


class Intro:
    """The packed intro running in the Xvfb display."""

    def __init__(self, intro: Path, display: str, log: Path, *args: str, env=None):
        self.env = {"DISPLAY": display, "PATH": "/usr/bin:/bin", **(env or {})}
        self.log = log
        with log.open("wb") as out:
            self.process = subprocess.Popen(
                [str(intro), *args], env=self.env, stdout=out, stderr=subprocess.STDOUT
            )
        self.window = self._wait_for_window()
        self.shown_at = time.monotonic()

    def _wait_for_window(self, timeout: float = 120.0) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                pytest.fail(f"the intro exited ({self.process.returncode}):\n{self.output()}")
            found = subprocess.run(
                ["xdotool", "search", "--onlyvisible", "--name", f"^{TITLE}$"],
                env=self.env,
                capture_output=True,
                text=True,
            )
            if found.stdout.split():
                return found.stdout.split()[-1]
            time.sleep(0.1)
        pytest.fail(f"no intro window after {timeout} s:\n{self.output()}")

    def output(self) -> str:
        return self.log.read_text(errors="replace")

    def geometry(self, window: str | None = None) -> tuple[int, int]:
        """The size of the intro's window (or of the root window: `-root`)."""
        which = ["-root"] if window == "root" else ["-id", self.window]
        info = subprocess.run(
            ["xwininfo", *which], env=self.env, capture_output=True, text=True
        ).stdout
        width = int(re.search(r"Width: (\d+)", info)[1])
        height = int(re.search(r"Height: (\d+)", info)[1])
        return width, height

    def screenshot(self, path: Path) -> np.ndarray:
        subprocess.run(["import", "-window", "root", str(path)], env=self.env, check=True)
        return np.asarray(Image.open(path).convert("RGB"))

    def picture(self, path: Path, width: int, height: int, timeout: float = 60.0) -> np.ndarray:
        """The first screenshot with something drawn in the intro's area (the window shows
        only the thin loading bar while the textures bake and every scene is drawn once)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            image = self.screenshot(path)
            if (image[:height, :width].max(axis=2) > 24).mean() > 0.01:
                return image
            time.sleep(0.25)
        pytest.fail(f"the window stayed black for {timeout} s:\n{self.output()}")

    def key(self, key: str) -> None:
        subprocess.run(
            ["xdotool", "windowfocus", "--sync", self.window, "key", key],
            env=self.env,
            check=True,
            timeout=10,
        )

    def wait(self, timeout: float) -> int:
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f"the intro still runs after {timeout} s:\n{self.output()}")

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


@pytest.fixture
def start(xvfb: str, short_intro: tuple[Path, float], tmp_path: Path) -> Iterator:
    started: list[Intro] = []

    def run(*args: str, env: dict[str, str] | None = None, release=short_intro) -> Intro:
        log = tmp_path / f"intro-{len(started)}.log"
        intro = Intro(release[0], xvfb, log, *args, env=env)
        started.append(intro)
        return intro

    yield run
    for intro in started:
        intro.stop()


def assert_draws_the_intro(image: np.ndarray, width: int, height: int) -> None:
    """Not black, not one colour: stars, a planet, a sky."""
    view = image[:height, :width].astype(np.int32)
    assert view.std() > 8 and len(np.unique(view.reshape(-1, 3), axis=0)) > 200, "uniform"


def loading_bar(image: np.ndarray, width: int, height: int) -> float | None:
    """How full the loading bar in a screenshot of the window is (0 to 1), or None when the
    window shows something else: black but for the bar (a dim track and its orange fill), a
    third of the window wide, centred."""
    view = image[:height, :width].astype(np.int32)
    lit = view.max(axis=2) > 24
    rows = np.flatnonzero(lit.any(axis=1))
    if not len(rows) or rows[-1] - rows[0] > height // 20 + 4:
        return None  # nothing drawn, or more than a thin band
    if abs((rows[0] + rows[-1]) / 2 - height / 2) > 3:
        return None
    middle = view[(rows[0] + rows[-1]) // 2]
    left, right = (width - width // 3) // 2, (width - width // 3) // 2 + width // 3
    orange = (middle[:, 0] > 200) & (middle[:, 1] < 170) & (middle[:, 2] < 120)
    if orange[:left].any() or orange[right:].any():
        return None
    return float(orange[left:right].mean())


def test_a_loading_bar_fills_before_the_first_picture(start, tmp_path):
    """The window shows the bar from its first frame (the synthesiser runs on its thread while
    the textures bake), the bar only ever grows, and the intro follows it."""
    intro = start("--window", "480x270")
    fills: list[float] = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        image = intro.screenshot(tmp_path / "loading.png")
        fill = loading_bar(image, 480, 270)
        if fill is None and (image[:270, :480].max(axis=2) > 24).mean() > 0.01:
            break  # the intro's first picture
        if fill is not None:
            fills.append(fill)
    else:
        pytest.fail(f"no picture after the loading bar:\n{intro.output()}")
    assert fills, "the picture came without a loading bar before it"
    assert any(0.0 < f < 1.0 for f in fills), f"never seen part-filled: {fills}"
    assert fills == sorted(fills), f"the bar went back: {fills}"
    assert_draws_the_intro(image, 480, 270)
    intro.key("Escape")
    assert intro.wait(20) == 0


def test_esc_while_loading_quits_without_playing(start, tmp_path):
    intro = start("--window", "480x270")
    deadline = time.monotonic() + 60
    while loading_bar(intro.screenshot(tmp_path / "loading.png"), 480, 270) is None:
        assert time.monotonic() < deadline, f"no loading bar:\n{intro.output()}"
    intro.key("Escape")
    assert intro.wait(60) == 0
    assert "no sound" not in intro.output(), "it quit before starting the music"


def test_window_draws_and_esc_quits(start, whole_intro, tmp_path):
    intro = start("--window", "480x270", release=whole_intro)
    assert intro.geometry() == (480, 270)
    image = intro.picture(tmp_path / "window.png", 480, 270)
    time.sleep(1.0)
    image = intro.screenshot(tmp_path / "window.png")
    assert_draws_the_intro(image, 480, 270)
    assert image[300:, 500:].max() == 0, "nothing drawn outside the window"
    intro.key("Escape")
    # It quits well before its end: within a third of its length after the key, where
    # without the key more than half of it would be left to play.
    assert intro.wait(whole_intro[1] / 3) == 0


def test_fullscreen_at_the_screen_size_to_the_end(start, tmp_path):
    intro = start()
    width, height = intro.geometry("root")
    assert intro.geometry() == (width, height)
    intro.picture(tmp_path / "full.png", width, height)
    assert_draws_the_intro(intro.screenshot(tmp_path / "full.png"), width, height)
    assert intro.wait(120) == 0, intro.output()


def test_exits_by_itself_at_the_end(start, short_intro, tmp_path):
    intro = start("--window", "480x270")
    length = short_intro[1]
    intro.picture(tmp_path / "end.png", 480, 270)
    assert intro.wait(length + 60) == 0, intro.output()
    # Its clock starts after the window opens (the bakes and the prewarm come first), so it
    # played the whole intro if it ran longer than that since. (How soon after its end it
    # exits is a matter of speed, not checked here.)
    now = time.monotonic()
    assert now - intro.shown_at > length, f"it ended {now - intro.shown_at:.1f} s after opening"
    assert "playing silently" in intro.output(), "no sound device here: says so, plays on"
    assert intro.output().count("no sound") == 1


def best_lag(signal: np.ndarray, window: np.ndarray) -> int:
    """Where in `signal` `window` fits best: cross-correlation through the FFT, normalised by
    the signal's energy under the window (else loud passages win over the true place)."""
    size = 1 << (len(signal) + len(window)).bit_length()
    spectrum = np.fft.rfft(signal, size) * np.conj(np.fft.rfft(window, size))
    scores = np.fft.irfft(spectrum, size)[: len(signal) - len(window) + 1]
    energy = np.concatenate([[0.0], np.cumsum(signal.astype(np.float64) ** 2)])
    under = np.sqrt(np.maximum(energy[len(window) :] - energy[: -len(window)], 1e-12))
    return int(np.argmax(scores / under))


def test_plays_its_music_through_a_sound_server_until_the_end(
    start, short_intro, sound_server, xvfb, tmp_path
):
    """What a private PulseAudio heard is the intro's own soundtrack (the samples it hands to
    ALSA, recorded by tests/player/capture.c), and it stops when the intro ends."""
    packed, length = short_intro
    wav = tmp_path / "theme.wav"
    capture(packed, capture_library(tmp_path / "capture"), xvfb, tmp_path / "capture", wav=wav)
    reference, rate = read_wav(wav)[:2]
    reference = reference.mean(axis=1)
    recorder = sound_server.record()
    intro = start("--window", "480x270", env=sound_server.env)
    assert intro.wait(length + 60) == 0, intro.output()
    heard = recorder.stop()
    assert "no sound" not in intro.output(), intro.output()
    assert_heard_the_soundtrack(heard, reference, rate, length)


def assert_heard_the_soundtrack(heard, reference: np.ndarray, rate: int, length: float) -> None:
    """The recording `heard` (a Recording of the sound server) is the mono `reference`
    soundtrack at `rate`, from some offset on, with no dropout or skip, over at most `length`
    seconds."""
    assert heard.rate == rate
    mono = heard.samples.mean(axis=1)
    block = rate // 100
    levels = np.sqrt((mono[: len(mono) // block * block].reshape(-1, block) ** 2).mean(axis=1))
    loud = np.flatnonzero(levels > 0.01)
    assert len(loud) > 50, f"nothing heard (loudest 10 ms: RMS {levels.max():.4f})"
    assert (loud[-1] - loud[0]) / 100 <= length + 0.5, "the music stopped with the intro"
    # One offset between the recording and the soundtrack, from a second of the music; then
    # every quarter second heard matches the soundtrack at that offset: the same sound, and no
    # dropout or skip (either would shift what follows).
    probe_at = loud[0] * block + rate // 2
    probe = mono[probe_at : probe_at + rate]
    offset = probe_at - best_lag(reference[: int((length + 1) * rate)], probe)
    correlations = []
    for at in range(max(loud[0] * block, offset), loud[-1] * block - rate // 4, rate // 4):
        part = mono[at : at + rate // 4]
        if np.sqrt((part**2).mean()) > 0.01:
            expected = reference[at - offset : at - offset + len(part)]
            correlations.append(float(np.corrcoef(part, expected)[0, 1]))
    assert len(correlations) >= 8, f"only {len(correlations)} stretches of music heard"
    worst = min(correlations)
    assert worst > 0.99, f"a stretch heard correlates {worst:.3f} with the soundtrack there"
