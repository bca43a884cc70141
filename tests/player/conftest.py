"""Player fixtures: the C player built once per test session from the bundled project, as the
size build `sandbox release` ships and as the checked (ASan + UBSan) build with the test faces
(--still, --wav, --obj, --state); the shipped build has no faces and is driven from outside
(`shipped`: tests/player/capture.py on a private Xvfb).

Build both with `PLAYER_BUILD_DIR=DIR` to keep them between runs while working on the C code.
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
import pytest

from sandbox.release.devbuild import build_unpacked
from tests.player.capture import capture, capture_library
from tests.xvfb import xvfb_display

# LeakSanitizer reports the driver's (Mesa's) leaks at exit too; leaks are not what these find.
SANITIZER_ENV = {
    "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0",
    "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1",
}


def _build_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    kept = os.environ.get("PLAYER_BUILD_DIR")
    return Path(kept) if kept else tmp_path_factory.mktemp("player")


@pytest.fixture(scope="session")
def checked_player(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The bundled intro's player, built with -fsanitize=address,undefined."""
    return build_unpacked(_build_dir(tmp_path_factory) / "checked" / "intro", checked=True)


@pytest.fixture(scope="session")
def size_player(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The bundled intro's player as the size build (unpacked)."""
    return build_unpacked(_build_dir(tmp_path_factory) / "size" / "intro")


def run_player(player: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run a player face; fails the test with its stderr when it exits non-zero."""
    env = {**os.environ, **SANITIZER_ENV}
    result = subprocess.run(
        [str(player), *args], capture_output=True, text=True, timeout=timeout, env=env
    )
    assert result.returncode == 0, f"{player.name} {' '.join(args)}: {result.stderr}"
    return result


class Shipped:
    """Runs a shipped (faceless) intro under the capture library on the session's display."""

    def __init__(self, library: Path, display: str):
        self.library, self.display = library, display

    def frames(
        self,
        intro: Path,
        times: Sequence[float],
        folder: Path,
        size: tuple[int, int] = (480, 270),
        wav: Path | None = None,
    ) -> dict[float, np.ndarray]:
        """The intro's frames at `times` (and with `wav` its soundtrack), in one run."""
        return capture(intro, self.library, self.display, folder, sorted(times), size, wav)


@pytest.fixture(scope="session")
def shipped(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Shipped]:
    """The capture library and a private X display for the shipped intro's tests."""
    library = capture_library(_build_dir(tmp_path_factory) / "capture")
    with xvfb_display() as display:
        yield Shipped(library, display)
