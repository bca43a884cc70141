"""Windows fixtures: the bundled intro's Windows release (`sandbox release --target windows`)
built once per test session, the same with the test faces compiled in (`windows_faces`: the
shipped intro.exe has none), and one private Wine prefix (`wineboot -i` once, about 20 s) on a
private Xvfb display, in which the tests run intro.exe and intro-unpacked.exe.

Wine's own debugger is switched off in the prefix: a crashing program exits instead of
waiting for it. WINEDEBUG=-all keeps Wine's diagnostics out of the programs' stderr.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

from sandbox.release.build import build_release
from sandbox.release.sizes import SizeTable
from tests.e2e.conftest import sound_server, xvfb  # noqa: F401 (fixtures)
from tests.player.conftest import checked_player  # noqa: F401 (fixture)

AEDEBUG = r"HKLM\Software\Microsoft\Windows NT\CurrentVersion\AeDebug"


@dataclass(frozen=True)
class Wine:
    """A private Wine prefix on an X display: `run` starts a Windows program in it."""

    env: dict[str, str]

    def run(
        self, exe: Path, *args: str, timeout: float = 300, env: dict[str, str] | None = None
    ) -> subprocess.CompletedProcess:
        """Run `exe` with `args` to its end; fails the test with its stderr on a non-zero exit."""
        result = subprocess.run(
            ["wine", str(exe), *args],
            capture_output=True,
            timeout=timeout,
            env={**self.env, **(env or {})},
        )
        stderr = result.stderr.decode(errors="replace")
        assert result.returncode == 0, (
            f"{exe.name} {' '.join(args)} ({result.returncode}): {stderr}"
        )
        return result


@pytest.fixture(scope="session")
def wine(xvfb: str, tmp_path_factory: pytest.TempPathFactory) -> Wine:  # noqa: F811
    """One Wine prefix for the session (apt: wine wine64)."""
    if shutil.which("wine") is None:
        pytest.fail("the Windows tests need Wine (apt: wine wine64)")
    prefix = tmp_path_factory.mktemp("wineprefix")
    env = {
        **os.environ,
        "WINEPREFIX": str(prefix),
        "WINEDEBUG": "-all",
        "WINEDLLOVERRIDES": "mscoree,mshtml=",  # no Mono or Gecko installer prompts
        "DISPLAY": xvfb,
    }
    for command in (
        ["wineboot", "-i"],
        ["wine", "reg", "add", AEDEBUG, "/v", "Debugger", "/t", "REG_SZ", "/d", "false", "/f"],
        ["wineserver", "-w"],
    ):
        result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, f"{' '.join(command)}: {result.stderr[-2000:]}"
    return Wine(env)


@dataclass(frozen=True)
class WindowsRelease:
    packed: Path
    unpacked: Path
    table: SizeTable


@pytest.fixture(scope="session")
def windows_release(tmp_path_factory: pytest.TempPathFactory) -> WindowsRelease:
    """The bundled intro built for Windows, once per session."""
    out = tmp_path_factory.mktemp("windows")
    table = build_release(out, target="windows", progress=lambda line: None)
    return WindowsRelease(out / "intro.exe", out / "intro-unpacked.exe", table)


@pytest.fixture(scope="session")
def windows_faces(tmp_path_factory: pytest.TempPathFactory) -> WindowsRelease:
    """The bundled intro built for Windows with the test faces, once per session."""
    out = tmp_path_factory.mktemp("windows-faces")
    table = build_release(out, target="windows", progress=lambda line: None, faces=True)
    return WindowsRelease(out / "intro.exe", out / "intro-unpacked.exe", table)


@pytest.fixture(scope="session")
def low_resolution_release(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A copy of the bundled intro whose textures bake at 64 texels (frames in seconds, not
    tens of seconds, under Wine), built for Windows with the test faces: (project, DIR)."""
    from tests.e2e.test_player_window import short_project

    folder = tmp_path_factory.mktemp("low")
    project, _ = short_project(folder, time_scale=1.0)
    build_release(
        folder / "dist", project, target="windows", progress=lambda line: None, faces=True
    )
    return project, folder / "dist"
