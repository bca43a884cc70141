"""The timeline editor's panels drawn for real (ImGui through our renderer, headless EGL) over a
real engine: the bars are where the events are, a mouse drag on a bar moves the event (file and
picture), the Event panel edits every action's fields, the conflict question; and the two panel
habits: a notice never moves the Parameters list, Ctrl+click on a slider types a value."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from types import SimpleNamespace

import numpy as np
import pytest
from imgui_bundle import imgui
from test_imgui_renderer import Frames

from sandbox.core.project import bundled_project_dir, new_project
from sandbox.engine.engine import Engine
from sandbox.files.scene_session import SceneSession
from sandbox.gl.offscreen import Offscreen
from sandbox.live.clock import Clock
from sandbox.live.timeline_editor import EventKey
from sandbox.live.ui.imgui_input import ImGuiInput
from sandbox.live.ui.params_panel import ParamsPanel
from sandbox.live.ui.timeline_panel import CHANNEL_COLOURS, EventPanel
from sandbox.live.ui.transport import TransportPanel
from sandbox.live.workbench import Workbench
from sandbox.timeline.actions import ACTIONS

pytestmark = pytest.mark.gl

PANEL = (960, 360)
PICTURE = (160, 90)
PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")
SMALL = [f"{name}.resolution=64" for name in PASSES]


@pytest.fixture(scope="module")
def engine(gl_session_context, tmp_path_factory) -> Iterator[Engine]:
    project = new_project(tmp_path_factory.mktemp("timeline") / "intro")
    made = Engine(gl_session_context, project, overrides=SMALL)
    made.load()
    yield made
    made.release()


@pytest.fixture
def wb(engine: Engine, ctx) -> Workbench:
    """A workbench over the module's engine, its scene files as bundled again."""
    for path in sorted((bundled_project_dir() / "scenes").glob("*.toml")):
        shutil.copyfile(path, engine.project.scenes / path.name)
    for path in engine.project.scenes.glob("*.conflict.toml"):
        path.unlink()
    engine.scene_session = SceneSession(engine.project.scenes)  # nothing of the last test's
    engine.load_scenes()
    return Workbench(engine, Clock(engine.duration))


@pytest.fixture
def frames(ctx) -> Iterator[Frames]:
    made = Frames(ctx, PANEL)
    yield made
    made.release()


def transport(wb: Workbench, panel: TransportPanel):
    def build() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(*PANEL))
        panel.draw(wb, wb.engine.song)

    return build


def rgb(abgr: int) -> tuple[int, int, int]:
    return (abgr & 0xFF, (abgr >> 8) & 0xFF, (abgr >> 16) & 0xFF)


def colour_share(pixels: np.ndarray, rect, colour: tuple[int, int, int]) -> float:
    x, y, w, h = (round(v) for v in rect)
    patch = pixels[y + 2 : y + h - 2, x + 2 : x + w - 2].astype(int)
    return float(np.mean(np.abs(patch - colour).max(axis=-1) <= 2))


def picture(engine: Engine, t: float) -> np.ndarray:
    target = Offscreen(engine.ctx, PICTURE, samples=1)
    target.use()
    engine.render(t, PICTURE)
    pixels = target.read()
    target.release()
    return pixels


def test_bars_are_drawn_where_the_events_are(wb: Workbench, frames: Frames):
    panel = TransportPanel()
    frames.draw(transport(wb, panel))
    pixels = frames.draw(transport(wb, panel))
    drawn = wb.events.drawn
    assert "sunrise:1" in drawn and "sunrise:2" in drawn
    sun = drawn["sunrise:1"]  # sun move_to, 0-11 s: the position colour
    assert colour_share(pixels, sun, rgb(CHANNEL_COLOURS["position"])) > 0.5
    look = drawn["sunrise:5"]  # camera look_at, 13-20 s
    assert colour_share(pixels, look, rgb(CHANNEL_COLOURS["target"])) > 0.5
    # The scale is the scrub bar's: 11 s of a 75 s intro, 20 s ends where 13 s + 7 s does.
    width_per_s = sun[2] / 11.0
    assert look[0] - sun[0] == pytest.approx(13 * width_per_s, abs=1.5)
    assert look[2] == pytest.approx(7 * width_per_s, abs=1.5)


def drag(frames: Frames, build, start: tuple[float, float], end: tuple[float, float]) -> None:
    """Mouse down at `start`, a few frames of moving, release at `end` (ImGui's own input)."""
    io = imgui.get_io()
    io.add_mouse_pos_event(*start)
    frames.draw(build)
    io.add_mouse_button_event(0, True)
    frames.draw(build)
    for step in range(1, 6):
        x = start[0] + (end[0] - start[0]) * step / 5
        io.add_mouse_pos_event(x, end[1])
        frames.draw(build)
    io.add_mouse_button_event(0, False)
    frames.draw(build)
    frames.draw(build)


