"""The timeline editor through the workbench, as the window's panels and keys drive it: drags
snapped to the music, each field kind, add/delete, camera keys, one undo history with the
parameters, saving on each finished edit (never mid-drag), conflicts with outside saves."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from sandbox.files.scene_edit import At
from sandbox.live.timeline_editor import EventKey, default_params
from sandbox.live.workbench import Workbench

PX_PER_S = 12.0  # a 900-pixel bar over the 75 s intro


def sunrise(wb: Workbench) -> Path:
    return wb.engine.project.scenes / "01_sunrise.toml"


def earth(wb: Workbench) -> Path:
    return wb.engine.project.scenes / "04_earth.toml"


def event_table(path: Path, index: int) -> dict:
    return tomllib.loads(path.read_text())["events"][index]


def playing_event(wb: Workbench, path: Path, index: int):
    """The event as the engine plays it (absolute times)."""
    scene = next(s for s in wb.engine.timeline.scenes if s.path == str(path))
    return scene.events[index]


def beat_times(wb: Workbench) -> list[float]:
    return [g.seconds for g in wb.engine.song.tempo_map.beat_grid(0.0, wb.engine.duration)]


def test_a_drag_moves_an_event_snapped_to_a_beat_and_is_written_once_on_release(
    scene_wb: Workbench,
):
    wb, path = scene_wb, sunrise(scene_wb)
    original = path.read_text()
    key = EventKey(path, 3)  # the fleet's lift_off, 10-16 s
    wb.events.begin_drag(key, "move", 12.0)
    for t in (12.4, 13.1, 14.3):
        wb.events.drag_to(t, PX_PER_S)
        assert path.read_text() == original, "nothing written during the drag"
    moved = playing_event(wb, path, 3)
    assert moved.start != 10.0, "the engine plays the moved event at once"
    assert min(abs(moved.start - b) for b in beat_times(wb)) < 1e-3, "snapped to a beat"
    assert moved.end - moved.start == pytest.approx(6.0, abs=1e-3), "its length kept"
    assert wb.events.session.unsaved()
    wb.events.end_drag()
    table = event_table(path, 3)
    assert table["start"] == pytest.approx(moved.start, abs=1e-4)
    assert not wb.events.session.unsaved()
    assert wb.can_undo


def test_shift_drags_freely(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.begin_drag(EventKey(path, 3), "move", 12.0)
    wb.events.drag_to(13.2345678, PX_PER_S, free=True)
    wb.events.end_drag()
    assert event_table(path, 3)["start"] == pytest.approx(11.2346)  # to 0.1 ms


def test_dragging_an_end_resizes_and_a_start_cannot_pass_the_end(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.begin_drag(EventKey(path, 3), "end", 16.0)
    wb.events.drag_to(18.0, PX_PER_S, free=True)
    wb.events.end_drag()
    assert (event_table(path, 3)["start"], event_table(path, 3)["end"]) == (10.0, 18.0)
    wb.events.begin_drag(EventKey(path, 3), "start", 10.0)
    wb.events.drag_to(30.0, PX_PER_S, free=True)
    wb.events.end_drag()
    assert event_table(path, 3)["start"] == event_table(path, 3)["end"] == 18.0


def test_an_instant_event_only_moves(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.begin_drag(EventKey(path, 2), "end", 8.0)  # start_music has no end
    wb.events.drag_to(9.0, PX_PER_S, free=True)
    wb.events.end_drag()
    assert event_table(path, 2) == {"start": 9.0, "target": "music", "action": "start_music"}


def test_a_bar_beat_event_is_dragged_in_bars_and_beats(scene_wb: Workbench):
    wb, path = scene_wb, earth(scene_wb)
    tempo = wb.engine.song.tempo_map
    start = tempo.bar_beat_to_seconds(22, 3)
    wb.events.begin_drag(EventKey(path, 3), "move", start)
    wb.events.drag_to(tempo.bar_beat_to_seconds(22, 4) + 0.05, PX_PER_S)
    wb.events.end_drag()
    table = event_table(path, 3)
    assert (table["start"], table["end"]) == ("22:4", "24:2")


def test_a_drag_back_to_where_it_began_leaves_the_file_untouched(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    original = path.read_bytes()
    wb.events.begin_drag(EventKey(path, 3), "move", 12.0)
    wb.events.drag_to(15.0, PX_PER_S)
    wb.events.drag_to(12.0, PX_PER_S)
    wb.events.end_drag()
    assert path.read_bytes() == original and not wb.can_undo


def test_a_click_selects_and_changes_nothing(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.begin_drag(EventKey(path, 1), "move", 5.0)
    wb.events.drag_to(5.0, PX_PER_S)
    wb.events.end_drag()
    assert wb.events.selected == EventKey(path, 1) and not wb.can_undo


def test_undo_and_redo_after_the_save(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    original = path.read_bytes()
    wb.events.begin_drag(EventKey(path, 3), "move", 12.0)
    wb.events.drag_to(14.0, PX_PER_S)
    wb.events.end_drag()
    moved = path.read_bytes()
    assert moved != original
    assert wb.save()  # Ctrl+S: the preset (the scene file is saved already)
    assert wb.undo() and path.read_bytes() == original, "undo writes the file back"
    assert playing_event(wb, path, 3).start == 10.0
    assert wb.redo() and path.read_bytes() == moved
    assert wb.undo() and path.read_bytes() == original


def test_timeline_and_parameter_edits_share_one_history(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    from sandbox.core.params import ParamSpec

    wb.registry.declare_all([ParamSpec("earth.fraction", "float", 0.45, 0.0, 1.0)])
    wb.set_param("earth.fraction", 0.6)
    wb.events.set_fields(EventKey(path, 0), {"easing": "linear"})
    wb.set_param("earth.fraction", 0.7)
    assert wb.undo() and wb.registry.get("earth.fraction") == 0.6
    assert wb.undo() and event_table(path, 0)["easing"] == "out_sine"
    assert wb.undo() and wb.registry.get("earth.fraction") == 0.45


def test_undo_is_refused_when_the_file_changed_outside_since(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.set_fields(EventKey(path, 0), {"end": 12.0})
    theirs = path.read_text().replace("size = 22.0", "size = 30.0")
    path.write_text(theirs)
    wb.files_changed({path})  # the watcher's report: taken (no unsaved edits)
    assert not wb.undo() and "changed since" in wb.notice
    assert path.read_text() == theirs


@pytest.mark.parametrize(
    ("index", "changes", "expect"),
    [
        (0, {"start": 1.5}, {"start": 1.5}),
        (0, {"start": "2:1"}, {"start": "2:1"}),
        (0, {"end": At(12.0)}, {"end": 12.0}),
        (2, {"end": 9.0}, {"end": 9.0}),
        (1, {"end": None}, {"end": None}),
        (3, {"target": "fleet", "params": (0.5,)}, {"params": [0.5]}),
        (0, {"params": (1.0, 2.0, 3.0)}, {"params": [1.0, 2.0, 3.0]}),
        (0, {"easing": "in_cubic"}, {"easing": "in_cubic"}),
        (0, {"easing": None}, {"easing": None}),
    ],
)
def test_each_field_kind_from_the_event_panel(scene_wb: Workbench, index, changes, expect):
    wb, path = scene_wb, sunrise(scene_wb)
    assert wb.events.set_fields(EventKey(path, index), changes)
    table = event_table(path, index)
    for key, value in expect.items():
        assert table.get(key) == value
    assert wb.undo() and (path.read_text() == (wb.engine.project.scenes / path.name).read_text())


def test_changing_the_action_fits_numbers_and_options(scene_wb: Workbench):
    wb, path = scene_wb, earth(scene_wb)
    key = EventKey(path, 0)  # fleet formation (kind = sphere, params [2, 10.5])
    assert wb.events.change_action(key, "move_to")
    table = event_table(path, 0)
    assert table["action"] == "move_to" and "kind" not in table
    start = playing_event(wb, path, 0).start
    assert table["params"] == pytest.approx(wb.engine.world(start).objects["fleet"].position)
    assert wb.events.change_action(key, "formation")
    assert event_table(path, 0)["kind"] == "grid"
    key = EventKey(path, 4)  # earth explode: no numbers
    assert wb.events.change_action(key, "fade")
    assert event_table(path, 4)["params"] == [1.0]  # the planet's opacity there
    assert wb.events.change_action(key, "explode") and "params" not in event_table(path, 4)


def test_a_bad_field_is_refused_with_path_line_and_the_file_kept(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    original = path.read_bytes()
    assert not wb.events.set_fields(EventKey(path, 0), {"start": 50.0})
    first = path.read_text().splitlines().index("[[events]]") + 1  # the first event's table
    assert f"{path}:{first + 1}: event starts at 50 s" in wb.notice
    assert path.read_bytes() == original and not wb.can_undo


def test_add_at_the_playhead_starts_from_the_current_value(scene_wb: Workbench):
    wb = scene_wb
    wb.seek(30.0)  # in the departure, where the camera orbits
    before = wb.engine.world(30.0).camera
    assert wb.handle_key("insert")
    key = wb.events.selected
    assert key is not None and key.path.name == "02_departure.toml"
    row = wb.events.row(key)
    assert (row.target, row.action, row.start) == ("camera", "move_to", 30.0)
    assert row.end > row.start
    assert row.params == pytest.approx(before.position, abs=1e-4), "no jump where it starts"
    assert wb.engine.world(30.0).camera.position == pytest.approx(before.position, abs=1e-4)
    assert wb.handle_key("delete") and wb.events.selected is None
    assert wb.events.row(key) is None
    assert wb.undo() and wb.events.row(key) is not None
    assert wb.undo() and wb.events.row(key) is None


def test_added_events_take_the_selected_target(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.select(EventKey(path, 3))  # the fleet's lift_off
    wb.seek(17.0)
    assert wb.events.add_at_playhead()
    row = wb.events.row(wb.events.selected)
    assert (row.target, row.action) == ("fleet", "lift_off")


def test_the_camera_key_puts_the_scripted_camera_where_the_free_camera_is(scene_wb: Workbench):
    wb = scene_wb
    t = 47.0  # deep space
    wb.seek(t)
    assert not wb.events.camera_key() and "free camera" in wb.notice
    wb.orbit(80.0, -30.0)  # take over, and turn away from the scripted view
    free = wb.camera_override()
    assert wb.handle_key("k")
    scripted = wb.engine.world(t).camera
    assert scripted.position == pytest.approx(free.position, abs=1e-3)
    assert scripted.target == pytest.approx(free.target, abs=1e-3)
    # Both events in one undo step; again at the same time updates them (no new events).
    count = len(wb.events.rows())
    wb.orbit(-40.0, 10.0)
    assert wb.events.camera_key() and len(wb.events.rows()) == count
    position = lambda: wb.engine.world(t).camera.position  # noqa: E731
    assert position() == pytest.approx(wb.camera_override().position, abs=1e-3)
    assert wb.undo() and position() == pytest.approx(free.position, abs=1e-3)
    assert wb.undo() and position() != pytest.approx(free.position, abs=1e-3)
    assert len(wb.events.rows()) < count


def test_a_camera_key_after_another_starts_where_it_ended(scene_wb: Workbench):
    wb = scene_wb
    wb.seek(3.0)
    wb.orbit(30.0, 0.0)
    wb.events.camera_key()
    wb.seek(6.0)
    wb.orbit(30.0, 0.0)
    wb.events.camera_key()
    keys = [r for r in wb.events.rows() if r.action == "move_to" and r.target == "camera"]
    assert [(r.start, r.end) for r in keys if r.scene == "sunrise"] == [(0.0, 3.0), (3.0, 6.0)]


def test_a_conflict_mid_drag_keeps_both_versions(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    original = path.read_text()
    wb.events.begin_drag(EventKey(path, 3), "move", 12.0)
    wb.events.drag_to(14.0, PX_PER_S)
    mine = wb.events.session.text(path)
    theirs = original.replace("size = 22.0", "size = 30.0")
    path.write_text(theirs)  # saved in the person's editor meanwhile
    wb.files_changed({path})
    assert "changed on disk while you had unsaved edits" in wb.notice
    assert playing_event(wb, path, 3).start != 10.0, "the picture still shows mine"
    wb.events.end_drag()  # the release: held back, nothing overwritten
    assert path.read_text() == theirs
    assert not wb.events.set_fields(EventKey(path, 0), {"end": 5.0})  # held until resolved
    assert wb.events.resolve(path, keep_mine=False)
    assert path.read_text() == theirs and playing_event(wb, path, 3).start == 10.0
    kept = path.with_name("01_sunrise.conflict.toml")
    assert kept.read_text() == mine and "kept as scenes/01_sunrise.conflict.toml" in wb.notice
    assert len(wb.engine.timeline.scenes) == 4  # the kept copy is not a scene


def test_keep_mine_writes_mine_and_keeps_theirs_beside(scene_wb: Workbench):
    wb, path = scene_wb, sunrise(scene_wb)
    wb.events.begin_drag(EventKey(path, 3), "move", 12.0)
    wb.events.drag_to(14.0, PX_PER_S)
    mine = wb.events.session.text(path)
    theirs = path.read_text().replace("size = 22.0", "size = 30.0")
    path.write_text(theirs)
    wb.files_changed({path})
    wb.events.end_drag()
    assert wb.events.resolve(path, keep_mine=True)
    assert path.read_text() == mine
    assert path.with_name("01_sunrise.conflict.toml").read_text() == theirs
    assert wb.undo() and "size = 22.0" in path.read_text(), "the drag's undo step survived"


def test_lanes_never_overlap_and_cover_every_event(scene_wb: Workbench):
    layout = scene_wb.events.layout(PX_PER_S, 9.0)
    assert layout.targets[:3] == ("camera", "sun", "music")
    assert len(layout.bars) == len(scene_wb.events.rows()) == 43  # 26 events, 17 keys
    placed: dict[tuple[int, int], list[tuple[float, float]]] = {}
    for bar in layout.bars:
        left = bar.row.start * PX_PER_S
        right = max(bar.row.end * PX_PER_S, left + 9.0)
        for other in placed.setdefault((bar.lane, bar.level), []):
            assert right <= other[0] or left >= other[1], bar.row.ref
        placed[(bar.lane, bar.level)].append((left, right))
        assert layout.targets[bar.lane] == bar.row.target


def test_snapping(scene_wb: Workbench):
    editor = scene_wb.events
    beats = beat_times(scene_wb)
    assert editor.snap(beats[20] + 0.1, PX_PER_S) == beats[20]
    bars = [g.seconds for g in scene_wb.engine.song.tempo_map.beat_grid(0, 75) if g.is_bar_start]
    assert editor.snap(bars[5] + 0.2, 1.0) == bars[5], "zoomed out: bars"
    assert editor.snap(12.345, PX_PER_S, free=True) == 12.345


def test_default_numbers_for_a_new_event():
    from sandbox.timeline.actions import ACTIONS

    assert default_params(ACTIONS["move_to"], (1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)
    assert default_params(ACTIONS["fov_to"], 45.0) == (45.0,)
    assert default_params(ACTIONS["fov_to"], None) == (1.0,)  # in its range
    assert default_params(ACTIONS["lift_off"], None) == ()  # stagger has a default
    assert default_params(ACTIONS["follow_path"], (1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)
