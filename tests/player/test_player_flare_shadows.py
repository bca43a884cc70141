"""The player's lens flare and shadows equal the sandbox's: frames of the bundled intro where the
sun is in view (scenes 1 and 3), rising behind Mars' horizon and crossed by ships, and frames of
the sunrise with the ships' long shadows on Mars, identical to the sandbox's (the bar of
test_player_frames.py). Each effect is checked to be there twice: in the sandbox's frames, so
that an effect gone from both sides cannot pass as parity, and in the player's own frames
against the sandbox's frame without it, so that a player drawing no shadows or no flare fails
even where the difference is small (shadows change a frame by less than a loose PSNR bar).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.player.test_player_frames import MIN_PSNR, SIZE, compare, sandbox_frames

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
# Sunrise: ships landed on Mars throw long shadows towards the camera (5, 7, 9), then rise and
# shadow each other and the ground (12).
SHADOW_TIMES = (5.0, 7.0, 9.0, 12.0)
SHADOWS_OFF = ["shadows.strength=0"]
MIN_SHADOWED_SHARE = 0.02  # of the pixels, darker by 8+ levels (0.3 % at 7 to 12 s once)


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


def test_player_flare_frames_equal_the_sandbox(size_player, shipped, flare_frames, tmp_path):
    on, off = flare_frames
    values, light = {}, {}
    frames = shipped.frames(size_player, [*FLARE_TIMES, *NEIGHBOURS], tmp_path / "shipped", SIZE)
    for t, what in FLARE_TIMES.items():
        frame = frames[t]
        values[t] = compare(frame, on[t], f"flare t={t}", tmp_path)
        light[t] = flare_light(frame, off[t])
        print(f"  ({what}): the player's flare adds {light[t]}")
    low = {t: v for t, v in values.items() if v < MIN_PSNR}
    assert not low, f"flare frames not identical (PSNR): {low} (side by side in {tmp_path})"
    assert all(value > 0 for value in light.values()), f"no flare in the player's frames: {light}"
    neighbours = [flare_light(frames[t], off[t]) for t in NEIGHBOURS]
    assert light[SHIP_CROSSING] < 0.9 * min(neighbours), "the player's flare is not dimmed"


@pytest.fixture(scope="module")
def shadow_frames() -> tuple[dict[float, np.ndarray], dict[float, np.ndarray]]:
    return sandbox_frames(None, SHADOW_TIMES), sandbox_frames(None, SHADOW_TIMES, SHADOWS_OFF)


def shadowed_share(frame: np.ndarray, unshadowed: np.ndarray) -> float:
    return float(np.mean(frame.astype(int).sum(axis=2) < unshadowed.astype(int).sum(axis=2) - 8))


def test_the_shadows_show_in_the_sandbox(shadow_frames):
    on, off = shadow_frames
    for t in SHADOW_TIMES:
        share = shadowed_share(on[t], off[t])
        print(f"t={t}: {share:.2%} of the pixels in shadow")
        assert share > MIN_SHADOWED_SHARE, t


def test_player_shadow_frames_equal_the_sandbox(size_player, shipped, shadow_frames, tmp_path):
    on, off = shadow_frames
    values, shares = {}, {}
    frames = shipped.frames(size_player, SHADOW_TIMES, tmp_path / "shipped", SIZE)
    for t in SHADOW_TIMES:
        frame = frames[t]
        values[t] = compare(frame, on[t], f"shadows t={t}", tmp_path)
        shares[t] = shadowed_share(frame, off[t])
    low = {t: v for t, v in values.items() if v < MIN_PSNR}
    assert not low, f"shadow frames not identical (PSNR): {low} (side by side in {tmp_path})"
    missing = {t: v for t, v in shares.items() if v <= MIN_SHADOWED_SHARE}
    assert not missing, f"the player's frames show hardly any shadow: {missing}"
