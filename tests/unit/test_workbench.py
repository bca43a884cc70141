"""The command layer: transport, parameters, undo/redo, presets, recovery file, free camera."""

from __future__ import annotations

import math
import os
import random
from pathlib import Path

import pytest

from sandbox.core.errors import Problem, SandboxError
from sandbox.core.params import ParamSpec, Registry
from sandbox.core.project import Project
from sandbox.files.presets import Preset, apply_preset, load_preset, save_preset
from sandbox.files.scene_session import SceneSession
from sandbox.live.clock import Clock
from sandbox.live.workbench import PREVIEW_SCALES, Workbench, preview_size
from sandbox.timeline.model import Scene
from sandbox.timeline.state import CameraState


class FakeTimeline:
    def __init__(self, scenes: list[Scene]):
        self.scenes = tuple(scenes)


class FakeWorld:
    def __init__(self, camera: CameraState):
        self.camera = camera


class FakeEngine:
    """The engine's preset handling without GL (mirrors Engine.save_preset/load_preset)."""

    def __init__(self, root: Path):
        self.project = Project(root)
        self.scene_session = SceneSession(self.project.scenes)
        self.registry = Registry()
        self.registry.declare_all(
            [
                ParamSpec("earth.fraction", "float", 0.45, 0.0, 1.0, kind="bake"),
                ParamSpec("earth.octaves", "int", 4, 1, 8, kind="bake"),
                ParamSpec("earth.sea", "color", (0.1, 0.2, 0.5), 0.0, 1.0),
                ParamSpec("ships.seed", "int", 7, 0, 1000),
                ParamSpec("mars.seed", "int", 3, 0, 1000),
            ]
        )
        self.preset = Preset()
        self.preset_path = self.project.default_preset
        self.timeline = FakeTimeline(
            [Scene("sunrise", 0.0, 20.0), Scene("lift-off", 20.0, 45.0), Scene("earth", 45.0, 75.0)]
        )
        self.camera = CameraState((0.0, 0.0, 10.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 50.0)
        self.reloads = 0

    @property
    def duration(self) -> float:
        return self.timeline.scenes[-1].end

    def world(self, t: float) -> FakeWorld:
        return FakeWorld(self.camera)

    def save_preset(self, path: Path | None = None) -> Path:
        target = path or self.preset_path
        save_preset(target, self.registry, self.preset.unknown)
        self.preset = load_preset(target, self.registry)
        self.preset_path = target
        return target

    def load_preset(self, path: Path) -> None:
        preset = load_preset(path, self.registry)
        apply_preset(preset, self.registry)
        self.preset = preset
        self.preset_path = path

    def reload_everything(self) -> None:
        self.reloads += 1

    def problems(self) -> list[Problem]:
        return []


class FakeTime:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def now() -> FakeTime:
    return FakeTime()


@pytest.fixture
def wb(tmp_path: Path, now: FakeTime) -> Workbench:
    (tmp_path / "presets").mkdir()
    engine = FakeEngine(tmp_path)
    return Workbench(engine, Clock(engine.duration, source=now), now=now, rng=random.Random(1))


# -- transport --------------------------------------------------------------------------------
def test_seek_keys_clamp_to_the_intro(wb: Workbench):
    wb.handle_key("right")
    assert wb.clock.time == pytest.approx(1.0)
    wb.handle_key("right", shift=True)
    assert wb.clock.time == pytest.approx(11.0)
    wb.handle_key("left", shift=True)
    wb.handle_key("left", shift=True)
    assert wb.clock.time == 0.0
    wb.handle_key("end")
    assert wb.clock.time == pytest.approx(75.0)
    wb.handle_key("home")
    assert wb.clock.time == 0.0
    assert not wb.handle_key("q")


def test_r_cycles_the_preview_scale_and_shift_goes_back(wb: Workbench):
    seen = []
    for _ in range(len(PREVIEW_SCALES)):
        wb.handle_key("r")
        seen.append(wb.preview_scale)
    assert seen == [0.75, 0.5, 0.25, 1.0]  # smaller each time, then all of it again
    wb.handle_key("r", shift=True)
    assert wb.preview_scale == 0.25 and "1/4" in wb.notice
    with pytest.raises(ValueError):
        wb.set_preview_scale(0.3)


def test_preview_size_is_that_share_of_the_view_and_never_empty():
    assert preview_size((1280, 720), 0.25) == (320, 180)
    assert preview_size((641, 361), 0.5) == (320, 180)
    assert preview_size((3, 2), 0.25) == (1, 1)


def test_space_plays_and_time_follows_the_source(wb: Workbench, now: FakeTime):
    wb.seek(5.0)
    wb.handle_key("space")
    now.t += 2.0
    assert wb.clock.time == pytest.approx(7.0)
    wb.set_speed(10.0)  # clamped to 4x
    now.t += 1.0
    assert wb.clock.time == pytest.approx(11.0)
    wb.handle_key("space")
    now.t += 5.0
    assert wb.clock.time == pytest.approx(11.0)


def test_scrub_holds_the_clock_and_resumes_playing(wb: Workbench, now: FakeTime):
    wb.toggle_play()
    wb.begin_scrub()
    wb.scrub(30.0)
    now.t += 3.0
    assert wb.clock.time == pytest.approx(30.0)
    wb.end_scrub()
    now.t += 1.0
    assert wb.clock.time == pytest.approx(31.0)


def test_scenes_jump_and_loop(wb: Workbench, now: FakeTime):
    assert [s.name for s in wb.scenes()] == ["sunrise", "lift-off", "earth"]
    wb.jump_to_scene(1)
    assert wb.clock.time == 20.0
    wb.seek(30.0)
    assert wb.current_scene().name == "lift-off"
    wb.handle_key("l")
    assert (wb.clock.loop.start, wb.clock.loop.end) == (20.0, 45.0)
    wb.toggle_play()
    now.t += 20.0  # 30 + 20 = 50 wraps to 25
    assert wb.clock.time == pytest.approx(25.0)
    wb.handle_key("l")
    assert wb.clock.loop is None


def test_loop_region_by_dragging_either_way(wb: Workbench):
    wb.set_loop(50.0, 10.0)
    assert (wb.clock.loop.start, wb.clock.loop.end) == (10.0, 50.0)
    assert wb.clock.time == 10.0  # the playhead moves into the region
    wb.set_loop(12.0, 12.0)
    assert wb.clock.loop is None


# -- parameters and undo --------------------------------------------------------------------
def test_set_param_is_one_undo_step_and_shows_modified(wb: Workbench):
    assert not wb.dirty
    assert wb.set_param("earth.fraction", 0.6)
    assert wb.is_modified("earth.fraction") and wb.dirty
    assert wb.handle_key("z", ctrl=True)
    assert wb.registry.get("earth.fraction") == 0.45
    assert not wb.dirty
    assert wb.handle_key("y", ctrl=True)
    assert wb.registry.get("earth.fraction") == 0.6
    wb.handle_key("z", ctrl=True)
    wb.handle_key("z", ctrl=True, shift=True)  # Ctrl+Shift+Z redoes too
    assert wb.registry.get("earth.fraction") == 0.6


def test_invalid_value_is_refused_with_a_notice(wb: Workbench):
    assert not wb.set_param("earth.fraction", 3.0)
    assert "earth.fraction" in wb.notice and "outside" in wb.notice
    assert wb.registry.get("earth.fraction") == 0.45
    assert not wb.can_undo


def test_a_drag_coalesces_into_one_step(wb: Workbench):
    wb.begin_edit("earth.fraction")
    for value in (0.5, 0.55, 0.6, 0.7):
        wb.set_param("earth.fraction", value)
    wb.end_edit()
    wb.set_param("earth.octaves", 6)
    wb.undo()
    assert wb.registry.get("earth.octaves") == 4
    assert wb.registry.get("earth.fraction") == 0.7
    wb.undo()
    assert wb.registry.get("earth.fraction") == 0.45
    assert not wb.can_undo


def test_a_drag_that_ends_where_it_began_leaves_no_step(wb: Workbench):
    wb.begin_edit("earth.fraction")
    wb.set_param("earth.fraction", 0.9)
    wb.set_param("earth.fraction", 0.45)
    wb.end_edit()
    assert not wb.can_undo


def test_new_change_clears_redo(wb: Workbench):
    wb.set_param("earth.octaves", 5)
    wb.undo()
    wb.set_param("earth.octaves", 6)
    assert not wb.redo()
    assert wb.registry.get("earth.octaves") == 6


def test_reset_goes_back_to_the_preset_value_not_the_default(wb: Workbench, tmp_path: Path):
    preset = tmp_path / "presets" / "default.toml"
    preset.write_text("schema = 1\n[earth]\noctaves = 6\n")
    assert wb.load(preset)
    wb.set_param("earth.octaves", 2)
    assert wb.reset_param("earth.octaves")
    assert wb.registry.get("earth.octaves") == 6
    assert wb.reset_param("earth.octaves", to_default=True)
    assert wb.registry.get("earth.octaves") == 4
    assert wb.is_modified("earth.octaves")


def test_reroll_changes_seeds_in_range_and_respects_the_lock(wb: Workbench):
    assert wb.reroll("ships.seed")
    first = wb.registry.get("ships.seed")
    assert first != 7 and 0 <= first <= 1000
    wb.toggle_lock("ships.seed")
    assert not wb.reroll("ships.seed")
    assert wb.reroll_all()
    assert wb.registry.get("ships.seed") == first
    assert wb.registry.get("mars.seed") != 3
    assert not wb.reroll("earth.octaves")  # not a seed
    wb.undo()  # reroll_all was one step
    assert wb.registry.get("mars.seed") == 3 and wb.registry.get("ships.seed") == first


# -- presets ----------------------------------------------------------------------------------
def test_save_load_revert(wb: Workbench, tmp_path: Path):
    wb.set_param("earth.fraction", 0.3)
    assert wb.handle_key("s", ctrl=True)
    saved = tmp_path / "presets" / "default.toml"
    assert load_preset(saved, wb.registry).values["earth.fraction"] == 0.3
    assert not wb.dirty

    other = tmp_path / "presets" / "other.toml"
    wb.set_param("earth.sea", (1.0, 0.0, 0.0))
    assert wb.save_as(other)
    assert wb.preset_path == other and not wb.dirty

    assert wb.load(saved)
    assert wb.registry.get("earth.sea") == (0.1, 0.2, 0.5)
    assert wb.preset_path == saved
    wb.undo()  # loading was one undoable step
    assert wb.registry.get("earth.sea") == (1.0, 0.0, 0.0)
    assert wb.is_modified("earth.sea")  # against the preset loaded now

    wb.set_param("earth.octaves", 8)
    assert wb.revert()
    assert not wb.dirty
    assert wb.registry.get("earth.octaves") == 4


def test_loading_a_broken_preset_keeps_values_and_reports_the_line(wb: Workbench, tmp_path: Path):
    broken = tmp_path / "presets" / "broken.toml"
    broken.write_text("schema = 1\n[earth]\nfraction = 7.0\n")
    wb.set_param("earth.fraction", 0.2)
    assert not wb.load(broken)
    assert f"{broken}:3:" in wb.notice
    assert wb.registry.get("earth.fraction") == 0.2
    assert wb.preset_path.name == "default.toml"


def test_save_failure_is_a_notice(wb: Workbench, tmp_path: Path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert not wb.save_as(blocker / "x.toml")
    assert wb.notice


# -- recovery file ----------------------------------------------------------------------------
def test_recovery_written_after_a_quiet_second_and_removed_by_a_clean_save(
    wb: Workbench, now: FakeTime
):
    recovery = wb.recovery_path
    assert recovery.name == "default.recovery.toml"
    wb.set_param("earth.fraction", 0.25)
    now.t += 0.5
    wb.tick()
    assert not recovery.exists()
    now.t += 0.6
    wb.tick()
    assert load_preset(recovery, wb.registry).values["earth.fraction"] == 0.25
    wb.save()
    assert not recovery.exists()


def test_undoing_back_to_clean_removes_the_recovery_file(wb: Workbench, now: FakeTime):
    wb.set_param("earth.fraction", 0.25)
    wb.flush_recovery()
    assert wb.recovery_path.exists()
    wb.undo()
    now.t += 2.0
    wb.tick()
    assert not wb.recovery_path.exists()


def test_recovery_offered_on_next_start_and_restored(wb: Workbench, tmp_path: Path, now: FakeTime):
    preset = tmp_path / "presets" / "default.toml"
    wb.set_param("earth.octaves", 7)
    wb.save()
    wb.set_param("earth.fraction", 0.8)
    wb.flush_recovery()  # what atexit / the crash hook does
    os.utime(preset, (1_000_000, 1_000_000))  # the preset is older than the recovery file

    engine = FakeEngine(tmp_path)
    engine.load_preset(preset)
    restart = Workbench(engine, Clock(engine.duration, source=now), now=now)
    assert restart.check_recovery() == restart.recovery_path
    assert restart.registry.get("earth.fraction") == 0.45
    assert restart.restore_recovery()
    assert restart.registry.get("earth.fraction") == 0.8
    assert restart.registry.get("earth.octaves") == 7
    assert restart.is_modified("earth.fraction") and not restart.is_modified("earth.octaves")
    restart.undo()
    assert restart.registry.get("earth.fraction") == 0.45


def test_recovery_older_than_the_preset_is_not_offered_and_discard_deletes(
    wb: Workbench, tmp_path: Path
):
    preset = tmp_path / "presets" / "default.toml"
    wb.save()
    wb.set_param("earth.fraction", 0.8)
    wb.flush_recovery()
    os.utime(wb.recovery_path, (1_000_000, 1_000_000))
    assert wb.check_recovery() is None
    os.utime(preset, (1_000, 1_000))
    assert wb.check_recovery() is not None
    wb.discard_recovery()
    assert not wb.recovery_path.exists() and wb.recovery_offer is None


def test_nothing_offered_without_a_recovery_file(wb: Workbench):
    assert not wb.engine.preset_path.exists()
    assert wb.check_recovery() is None and wb.recovery_offer is None


def test_offered_recovery_is_not_overwritten_before_an_answer(wb: Workbench, now: FakeTime):
    wb.set_param("earth.fraction", 0.8)
    wb.flush_recovery()
    assert wb.check_recovery() is not None  # no preset file yet: any recovery is newer
    wb.set_param("earth.fraction", 0.1)
    now.t += 5.0
    wb.tick()
    assert load_preset(wb.recovery_path, wb.registry).values["earth.fraction"] == 0.8


def test_crash_hook_writes_recovery(wb: Workbench, monkeypatch: pytest.MonkeyPatch):
    import sys

    from sandbox.live import workbench

    seen = []
    monkeypatch.setattr(sys, "excepthook", lambda *a: seen.append(a[0]))
    monkeypatch.setattr(workbench.atexit, "register", lambda fn: None)
    monkeypatch.setattr(workbench.signal, "signal", lambda *a: None)
    workbench.install_recovery_hooks(wb)
    wb.set_param("earth.fraction", 0.9)
    sys.excepthook(RuntimeError, RuntimeError("boom"), None)
    assert seen == [RuntimeError]
    assert load_preset(wb.recovery_path, wb.registry).values["earth.fraction"] == 0.9


# -- other commands ---------------------------------------------------------------------------
def test_panel_reload_quit_and_screenshot_requests(wb: Workbench, tmp_path: Path):
    wb.handle_key("f1")
    assert not wb.panel_visible
    wb.handle_key("f5")
    assert wb.engine.reloads == 1
    wb.seek(12.5)
    wb.handle_key("f12")
    shot = wb.take_screenshot_request()
    assert shot.parent == tmp_path / "screenshots" and "t012.500" in shot.name
    assert wb.take_screenshot_request() is None
    wb.handle_key("escape")
    assert wb.quit_requested


def test_free_camera_starts_at_the_scripted_camera_and_c_returns(wb: Workbench):
    assert wb.camera_override() is None
    wb.orbit(0.0, 0.0)
    cam = wb.camera_override()
    assert cam.position == pytest.approx((0.0, 0.0, 10.0))
    assert cam.target == (0.0, 0.0, 0.0) and cam.fov == 50.0
    wb.orbit(-300.0, 0.0)  # 90 degrees around y
    cam = wb.camera_override()
    assert math.dist(cam.position, cam.target) == pytest.approx(10.0)
    assert cam.position[0] == pytest.approx(10.0, abs=1e-6)
    wb.zoom(1.0)
    assert math.dist(wb.camera_override().position, (0, 0, 0)) == pytest.approx(9.0)
    wb.orbit(0.0, 10_000.0)  # pitch is clamped short of the pole
    assert wb.camera.pitch < 90.0
    wb.handle_key("c")
    assert wb.camera_override() is None
    assert wb.engine.camera.position == (0.0, 0.0, 10.0)  # the script was never touched


def test_sync_duration_follows_the_scenes(wb: Workbench):
    wb.set_loop(50.0, 70.0)
    wb.engine.timeline = FakeTimeline([Scene("only", 0.0, 30.0)])
    wb.sync_duration()
    assert wb.clock.duration == 30.0 and wb.clock.loop is None


def test_commands_on_unknown_ids_leave_a_notice_and_queries_raise(wb: Workbench):
    assert not wb.set_param("no.such", 1)
    assert "unknown parameter" in wb.notice
    assert not wb.reset_param("no.such") and not wb.reroll("no.such")
    with pytest.raises(SandboxError):
        wb.baseline("no.such")
