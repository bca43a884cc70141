"""The Windows player's test faces under Wine (the faces build of the same sources, packed the
same way: the shipped intro.exe has no faces) equal the Linux player's: `--wav` sample for
sample, `--obj` byte for byte, `--state` within 1e-9; and the packed and the unpacked exe draw
the sandbox's frames (the same Mesa renders both: Wine's WGL reaches llvmpipe through GLX)
at a frame of every scene and either side of each scene change.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.player.conftest import run_player
from tests.player.test_player_frames import MIN_PSNR, SIZE, compare, sandbox_frames

pytestmark = pytest.mark.slow  # a Wine prefix (about 20 s) and Wine runs of a few seconds each

# One time in each of the four scenes and both sides of each change: nine times.
FRAME_TIMES = (5.0, 19.9, 20.1, 30.0, 39.9, 40.1, 54.9, 55.1, 65.0)
SHIP_SEEDS = (1, 7, 42, 123)
STATE_TIMES = (0.0, 12.0, 30.0, 47.0, 65.0)
STATE_TOLERANCE = 1e-9


def numbers(line: str) -> list[float | str]:
    out: list[float | str] = []
    for word in line.split():
        try:
            out.append(float(word))
        except ValueError:
            out.append(word)
    return out


def test_wav_is_sample_identical_to_the_linux_player(wine, windows_faces, checked_player, tmp_path):
    windows, linux = tmp_path / "windows.wav", tmp_path / "linux.wav"
    wine.run(windows_faces.packed, "--wav", str(windows))
    run_player(checked_player, "--wav", str(linux))
    ours, theirs = windows.read_bytes(), linux.read_bytes()
    assert len(theirs) > 44 + 70 * 44100 * 4, "the whole theme"
    assert ours == theirs


@pytest.mark.parametrize("which", ["packed", "unpacked"])
def test_ship_objs_are_identical(wine, windows_faces, checked_player, tmp_path, which):
    exe = getattr(windows_faces, which)
    for seed in SHIP_SEEDS:
        windows, linux = tmp_path / f"w{seed}.obj", tmp_path / f"l{seed}.obj"
        wine.run(exe, "--obj", str(seed), str(windows))
        run_player(checked_player, "--obj", str(seed), str(linux))
        assert windows.read_bytes() == linux.read_bytes(), f"seed {seed}"


def test_state_matches_the_linux_player(wine, windows_faces, checked_player):
    for t in STATE_TIMES:
        ours = wine.run(windows_faces.packed, "--state", repr(t)).stdout.decode()
        theirs = run_player(checked_player, "--state", repr(t)).stdout
        ours_lines, their_lines = ours.replace("\r\n", "\n").splitlines(), theirs.splitlines()
        assert len(ours_lines) == len(their_lines) > 10, f"t={t}"
        for a, b in zip(ours_lines, their_lines, strict=True):
            x, y = numbers(a), numbers(b)
            assert len(x) == len(y), f"t={t}: {a!r} vs {b!r}"
            for p, q in zip(x, y, strict=True):
                if isinstance(q, float):
                    assert isinstance(p, float) and math.isclose(
                        p, q, rel_tol=STATE_TOLERANCE, abs_tol=STATE_TOLERANCE
                    ), f"t={t}: {a!r} vs {b!r}"
                else:
                    assert p == q, f"t={t}: {a!r} vs {b!r}"


def windows_frame(wine, exe: Path, t: float, folder: Path) -> np.ndarray:
    out = folder / f"{exe.stem}_{t}.ppm"
    wine.run(exe, "--still", repr(t), "--size", f"{SIZE[0]}x{SIZE[1]}", "--out", str(out))
    with Image.open(out) as image:
        assert image.format == "PPM" and image.size == SIZE
        return np.asarray(image.convert("RGB"))


@pytest.mark.gl
def test_packed_and_unpacked_frames_equal_the_sandbox(wine, low_resolution_release, tmp_path):
    """With textures at 64 texels (the bundled intro's frames, at full resolution, are the
    Linux player's test; here the Windows build and Wine's GL path are what is tested)."""
    project, dist = low_resolution_release
    expected = sandbox_frames(project, FRAME_TIMES)
    values = {}
    for exe in (dist / "intro.exe", dist / "intro-unpacked.exe"):
        for t in FRAME_TIMES:
            frame = windows_frame(wine, exe, t, tmp_path)
            assert frame.std() > 5.0, f"{exe.name} t={t}: a flat picture"
            values[exe.name, t] = compare(frame, expected[t], f"{exe.stem} t={t}", tmp_path)
    print("\n" + "\n".join(f"{name} t={t}: {v:.2f} dB" for (name, t), v in values.items()))
    low = {key: v for key, v in values.items() if v < MIN_PSNR}
    assert not low, f"frames below {MIN_PSNR} dB: {low} (side by side in {tmp_path})"
