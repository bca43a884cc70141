"""End-to-end fixtures: a private Xvfb display, the app in a subprocess, keys and screenshots.

Xvfb runs without a window manager, so keys go to the window with `xdotool windowfocus --sync`
then `key` (windowactivate needs a WM). Screenshots use ImageMagick's `import -window ID`.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from sandbox.presets import flatten, preset_text
from sandbox.project import new_project

TOOLS = ("Xvfb", "xdotool", "import")
LOW_RESOLUTION = 64  # texels: bakes in milliseconds on llvmpipe
SCREEN = "1280x800x24"
WINDOW_TITLE = "Intro sandbox"


def _free_display() -> int:
    """A display number with neither a lock file nor a socket (checked from :77 up)."""
    for number in range(77, 200):
        if not (
            Path(f"/tmp/.X{number}-lock").exists() or Path(f"/tmp/.X11-unix/X{number}").exists()
        ):
            return number
    raise RuntimeError("no free X display number between :77 and :199")


@pytest.fixture(scope="session")
def xvfb() -> Iterator[str]:
    """A private X server for the session; yields its DISPLAY value."""
    missing = [tool for tool in TOOLS if shutil.which(tool) is None]
    if missing:
        pytest.fail(f"end-to-end tests need {', '.join(missing)} (apt: xvfb xdotool imagemagick)")
    number = _free_display()
    server = subprocess.Popen(
        ["Xvfb", f":{number}", "-screen", "0", SCREEN, "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        socket = Path(f"/tmp/.X11-unix/X{number}")
        deadline = time.monotonic() + 10.0
        while not socket.exists():
            if server.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"Xvfb :{number} did not start")
            time.sleep(0.05)
        yield f":{number}"
    finally:
        server.terminate()
        with contextlib.suppress(subprocess.TimeoutExpired):
            server.wait(timeout=5)
        if server.poll() is None:
            server.kill()
            server.wait()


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
    preset = project.default_preset
    values = flatten(tomllib.loads(preset.read_text())) if preset.exists() else {}
    values.pop("schema", None)
    for bake in sorted((project.shaders / "textures").glob("*.glsl")):
        if "@texture" in bake.read_text():
            values[f"{bake.stem}.resolution"] = LOW_RESOLUTION
    preset.write_text(preset_text(values))
    return project.root
