"""End-to-end fixtures: a private Xvfb display, the app in a subprocess, keys and screenshots;
a private PulseAudio server whose null sink is recorded (`sound_server`).

Xvfb runs without a window manager, so keys go to the window with `xdotool windowfocus --sync`
then `key` (windowactivate needs a WM). Screenshots use ImageMagick's `import -window ID`.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import time
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from sandbox.core.project import Project, new_project
from sandbox.files.presets import flatten, preset_text
from tests.xvfb import xvfb_display

TOOLS = ("Xvfb", "xdotool", "import")
LOW_RESOLUTION = 64  # texels: bakes in milliseconds on llvmpipe
SCREEN = "1280x800x24"
WINDOW_TITLE = "Intro sandbox"


@pytest.fixture(scope="session")
def xvfb() -> Iterator[str]:
    """A private X server for the session; yields its DISPLAY value."""
    missing = [tool for tool in TOOLS if shutil.which(tool) is None]
    if missing:
        pytest.fail(f"end-to-end tests need {', '.join(missing)} (apt: xvfb xdotool imagemagick)")
    with xvfb_display(SCREEN) as display:
        yield display


class App:
    """The live window in a subprocess, watched through its status file."""

    def __init__(self, process: subprocess.Popen[bytes], status: Path, display: str, log: Path):
        self.process = process
        self.status_path = status
        self.display = display
        self.log = log
        self._window: str | None = None

    @property
    def env(self) -> dict[str, str]:
        return {**os.environ, "DISPLAY": self.display}

    def status(self) -> dict[str, Any]:
        try:
            return json.loads(self.status_path.read_text())
        except (OSError, ValueError):
            return {}

    def wait_for(
        self, condition: Callable[[dict[str, Any]], bool], timeout: float, what: str
    ) -> dict[str, Any]:
        """Poll the status file until `condition(status)` holds; fail with the log otherwise."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                pytest.fail(
                    f"the app exited ({self.process.returncode}) waiting for {what}:\n"
                    f"{self.log.read_text()[-3000:]}"
                )
            status = self.status()
            if status and condition(status):
                return status
            time.sleep(0.05)
        pytest.fail(
            f"timed out waiting for {what}; last status {self.status()}\n"
            f"{self.log.read_text()[-3000:]}"
        )

    def frames_later(self, count: int = 3, timeout: float = 20.0) -> dict[str, Any]:
        """Wait until `count` more frames were drawn (so a change has reached the picture)."""
        start = self.status().get("frames", 0)
        return self.wait_for(lambda s: s["frames"] >= start + count, timeout, f"{count} frames")

    def window(self) -> str:
        if self._window is None:
            found = subprocess.run(
                ["xdotool", "search", "--name", WINDOW_TITLE],
                env=self.env,
                capture_output=True,
                text=True,
                check=True,
            )
            self._window = found.stdout.split()[-1]
        return self._window

    def key(self, *keys: str) -> None:
        subprocess.run(
            ["xdotool", "windowfocus", "--sync", self.window(), "key", *keys],
            env=self.env,
            check=True,
            timeout=10,
        )

    def screenshot(self, path: Path) -> np.ndarray:
        """The window's pixels as (height, width, 3) uint8, also saved to `path`."""
        subprocess.run(
            ["import", "-window", self.window(), str(path)], env=self.env, check=True, timeout=20
        )
        return np.asarray(Image.open(path).convert("RGB"))


@pytest.fixture
def launch(xvfb: str, tmp_path: Path) -> Iterator[Callable[..., App]]:
    """Start `sandbox live PROJECT` (or `command`) in the Xvfb display; always stopped."""
    started: list[App] = []

    def start(
        project: Path, *args: str, env: dict[str, str] | None = None, command: str = "live"
    ) -> App:
        status = tmp_path / f"status-{len(started)}.json"
        log = tmp_path / f"app-{len(started)}.log"
        environment = {
            **os.environ,
            "DISPLAY": xvfb,
            "SANDBOX_STATUS_FILE": str(status),
            "SANDBOX_AUDIO": "0",
            **(env or {}),
        }
        with log.open("wb") as out:
            process = subprocess.Popen(
                [sys.executable, "-m", "sandbox", command, str(project), *args],
                env=environment,
                stdout=out,
                stderr=subprocess.STDOUT,
            )
        app = App(process, status, xvfb, log)
        started.append(app)
        return app

    yield start
    for app in started:
        if app.process.poll() is None:
            app.process.terminate()
            try:
                app.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                app.process.kill()
                app.process.wait()


