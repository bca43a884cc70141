"""The C player's pictures equal the sandbox's: the shipped intro in a 480x270 window, its
clock set and its frames read back from outside (tests/player/capture.c), and the checked
build's `intro --still T --size 480x270 --out F.ppm`, against the engine drawing the same time
into an `Offscreen` (what `sandbox still` does), with
the same project and values, at every scene of the bundled intro and both sides of each scene
change; then a tuned project (a `--set` bake parameter, other ship seeds, a moved camera)
changes the player's frames exactly as it changes the sandbox's.

The bar is identical frames: both sides run the same shaders on the same data and llvmpipe
draws the same pixels for them, so any difference is a bug, and a loose bar would hide one (an
effect that changes a frame by less than it, shadows or a dimmed flare, could vanish from the
player unseen). A frame that cannot be identical must say why beside its own bar, at least 60
dB. Each frame pair is written side by side (player | sandbox | 4x difference) into the test's
temporary folder, to look at when one fails.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sandbox.core.project import PROJECT_FOLDERS, bundled_project_dir, open_project
from sandbox.engine.engine import Engine
from sandbox.gl.context import headless_context
from sandbox.gl.offscreen import Offscreen
from sandbox.release.devbuild import build_unpacked
from tests.player.conftest import run_player

pytestmark = pytest.mark.gl

SIZE = (480, 270)
MIN_PSNR = math.inf  # identical (see above)
# Inside each of the four scenes (0-20, 20-40, 40-55, 55-75 s) and either side of each change.
TIMES = (5.0, 12.0, 19.9, 20.1, 30.0, 39.9, 40.1, 47.0, 54.9, 55.1, 65.0)
CHECKED_TIME = 12.0  # ships lifting off Mars under the rising sun: every program draws
EARTH_TIME = 57.0  # the Earth whole, before the finale blows it up
SEED_TIME = 12.0
CAMERA_TIME = 41.0
# A tuned frame must differ from the untuned one in at least this share of its pixels.
MIN_CHANGED_SHARE = 0.005


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return math.inf if mse == 0.0 else 10.0 * math.log10(255.0**2 / mse)


def changed_share(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 8))


def sandbox_frames(
    project: Path | None, times: Iterable[float], sets: Sequence[str] = ()
) -> dict[float, np.ndarray]:
    """`sandbox still` for each time: the engine on a headless context into an Offscreen."""
    ctx = headless_context()
    engine = Engine(ctx, open_project(project), overrides=list(sets))
    engine.load()
    assert not engine.problems(), engine.problems()
    target = Offscreen(ctx, SIZE)
    frames = {}
    try:
        for t in times:
            target.use()
            engine.render(t, SIZE)
            frames[t] = target.read()
    finally:
        target.release()
        engine.release()
        ctx.release()
    return frames


def player_frame(player: Path, t: float, folder: Path) -> np.ndarray:
    """The checked build's `--still` at `t`."""
    out = folder / f"player_{t}.ppm"
    run_player(player, "--still", repr(t), "--size", f"{SIZE[0]}x{SIZE[1]}", "--out", str(out))
    with Image.open(out) as image:
        assert image.format == "PPM" and image.size == SIZE
        return np.asarray(image.convert("RGB"))


def compare(player: np.ndarray, sandbox: np.ndarray, label: str, folder: Path) -> float:
    """PSNR of the pair, printed; the pair written side by side with their difference."""
    value = psnr(player, sandbox)
    print(f"{label}: PSNR {value:.2f} dB")
    difference = np.clip(np.abs(player.astype(int) - sandbox.astype(int)) * 4, 0, 255)
    side = np.concatenate([player, sandbox, difference.astype(np.uint8)], axis=1)
    Image.fromarray(side).save(folder / f"{label.replace(' ', '_')}.png")
    return value


def project_copy(folder: Path) -> Path:
    root = folder / "project"
    for name in PROJECT_FOLDERS:
        if (bundled_project_dir() / name).is_dir():
            shutil.copytree(bundled_project_dir() / name, root / name)
    return root


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, f"{path.name} no longer has {old!r}"
    path.write_text(text.replace(old, new))


@pytest.fixture(scope="module")
def bundled_frames() -> dict[float, np.ndarray]:
    return sandbox_frames(None, (*TIMES, EARTH_TIME, CAMERA_TIME))


def test_player_frames_equal_the_sandbox(size_player, shipped, bundled_frames, tmp_path):
    values = {}
    frames = shipped.frames(size_player, TIMES, tmp_path / "shipped", SIZE)
    for t in TIMES:
        frame = frames[t]
        assert frame.std() > 5.0, f"t={t}: a flat picture"
        values[t] = compare(frame, bundled_frames[t], f"t={t}", tmp_path)
    low = {t: v for t, v in values.items() if v < MIN_PSNR}
    assert not low, f"frames not identical (PSNR): {low} (side by side in {tmp_path})"


def test_checked_player_frame_equals_the_sandbox(checked_player, bundled_frames, tmp_path):
    frame = player_frame(checked_player, CHECKED_TIME, tmp_path)
    assert compare(frame, bundled_frames[CHECKED_TIME], "checked", tmp_path) >= MIN_PSNR


def test_set_bake_parameter_changes_both_alike(shipped, bundled_frames, tmp_path):
    sets = ["earth.fraction=0.6"]
    player = build_unpacked(tmp_path / "build" / "intro", sets=sets)
    tuned = shipped.frames(player, [EARTH_TIME], tmp_path / "shipped", SIZE)[EARTH_TIME]
    expected = sandbox_frames(None, [EARTH_TIME], sets)[EARTH_TIME]
    assert compare(tuned, expected, "earth.fraction=0.6", tmp_path) >= MIN_PSNR
    untuned = bundled_frames[EARTH_TIME]
    assert changed_share(tuned, untuned) > MIN_CHANGED_SHARE
    assert changed_share(expected, untuned) > MIN_CHANGED_SHARE


def test_edited_scenes_change_both_alike(shipped, bundled_frames, tmp_path):
    root = project_copy(tmp_path)
    scenes = root / "scenes"
    edit(scenes / "01_sunrise.toml", "seeds = [4, 13, 22, 29, 38, 47]", "seeds = [5, 77, 123]")
    edit(scenes / "03_deep_space.toml", "position = [5.0, 2.0, 8.0]", "position = [-6.0, 3.0, 9.0]")
    player = build_unpacked(tmp_path / "build" / "intro", project=str(root))
    expected = sandbox_frames(root, [SEED_TIME, CAMERA_TIME])
    frames = shipped.frames(player, [SEED_TIME, CAMERA_TIME], tmp_path / "shipped", SIZE)
    for label, t in (("other ship seeds", SEED_TIME), ("camera moved", CAMERA_TIME)):
        tuned = frames[t]
        assert compare(tuned, expected[t], label, tmp_path) >= MIN_PSNR
        assert changed_share(tuned, bundled_frames[t]) > MIN_CHANGED_SHARE, label
        assert changed_share(expected[t], bundled_frames[t]) > MIN_CHANGED_SHARE, label
