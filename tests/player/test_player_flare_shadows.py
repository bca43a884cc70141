"""The player's lens flare equals the sandbox's: frames of the bundled intro where the sun is in
view (scenes 1 and 3), rising behind Mars' horizon and crossed by ships, at PSNR >= 35 dB
(printed). Each frame is first checked to show the effect in the sandbox, so a flare that
vanished from both sides cannot pass as parity.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.player.test_player_frames import MIN_PSNR, compare, player_frame, sandbox_frames

pytestmark = pytest.mark.gl

# t: what the flare does there (light it adds at 240x135 noted while choosing them).
FLARE_TIMES = {
    2.5: "sun rising, partly behind Mars' horizon",
    5.0: "sun clear above the horizon",
    14.5: "a ship crossing the sun (dimmed from its neighbours 14.0 and 15.0)",
    44.0: "deep space, sun in view",
    46.0: "deep space, a ship in front of the sun",
}
SHIP_CROSSING, NEIGHBOURS = 14.5, (14.0, 15.0)
FLARE_OFF = ["flare.glare=0", "flare.ghost_strength=0"]


def flare_light(on: np.ndarray, off: np.ndarray) -> int:
    return int((on.astype(np.int64) - off.astype(np.int64)).clip(0).sum())


@pytest.fixture(scope="module")
def flare_frames() -> tuple[dict[float, np.ndarray], dict[float, np.ndarray]]:
    times = (*FLARE_TIMES, *NEIGHBOURS)
    return sandbox_frames(None, times), sandbox_frames(None, times, FLARE_OFF)


def test_the_flare_shows_and_dims_in_the_sandbox(flare_frames):
    on, off = flare_frames
    light = {t: flare_light(on[t], off[t]) for t in on}
    print("flare light:", light)
    assert all(value > 0 for value in light.values()), light
    assert light[SHIP_CROSSING] < 0.9 * min(light[t] for t in NEIGHBOURS)


def test_player_flare_frames_equal_the_sandbox(size_player, flare_frames, tmp_path):
    on, _ = flare_frames
    values = {}
    for t, what in FLARE_TIMES.items():
        values[t] = compare(player_frame(size_player, t, tmp_path), on[t], f"flare t={t}", tmp_path)
        print(f"  ({what})")
    low = {t: v for t, v in values.items() if v < MIN_PSNR}
    assert not low, f"flare frames below {MIN_PSNR} dB: {low} (side by side in {tmp_path})"