def test_a_mouse_drag_on_a_bar_moves_the_event_in_the_file_and_the_picture(
    wb: Workbench, frames: Frames
):
    engine = wb.engine
    path = engine.project.scenes / "01_sunrise.toml"
    original = path.read_text()
    before = picture(engine, 12.0)  # the fleet half-way up (lift_off 10-16 s)
    panel = TransportPanel()
    build = transport(wb, panel)
    frames.draw(build)
    x, y, w, h = wb.events.drawn["sunrise:4"]
    px_per_s = w / 6.0
    drag(frames, build, (x + w / 2, y + h / 2), (x + w / 2 + 3.0 * px_per_s, y + h / 2))
    assert wb.events.selected == EventKey(path, 3)
    row = wb.events.row(wb.events.selected)
    assert row.start == pytest.approx(13.0, abs=0.4), "moved ~3 s, snapped to a beat"
    assert row.end - row.start == pytest.approx(6.0, abs=1e-3)
    assert path.read_text() != original and f"start = {row.start_text}" in path.read_text()
    moved = wb.events.drawn["sunrise:4"]
    assert moved[0] == pytest.approx(x + (row.start - 10.0) * px_per_s, abs=1.5)
    after = picture(engine, 12.0)
    assert np.abs(after.astype(int) - before).mean() > 0.5, "the picture shows the move at once"
    assert wb.undo() and path.read_text() == original
    assert np.array_equal(picture(engine, 12.0), before)


def test_dragging_an_end_of_a_bar_resizes_it(wb: Workbench, frames: Frames):
    panel = TransportPanel()
    build = transport(wb, panel)
    frames.draw(build)
    x, y, w, h = wb.events.drawn["sunrise:1"]  # sun move_to 0-11 s
    px_per_s = w / 11.0
    drag(frames, build, (x + w - 2, y + h / 2), (x + w - 2 + 2.0 * px_per_s, y + h / 2))
    row = wb.events.row(EventKey(wb.engine.project.scenes / "01_sunrise.toml", 0))
    assert row.start == 0.0 and row.end == pytest.approx(13.0, abs=0.4)


def test_the_event_panel_draws_every_action_and_edits_through_combos(wb: Workbench, frames: Frames):
    panel = EventPanel()

    def build() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(*PANEL))
        panel.draw(wb)

    frames.draw(build)  # nothing selected: the hint
    shown = set()
    for row in wb.events.rows():
        wb.events.select(EventKey(row.path, row.index))
        frames.draw(build)
        shown.add(row.action)
    assert {"follow_path", "formation", "launch", "start_music", "explode"} <= shown
    # Every action on one event, through the editor's action change (the combo's call).
    key = EventKey(wb.engine.project.scenes / "01_sunrise.toml", 3)  # fleet lift_off
    wb.events.select(key)
    for name in ("move_to", "rotate_to", "formation", "follow_path", "fade", "scale_to"):
        assert wb.events.change_action(key, name), (name, wb.notice)
        frames.draw(build)
        assert wb.events.row(key).action == name
    assert ACTIONS["follow_path"].params.repeat == 3


def test_the_conflict_question_is_asked(wb: Workbench, frames: Frames):
    path = wb.engine.project.scenes / "01_sunrise.toml"
    wb.events.begin_drag(EventKey(path, 3), "move", 12.0)
    wb.events.drag_to(14.0, 12.0)
    path.write_text(path.read_text().replace("size = 22.0", "size = 30.0"))
    wb.files_changed({path})
    panel, lanes = EventPanel(), TransportPanel()
    seen = []

    def build() -> None:
        transport(wb, lanes)()  # with its "not saved" line
        panel.draw(wb)
        seen.append(imgui.is_popup_open("Scene file changed on disk"))

    frames.draw(build)
    frames.draw(build)
    assert seen[-1]
    assert wb.events.resolve(path, keep_mine=True)
    frames.draw(build)
    assert not wb.events.session.conflicts


def test_a_notice_never_moves_the_parameters_list(wb: Workbench, frames: Frames):
    panel = ParamsPanel()
    tops = []

    def build() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(300, 300))
        imgui.begin("Parameters")
        panel._preset_bar(wb, False)
        tops.append(imgui.get_cursor_pos_y())
        imgui.end()

    for notice in ("", "saved presets/default.toml", "x " * 400, "two\nlines\nand a third"):
        wb.notice = notice
        frames.draw(build)
    assert len(set(tops)) == 1, tops


class _Keys:
    ACTION_PRESS, ACTION_RELEASE = "press", "release"
    LEFT_CTRL = "lctrl"


def fake_window() -> SimpleNamespace:
    return SimpleNamespace(
        keys=_Keys, mouse=SimpleNamespace(left=1, right=2, middle=3), _window=None
    )


def mods(ctrl: bool = False) -> SimpleNamespace:
    return SimpleNamespace(ctrl=ctrl, shift=False, alt=False)


@pytest.mark.parametrize("how", ["ctrl key", "click modifiers", "plain click"])
def test_ctrl_click_on_a_slider_types_a_value(frames: Frames, how: str):
    """X11 reports the modifiers held *before* a key event, so pressing Ctrl alone used to tell
    ImGui "Ctrl up" and the click after it was a plain click."""
    events = ImGuiInput(fake_window())
    typing = []

    def build() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(300, 100))
        imgui.begin("w")
        imgui.set_cursor_pos(imgui.ImVec2(10, 30))
        imgui.set_next_item_width(200)
        imgui.slider_float("value", 0.5, 0.0, 1.0)
        imgui.end()
        typing.append(imgui.get_io().want_text_input)

    frames.draw(build)
    events.mouse_position(60, 38)
    frames.draw(build)
    if how == "ctrl key":
        events.key(_Keys.LEFT_CTRL, _Keys.ACTION_PRESS, mods(ctrl=False))
    events.mouse_button(1, True, mods(ctrl=how == "click modifiers") if how != "ctrl key" else None)
    frames.draw(build)
    events.mouse_button(1, False)
    frames.draw(build)
    frames.draw(build)
    assert typing[-1] == (how != "plain click")