@pytest.fixture
def small_intro(tmp_path: Path) -> Path:
    """A copy of the bundled intro whose preset bakes every texture at LOW_RESOLUTION."""
    project = new_project(tmp_path / "intro")
    textures = sorted((project.shaders / "textures").glob("*.glsl"))
    bakes = [path.stem for path in textures if "@texture" in path.read_text()]
    set_preset_values(project.root, {f"{stem}.resolution": LOW_RESOLUTION for stem in bakes})
    return project.root


def set_preset_values(root: Path, values: dict[str, Any]) -> None:
    """Set parameters by stable id in the project's default preset, keeping its other values
    (before the app starts: the preset is what it loads)."""
    preset = Project(root).default_preset
    current = flatten(tomllib.loads(preset.read_text())) if preset.exists() else {}
    current.pop("schema", None)
    preset.write_text(preset_text({**current, **values}))


# -- sound: a private PulseAudio server with a null sink, recorded from its monitor -------------

SOUND_TOOLS = ("pulseaudio", "parecord")
SINK = "rec"
RECORD_RATE = 44100  # the synthesiser's rate: nothing is resampled between the app and the test


@dataclass
class Recording:
    """What the null sink played: (frames, 2) float samples and the monotonic time of frame 0."""

    samples: np.ndarray
    start: float
    rate: int = RECORD_RATE


class Recorder:
    """`parecord` of the sink's monitor into a pipe, each chunk timestamped as it arrives.

    Raw samples through a pipe rather than a WAV file, for the timing: a chunk that ends at frame
    n arrives at monotonic t >= (when frame 0 played) + n / rate, so the smallest t - n / rate
    over the chunks is when frame 0 played (within the monitor's 5 ms latency). The monotonic
    clock is the same in every process, so that time compares with the app's status file.
    """

    def __init__(self, env: dict[str, str]):
        self._process = subprocess.Popen(
            [
                "parecord", "-d", f"{SINK}.monitor", "--raw", "--format=s16le",
                f"--rate={RECORD_RATE}", "--channels=2", "--latency-msec=5",
            ],
            env={**os.environ, **env},
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
        )  # fmt: skip
        self._chunks: list[bytes] = []
        self._start = float("inf")
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        assert self._process.stdout is not None
        frames, pending = 0, b""
        while chunk := os.read(self._process.stdout.fileno(), 4096):
            now = time.monotonic()
            self._chunks.append(chunk)
            pending += chunk
            frames += len(pending) // 4
            pending = pending[len(pending) // 4 * 4 :]
            self._start = min(self._start, now - frames / RECORD_RATE)

    def stop(self) -> Recording:
        """End the recording; what it heard."""
        self._process.terminate()
        self._process.wait(timeout=10)
        self._thread.join(timeout=10)
        data = b"".join(self._chunks)
        ints = np.frombuffer(data[: len(data) // 4 * 4], dtype="<i2").reshape(-1, 2)
        return Recording(ints.astype(np.float32) / 32768.0, self._start)


@dataclass
class SoundServer:
    """A running private PulseAudio: `env` (added to a client's environment) reaches it."""

    env: dict[str, str]
    log: Path

    def record(self) -> Recorder:
        return Recorder(self.env)


@pytest.fixture(scope="session")
def sound_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SoundServer]:
    """PulseAudio with a null sink, its own XDG_RUNTIME_DIR and HOME (the cookie goes there).

    It runs as root on CI (PulseAudio warns about that and runs all the same); `-n` loads no
    configuration, so nothing but the null sink and the local socket exists.
    """
    missing = [tool for tool in SOUND_TOOLS if shutil.which(tool) is None]
    if missing:
        pytest.fail(f"sound tests need {', '.join(missing)} (apt: pulseaudio pulseaudio-utils)")
    runtime = tmp_path_factory.mktemp("pulse")
    runtime.chmod(0o700)
    socket = runtime / "pulse" / "native"
    private = {**os.environ, "XDG_RUNTIME_DIR": str(runtime), "HOME": str(runtime)}
    log = runtime / "pulseaudio.log"
    with log.open("wb") as out:
        server = subprocess.Popen(
            [
                "pulseaudio", "-n", "--daemonize=no", "--exit-idle-time=-1", "--use-pid-file=no",
                "-L", f"module-null-sink sink_name={SINK} rate={RECORD_RATE}",
                "-L", "module-native-protocol-unix",
            ],
            env=private,
            stdout=out,
            stderr=subprocess.STDOUT,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 20.0
        while not socket.exists():
            if server.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"PulseAudio did not start:\n{log.read_text()[-2000:]}")
            time.sleep(0.05)
        yield SoundServer({"PULSE_SERVER": f"unix:{socket}"}, log)
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
