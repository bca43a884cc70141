"""Keys on Windows: the player's timeline/keys.c, cross-built with MinGW-w64 as the Windows
release is, computes the golden vectors under Wine as it does on Linux (the animated frames
are the same C code as tests/player/test_player_keys.py checks frame by frame)."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from sandbox.release.compile import PLAYER_DIR, WARNINGS
from tests.player.test_player_keys import HARNESS, VECTORS, harness_data

pytestmark = pytest.mark.slow

MINGW = "x86_64-w64-mingw32-gcc"


def test_windows_keys_compute_the_golden_vectors(wine, tmp_path):
    if shutil.which(MINGW) is None:
        pytest.fail("the Windows tests need MinGW-w64 (apt: gcc-mingw-w64-x86-64)")
    for n, track in enumerate(VECTORS["tracks"]):
        source = tmp_path / f"harness{n}.c"
        source.write_text(HARNESS % harness_data(track))
        exe = tmp_path / f"harness{n}.exe"
        sources = [source, PLAYER_DIR / "timeline" / "keys.c", PLAYER_DIR / "timeline" / "easing.c"]
        subprocess.run([MINGW, *WARNINGS, "-O2", "-I", str(PLAYER_DIR), *map(str, sources),
                        "-o", str(exe)], check=True)  # fmt: skip
        out = wine.run(exe).stdout.decode()
        for line, (t, expected) in zip(out.splitlines(), track["samples"], strict=True):
            got = [float(w) for w in line.split()][: len(expected)]
            assert got == pytest.approx(expected, abs=1e-12), (track["name"], t)
