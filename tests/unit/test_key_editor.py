"""The panel's key commands through the workbench: the key button and Alt+click key at the
playhead, a slider drag on an animated parameter writes one key once on release, the button's
here/before/after state, previous/next key, remove animation; each one undo step, saved."""

from __future__ import annotations

import tomllib

import pytest

from sandbox.core.params import ParamSpec
from sandbox.live.workbench import Workbench

EXPOSURE = ParamSpec("grade.contrast", "float", 1.08, 0.25, 4.0)  # not animated by the intro
TINT = ParamSpec("bloom.tint", "color", (1.0, 0.92, 0.85))
STEPS = ParamSpec("nebula.steps", "int", 24, 4, 96)


@pytest.fixture
def wb(scene_wb: Workbench) -> Workbench:
    scene_wb.engine.registry.declare_all([EXPOSURE, TINT, STEPS])
    return scene_wb


def keys_in(wb: Workbench, name: str, param_id: str) -> list[tuple]:
    events = tomllib.loads((wb.engine.project.scenes / name).read_text())["events"]
    return [
        (e["start"], e["params"], e.get("easing"))
        for e in events
        if e["target"] == f"param:{param_id}"
    ]


def test_key_button_animates_and_each_key_is_one_undo_step_written_at_once(wb):
    sunrise = wb.engine.project.scenes / "01_sunrise.toml"
    original = sunrise.read_bytes()
    assert not wb.keys.state(EXPOSURE.id).animated
    wb.seek(4.0)
    assert wb.keys.key_here(EXPOSURE, 0.5)
    assert keys_in(wb, "01_sunrise.toml", EXPOSURE.id) == [(4.0, [0.5], None)]
    assert wb.keys.state(EXPOSURE.id).here
    wb.seek(10.0)
    assert wb.keys.state(EXPOSURE.id).before and not wb.keys.state(EXPOSURE.id).here
    assert wb.keys.key_here(EXPOSURE, 2.0)
    assert wb.keys.value(EXPOSURE, 7.0) == pytest.approx(1.25)
    wb.seek(2.0)
    assert wb.keys.state(EXPOSURE.id).after and not wb.keys.state(EXPOSURE.id).before
    assert wb.keys.key_here(TINT, (0.2, 0.4, 1.0))
    assert wb.keys.key_here(STEPS, 8)  # an int steps
    assert keys_in(wb, "01_sunrise.toml", STEPS.id) == [(2.0, [8], "step")]
    for _ in range(4):
        assert wb.undo()
    assert sunrise.read_bytes() == original and not wb.can_undo
    assert wb.redo() and keys_in(wb, "01_sunrise.toml", EXPOSURE.id) == [(4.0, [0.5], None)]


def test_a_drag_on_an_animated_slider_writes_the_key_at_the_playhead_once(wb):
    sunrise = wb.engine.project.scenes / "01_sunrise.toml"
    wb.seek(4.0)
    wb.keys.key_here(EXPOSURE, 0.5)
    wb.seek(12.0)
    keyed = sunrise.read_bytes()
    wb.keys.begin_drag(EXPOSURE)
    for value in (0.7, 0.9, 1.3):
        assert wb.keys.drag_to(EXPOSURE, value)
        assert sunrise.read_bytes() == keyed, "nothing written during the drag"
        assert wb.keys.value(EXPOSURE) == pytest.approx(value), "shown at once"
    wb.keys.end_drag()
    assert keys_in(wb, "01_sunrise.toml", EXPOSURE.id) == [(4.0, [0.5], None), (12.0, [1.3], None)]
    wb.seek(4.0)  # a drag on a key: that key moves in value
    wb.keys.begin_drag(EXPOSURE)
    wb.keys.drag_to(EXPOSURE, 0.6)
    wb.keys.end_drag()
    assert keys_in(wb, "01_sunrise.toml", EXPOSURE.id)[0] == (4.0, [0.6], None)
    assert wb.undo() and wb.undo()  # each drag is one step
    assert sunrise.read_bytes() == keyed


def test_previous_next_and_remove_animation_across_scenes(wb):
    wb.seek(5.0)
    wb.keys.key_here(EXPOSURE, 0.5)
    wb.seek(30.0)
    wb.keys.key_here(EXPOSURE, 1.5)  # in the second scene
    assert keys_in(wb, "02_departure.toml", EXPOSURE.id) == [(10.0, [1.5], None)]
    wb.seek(20.0)
    assert wb.keys.jump(EXPOSURE.id, +1) and wb.clock.time == pytest.approx(30.0)
    assert not wb.keys.jump(EXPOSURE.id, +1) and "no key" in wb.notice
    assert wb.keys.jump(EXPOSURE.id, -1) and wb.clock.time == pytest.approx(5.0)
    files = [p.read_bytes() for p in sorted(wb.engine.project.scenes.glob("*.toml"))]
    assert wb.keys.remove_animation(EXPOSURE.id)
    assert not wb.keys.state(EXPOSURE.id).animated
    assert keys_in(wb, "02_departure.toml", EXPOSURE.id) == []
    assert wb.undo()  # both files back in one step
    assert [p.read_bytes() for p in sorted(wb.engine.project.scenes.glob("*.toml"))] == files


def test_the_lane_curve_is_the_value_scaled_to_the_keys_range():
    from sandbox.live.key_editor import curve_samples
    from sandbox.timeline.keys import Key, KeyTrack

    track = KeyTrack([Key(1.0, (2.0, 5.0)), Key(3.0, (6.0, 5.0), "step"), Key(4.0, (4.0, 5.0))])
    points = curve_samples(track, 0.0, 4.0, 9)
    assert [t for t, _ in points] == [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
    assert [v[0] for _, v in points] == [0.0, 0.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 0.5]
    assert all(v[1] == 0.5 for _, v in points)  # a flat component sits mid-lane


def test_a_ctrl_drag_of_a_key_moves_its_value_one_step_written_on_release(wb):
    sunrise = wb.engine.project.scenes / "01_sunrise.toml"
    wb.seek(4.0)
    wb.keys.key_here(EXPOSURE, 1.0)
    keyed = sunrise.read_bytes()
    wb.seek(10.0)  # the playhead elsewhere: the dragged key is the one at 4 s
    wb.keys.begin_value_drag(EXPOSURE, 4.0)
    for rise in (0.5, 1.0, 2.0):  # lane heights up: a tenth of the 0.25..4 range each
        assert wb.keys.value_drag_to(EXPOSURE, rise)
        assert sunrise.read_bytes() == keyed, "nothing written during the drag"
    wb.keys.end_drag()
    assert keys_in(wb, "01_sunrise.toml", EXPOSURE.id) == [(4.0, [1.75], None)]
    wb.keys.begin_value_drag(EXPOSURE, 4.0)
    wb.keys.value_drag_to(EXPOSURE, -100.0)  # clamped to the range
    wb.keys.end_drag()
    assert keys_in(wb, "01_sunrise.toml", EXPOSURE.id) == [(4.0, [0.25], None)]
    assert wb.undo() and wb.undo()
    assert sunrise.read_bytes() == keyed
