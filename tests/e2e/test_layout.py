"""The docked layout end to end under Xvfb, at the default 1280x720 window.

The sky shader is painted magenta before the start, so the intro's pixels can be told from the
panels' in a screenshot of the real window. The app reports where it put the view in its status
file (`view`: x, y, width, height); the screenshots say whether that is where the picture is.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sandbox.audio.midi import load_midi
from sandbox.core.project import MUSIC_FILE
from sandbox.files.scenes import load_scenes
from tests.e2e.conftest import set_preset_values
from tests.e2e.test_live_window import paint_sky

pytestmark = pytest.mark.e2e

WINDOW = (1280, 720)
SKY = Path("shaders/objects/sky.frag")
TEXT = (255, 255, 255)  # ImGui's default text colour


def magenta(pixels: np.ndarray) -> np.ndarray:
    r, g, b = (pixels[..., i].astype(int) for i in range(3))
    return (r > 200) & (g < 60) & (b > 200)


def bounding_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1] + 1 - cols[0]), int(rows[-1] + 1 - rows[0])


@pytest.fixture
def magenta_intro(small_intro: Path) -> tuple[Path, float]:
    """The small intro with a magenta sky out to the view's edges, and a time in its
    deep-space scene. The post chain still runs; only the grade's vignette, which darkens the
    edges out of `magenta()`, is tuned away (the test is about where the picture goes)."""
    sky = small_intro / SKY
    sky.write_text(paint_sky(sky.read_text(), "1.0, 0.0, 1.0"))
    set_preset_values(small_intro, {"grade.vignette": 0.0})
    tempo = load_midi(small_intro / "music" / MUSIC_FILE).tempo_map  # scenes may use bar:beat
    scenes = load_scenes(small_intro / "scenes", tempo.bar_beat_to_seconds).scenes
    deep_space = scenes[len(scenes) // 2]
    return small_intro, (deep_space.start + deep_space.end) / 2


def start(launch, project: Path, at: float, config: Path):
    app = launch(project, env={"SANDBOX_TIME": f"{at:.3f}", "XDG_CONFIG_HOME": str(config)})
    app.wait_for(lambda s: s["frames"] >= 3 and s.get("view"), 90, "the first frames")
    app.frames_later()
    return app


def xdotool(app, *args: str) -> None:
    subprocess.run(["xdotool", *args], env=app.env, check=True, timeout=10)


def move(app, x: float, y: float) -> None:
    xdotool(app, "mousemove", "--window", app.window(), str(round(x)), str(round(y)))


def drag(app, start: tuple[float, float], end: tuple[float, float], steps: int = 6) -> None:
    """Left-drag in window coordinates, a few frames per step (ImGui sees every stage)."""
    move(app, *start)
    app.frames_later(2)
    xdotool(app, "mousedown", "1")
    app.frames_later(2)
    for step in range(1, steps + 1):
        move(app, *(a + (b - a) * step / steps for a, b in zip(start, end, strict=True)))
        app.frames_later(1)
    xdotool(app, "mouseup", "1")
    app.frames_later(2)


def test_the_intro_has_half_the_window_and_never_goes_under_a_panel(
    launch, magenta_intro, tmp_path
):
    project, at = magenta_intro
    app = start(launch, project, at, tmp_path / "config")
    x, y, width, height = app.status()["view"]
    shot = app.screenshot(tmp_path / "docked.png")
    assert shot.shape[:2] == WINDOW[::-1]
    picture = magenta(shot)
    assert bounding_box(picture) == pytest.approx((x, y, width, height), abs=2)
    share = width * height / (WINDOW[0] * WINDOW[1])
    assert share >= 0.5, f"the view has {share:.0%} of the window"
    assert width / height == pytest.approx(16 / 9, abs=0.01), "letterboxed at the intro's aspect"
    assert picture[y : y + height, x : x + width].mean() > 0.5, "the view shows the picture"
    outside = picture.copy()
    outside[y : y + height, x : x + width] = False
    assert not outside.any(), "no part of the intro outside the view"
    # The panels are drawn with text from the dynamic font atlas: glyph pixels beside the view.
    right_column = shot[:, x + width + 4 :]
    assert np.all(right_column == TEXT, axis=-1).sum() > 500
    # F12 saves the intro as rendered: the view's size, none of the panels.
    app.key("F12")
    app.wait_for(lambda s: "screenshot" in s["notice"], 10, "F12 screenshot")
    (saved,) = (project / "screenshots").glob("*.png")
    image = np.asarray(Image.open(saved).convert("RGB"))
    assert image.shape[:2] == (height, width)
    assert magenta(image).mean() > 0.5

    app.key("F1")  # the panels go, the view takes the whole (16:9) window
    status = app.wait_for(lambda s: not s["panel"], 10, "F1 to hide the panels")
    assert status["view"] == [0, 0, *WINDOW]
    app.frames_later()
    alone = magenta(app.screenshot(tmp_path / "alone.png"))
    assert bounding_box(alone) == (0, 0, *WINDOW)
    assert alone.mean() > 0.5
    app.key("F1")
    status = app.wait_for(lambda s: s["panel"], 10, "F1 to show the panels again")
    assert status["view"] == [x, y, width, height]


def test_orbit_and_zoom_act_on_the_view_only(launch, magenta_intro, tmp_path):
    project, at = magenta_intro
    app = start(launch, project, at, tmp_path / "config")
    x, y, width, height = app.status()["view"]
    below_view = (x + width * 0.75, y + height + 60)  # the bottom row of panels
    drag(app, below_view, (below_view[0] + 120, below_view[1] - 20))
    move(app, x + width + 100, 200)  # the right column
    xdotool(app, "click", "4")
    app.frames_later(3)
    assert not app.status()["free_camera"], "a drag or wheel over a panel left the camera"
    drag(app, (x + width / 2, y + height / 2), (x + width / 2 + 120, y + height / 2 + 30))
    app.wait_for(lambda s: s["free_camera"], 10, "a drag over the view to orbit")


def test_the_layout_persists_in_the_config_folder(launch, magenta_intro, tmp_path):
    project, at = magenta_intro
    config = tmp_path / "config"
    app = start(launch, project, at, config)
    x, y, width, height = app.status()["view"]
    # Widen the right column: drag the splitter between the view and it 150 px to the left.
    splitter = (x + width + 1, y + height / 2)
    drag(app, splitter, (splitter[0] - 150, splitter[1]))
    moved = app.wait_for(lambda s: s["view"][2] < width - 100, 10, "the view to narrow")["view"]
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
    layout = config / "intro-sandbox" / "imgui.ini"
    assert "[Docking]" in layout.read_text()
    assert not list(project.rglob("imgui.ini")), "the layout is the person's, not the intro's"

    again = start(launch, project, at, config)
    assert again.status()["view"] == moved


def test_a_panel_dragged_by_its_tab_docks_on_the_left(launch, magenta_intro, tmp_path):
    project, at = magenta_intro
    app = start(launch, project, at, tmp_path / "config")
    x, y, width, height = app.status()["view"]
    assert x <= 1, "the default layout has nothing on the left"
    console_tab = (x + width * 0.65 + 35, y + height + 11)  # the bottom row's right node
    drag(app, console_tab, (12, WINDOW[1] / 2), steps=10)  # onto the dock space's left target
    app.wait_for(lambda s: s["view"][0] > 100, 10, "a column on the left")
    # The dock preview shows the column while the button is still down: the layout is settled
    # once frames were drawn after the release (seconds apart on a busy machine).
    docked = app.frames_later(3)["view"]
    assert docked[0] > 100, "the column stayed once the panel was dropped"
    assert docked[0] + docked[2] <= x + width + 1, "the view keeps to the free area"
    shot = app.screenshot(tmp_path / "left.png")
    picture = magenta(shot)
    assert not picture[:, : docked[0]].any(), "nothing of the intro under the new left column"
