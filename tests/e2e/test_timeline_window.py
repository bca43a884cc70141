"""The timeline editor in the real window under Xvfb: an event bar dragged with xdotool moves
the event — in the scene file (snapped to a beat, comments and the rest of the file as they
were), in the screenshot (the bar and the picture) — and Ctrl+Z puts the file back; Insert,
Delete and K (the camera key) reach the scene file too."""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from test_layout import drag, move, xdotool

from sandbox.audio.midi import load_midi
from sandbox.core.project import MUSIC_FILE
from sandbox.live.ui.timeline_panel import CHANNEL_COLOURS

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

START = 12.0  # the sun's move_to (0-11 s) is over: moved later, the sun is elsewhere at 12 s
EVENT = "sunrise:1"
SHIFT_S = 3.6  # not half-way between two bars or beats: one nearest of each


def bar_colour_share(shot: np.ndarray, x: float, y: float, w: float, h: float) -> float:
    abgr = CHANNEL_COLOURS["position"]
    colour = np.array([abgr & 0xFF, (abgr >> 8) & 0xFF, (abgr >> 16) & 0xFF])
    patch = shot[round(y) + 2 : round(y + h) - 2, round(x) + 2 : round(x + w) - 2].astype(int)
    return float(np.mean(np.abs(patch - colour).max(axis=-1) <= 3))


def wait_for_file(path: Path, changed_from: bytes, timeout: float) -> bytes:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        data = path.read_bytes()
        if data != changed_from:
            return data
        time.sleep(0.1)
    pytest.fail(f"{path.name} was not written")


def test_dragging_an_event_bar_moves_the_event_in_the_file_and_on_screen(
    launch, small_intro, tmp_path
):
    scene_file = small_intro / "scenes" / "01_sunrise.toml"
    original = scene_file.read_bytes()
    env = {"SANDBOX_TIME": f"{START}", "XDG_CONFIG_HOME": str(tmp_path / "config")}
    app = launch(small_intro, env=env)
    status = app.wait_for(
        lambda s: s["frames"] >= 3 and EVENT in s.get("event_bars", {}), 90, "the event bars"
    )
    app.frames_later()
    x, y, w, h = app.status()["event_bars"][EVENT]
    vx, vy, vw, vh = status["view"]
    before = app.screenshot(tmp_path / "before.png")
    assert bar_colour_share(before, x, y, w, h) > 0.5, "the sun's move_to bar is on screen"
    px_per_s = w / 11.0

    # Drag the bar's middle SHIFT_S seconds to the right, a few frames per step.
    grab = (x + w / 2, y + h / 2)
    move(app, *grab)
    app.frames_later(2)
    xdotool(app, "mousedown", "1")
    app.frames_later(2)
    for step in range(1, 7):
        move(app, grab[0] + SHIFT_S * px_per_s * step / 6, grab[1])
        app.frames_later(1)
    assert scene_file.read_bytes() == original, "nothing is written during the drag"
    xdotool(app, "mouseup", "1")
    written = wait_for_file(scene_file, original, 20)
    status = app.wait_for(
        lambda s: s["selected_event"] == EVENT and not s["scenes_unsaved"], 20, "the save"
    )
    assert not any("01_sunrise" in p for p in status["problems"])

    # The file: the event's start and end moved by about SHIFT_S, onto the beat or the bar of
    # the music nearest to it (bars where beats are too close on screen); every other byte of
    # the file as it was.
    event = tomllib.loads(written.decode())["events"][0]
    tempo = load_midi(small_intro / "music" / MUSIC_FILE).tempo_map
    grid = tempo.beat_grid(0.0, 20.0)
    nearest = {
        min((g.seconds for g in lines), key=lambda t: abs(t - SHIFT_S))
        for lines in (grid, [g for g in grid if g.is_bar_start])
    }
    assert any(event["start"] == pytest.approx(t, abs=1e-3) for t in nearest), nearest
    assert event["end"] == pytest.approx(event["start"] + 11.0, abs=1e-3)
    old_lines, new_lines = original.decode().splitlines(), written.decode().splitlines()
    changed = [i for i, (a, b) in enumerate(zip(old_lines, new_lines, strict=True)) if a != b]
    assert [old_lines[i].split(" =")[0] for i in changed] == ["start", "end"]

    # The screen: the bar now starts SHIFT_S later, and the picture at 12 s changed.
    app.frames_later(2)
    nx, ny, nw, nh = app.status()["event_bars"][EVENT]
    assert nx - x == pytest.approx(event["start"] * px_per_s, abs=2)
    after = app.screenshot(tmp_path / "after.png")
    assert bar_colour_share(after, nx, ny, nw, nh) > 0.5
    assert bar_colour_share(after, x, y, nx - x, h) < 0.2, "the bar left its old place"
    view_before = before[vy : vy + vh, vx : vx + vw].astype(int)
    view_after = after[vy : vy + vh, vx : vx + vw].astype(int)
    assert np.abs(view_after - view_before).mean() > 2.0, "the picture shows the moved sun"

    # Ctrl+Z: the file back byte for byte, and the picture with it.
    app.key("ctrl+z")
    wait_for_file(scene_file, written, 20)
    assert scene_file.read_bytes() == original
    app.wait_for(lambda s: "undid" in s["notice"] and not s["scenes_unsaved"], 20, "the undo")
    app.frames_later(2)
    undone = app.screenshot(tmp_path / "undone.png")[vy : vy + vh, vx : vx + vw].astype(int)
    assert np.abs(undone - view_before).mean() < 0.5

    # Keys: Insert adds an event at the playhead (on the selected event's target), Delete
    # deletes it again; each is written at once.
    app.key("Insert")
    added = tomllib.loads(wait_for_file(scene_file, original, 20).decode())["events"][-1]
    assert (added["target"], added["action"], added["start"]) == ("sun", "move_to", START)
    with_added = scene_file.read_bytes()
    app.key("Delete")
    wait_for_file(scene_file, with_added, 20)
    assert scene_file.read_bytes() == original

    # K: orbit the free camera on the picture, then key it: the scripted camera's move_to and
    # look_at end at the playhead with the free camera's view.
    centre = (vx + vw / 2, vy + vh / 2)
    move(app, *centre)
    app.frames_later(3)  # ImGui has seen the mouse leave the panels before the press
    drag(app, centre, (centre[0] + 120, centre[1] + 30))
    app.wait_for(lambda s: s["free_camera"], 20, "the free camera")
    app.key("k")
    keyed = tomllib.loads(wait_for_file(scene_file, original, 20).decode())["events"]
    camera = [(e["action"], e.get("end")) for e in keyed if e["target"] == "camera"]
    assert ("move_to", START) in camera and ("look_at", START) in camera, camera
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
