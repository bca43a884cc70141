"""The player's lens flare and shadows equal the sandbox's: frames of the bundled intro where the
sun is in view (scenes 1 and 3), rising behind Mars' horizon and crossed by ships, and frames of
the sunrise with ship shadows on Mars, at PSNR >= 35 dB (printed). Each frame is first checked
to show the effect in the sandbox, so an effect that vanished from both sides cannot pass as
parity.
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
# Sunrise: ships landed on Mars throw long shadows towards the camera (5, 9), then rise and
# shadow each other (12).
SHADOW_TIMES = (5.0, 9.0, 12.0)
SHADOWS_OFF = ["shadows.strength=0"]
MIN_SHADOWED_SHARE = 0.002  # of the pixels, changed by more than 8 levels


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


@pytest.fixture(scope="module")
def shadow_frames() -> tuple[dict[float, np.ndarray], dict[float, np.ndarray]]:
    return sandbox_frames(None, SHADOW_TIMES), sandbox_frames(None, SHADOW_TIMES, SHADOWS_OFF)


def test_the_shadows_show_in_the_sandbox(shadow_frames):
    on, off = shadow_frames
    for t in SHADOW_TIMES:
        darker = on[t].astype(int).sum(axis=2) < off[t].astype(int).sum(axis=2) - 8
        print(f"t={t}: {darker.mean():.2%} of the pixels in shadow")
        assert darker.mean() > MIN_SHADOWED_SHARE, t


def test_player_shadow_frames_equal_the_sandbox(size_player, shadow_frames, tmp_path):
    on, _ = shadow_frames
    values = {t: compare(player_frame(size_player, t, tmp_path), on[t], f"shadows t={t}", tmp_path)
              for t in SHADOW_TIMES}  # fmt: skip
    low = {t: v for t, v in values.items() if v < MIN_PSNR}
    assert not low, f"shadow frames below {MIN_PSNR} dB: {low} (side by side in {tmp_path})"
