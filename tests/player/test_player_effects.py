"""The C player draws the particles and the finale as the sandbox does: frames that show
lift-off dust (scene 1), exhaust trails (scenes 2 and 3), the missiles and each stage of the
Earth's explosion (scene 4), identical to the engine's frames, as in
test_player_frames.py. Each frame must also differ visibly from the same frame with every
particle kind switched off (intensity 0), so the effect is really in the picture compared.
"""

from __future__ import annotations

import pytest

from sandbox.render.particles import KINDS
from tests.player.test_player_frames import (
    MIN_CHANGED_SHARE,
    MIN_PSNR,
    SIZE,
    changed_share,
    compare,
    sandbox_frames,
)

pytestmark = pytest.mark.gl

EFFECT_TIMES = {
    11.5: "lift-off dust",
    30.0: "trails, departure",
    47.0: "trails, deep space",
    58.6: "missiles",
    59.35: "flash",
    60.5: "shockwave and debris",
    64.0: "debris cooling",
    68.0: "glow fading",
}
OFF = [f"{kind.name}.intensity=0" for kind in KINDS]


def test_player_effect_frames_equal_the_sandbox(size_player, shipped, tmp_path):
    times = list(EFFECT_TIMES)
    expected = sandbox_frames(None, times)
    without = sandbox_frames(None, times, OFF)
    frames = shipped.frames(size_player, times, tmp_path / "shipped", SIZE)
    low, missing = {}, {}
    for t, label in EFFECT_TIMES.items():
        frame = frames[t]
        value = compare(frame, expected[t], f"{label} t={t}", tmp_path)
        if value < MIN_PSNR:
            low[t] = value
        share = changed_share(frame, without[t])
        print(f"{label} t={t}: {share:.1%} of the pixels from particles")
        if share <= MIN_CHANGED_SHARE:
            missing[t] = share
    assert not low, f"frames not identical (PSNR): {low} (side by side in {tmp_path})"
    assert not missing, f"frames where the effect hardly shows: {missing}"
