"""The panel's key button and an animated slider in the real window under Xvfb: a click keys
the exposure at the playhead (in the scene file at once), a drag of its slider moves that key's
value (written on release; the picture brightens), Ctrl+Z takes each step back to the bytes."""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from test_layout import drag, move, xdotool

from tests.e2e.conftest import set_preset_values
from tests.keys_support import without_keys

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

AT = 12.0
PARAM = "grade.exposure"


def exposure_keys(path: Path) -> list[tuple[float, list[float]]]:
    events = tomllib.loads(path.read_text()).get("events", [])
    return [(e["start"], e["params"]) for e in events if e["target"] == f"param:{PARAM}"]


def wait_for_file(path: Path, changed_from: bytes, timeout: float = 30) -> bytes:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        data = path.read_bytes()
        if data != changed_from:
            return data
        time.sleep(0.1)
    pytest.fail(f"{path.name} was not written")


def click(app, rect: list[int]) -> None:
    x, y, w, h = rect
    move(app, x + w / 2, y + h / 2)
    app.frames_later(2)
    xdotool(app, "mousedown", "1")  # down and up in different frames: ImGui sees a click
    app.frames_later(2)
    xdotool(app, "mouseup", "1")
    app.frames_later(2)


def view_of(app, path: Path) -> np.ndarray:
    """The intro's picture, with the mouse away from it (a tooltip would cover it)."""
    move(app, 700, 650)  # over the console
    app.frames_later(3)
    shot = app.screenshot(path)
    vx, vy, vw, vh = app.status()["view"]
    return shot[vy : vy + vh, vx : vx + vw].astype(float)


def test_key_button_and_animated_slider_in_the_window(launch, small_intro, tmp_path):
    without_keys(small_intro, PARAM)  # the bundled intro animates it: start from none
    scene = small_intro / "scenes" / "01_sunrise.toml"
    original = scene.read_bytes()
    set_preset_values(small_intro, {"shadows.strength": 0.0})  # quicker frames; not under test
    env = {"SANDBOX_TIME": f"{AT}", "XDG_CONFIG_HOME": str(tmp_path / "config")}
    app = launch(small_intro, env=env)
    app.wait_for(lambda s: "group:grade" in s.get("key_widgets", {}), 120, "the panel")
    app.frames_later(2)
    click(app, app.status()["key_widgets"]["group:grade"])
    app.wait_for(lambda s: f"key:{PARAM}" in s["key_widgets"], 60, "the key button")
    for _ in range(20):  # scroll the panel until the exposure row is in sight
        app.frames_later(2)
        widgets = app.status()["key_widgets"]
        if widgets[f"key:{PARAM}"][2] and widgets[PARAM][2]:
            break
        x, y, w, h = widgets["filter"]
        move(app, x + w / 2, y + 40)
        xdotool(app, "click", "5")
    app.frames_later(3)
    before = view_of(app, tmp_path / "before.png")

    # The key button: a key of the tuned value at the playhead, written at once.
    click(app, app.status()["key_widgets"][f"key:{PARAM}"])
    keyed = wait_for_file(scene, original)
    ((t, value),) = exposure_keys(scene)
    assert t == AT
    status = app.wait_for(lambda s: PARAM in s["animated"] and not s["scenes_unsaved"], 20, "key")
    assert not status["problems"], status["problems"]
    assert keyed.startswith(original.rstrip(b"\n")), "a key table added; the rest as it was"

    # A drag of the animated slider to the right: the key at the playhead gets the new value,
    # written once on release; the picture brightens.
    x, y, w, h = app.status()["key_widgets"][PARAM]
    drag(app, (x + w * 0.3, y + h / 2), (x + w * 0.95, y + h / 2))
    dragged = wait_for_file(scene, keyed)
    ((t2, value2),) = exposure_keys(scene)
    assert t2 == AT and value2[0] > value[0] + 0.5, (value, value2)
    app.wait_for(lambda s: not s["scenes_unsaved"], 20, "the save")
    app.frames_later(3)
    after = view_of(app, tmp_path / "after.png")
    assert after.mean() > before.mean() + 5, (before.mean(), after.mean())

    # Ctrl+Z twice: the drag, then the key, each one step back to the bytes before it.
    app.key("ctrl+z")
    assert wait_for_file(scene, dragged) == keyed
    app.key("ctrl+z")
    wait_for_file(scene, keyed)
    assert scene.read_bytes() == original
    status = app.wait_for(lambda s: PARAM not in s["animated"], 20, "the undo")
    app.frames_later(3)
    undone = view_of(app, tmp_path / "undone.png")
    assert np.abs(undone - before).mean() < 0.5
