"""Recording a mapped control into keys: armed and playing, a fader moved over a span writes that
parameter's keys there — a few, on the beat grid, on the curve played — as one undo step, in the
scene file; the tuned value stays what it was; an int records its steps."""

from __future__ import annotations

import tomllib

import pytest
from conftest import SceneEngine

from sandbox.core.params import ParamSpec
from sandbox.live.clock import Clock
from sandbox.live.midi.controls import GESTURE_IDLE_S, Incoming
from sandbox.live.workbench import Workbench
from sandbox.timeline.thinning import grid_lines, value_at

EXPOSURE = ParamSpec("rec.level", "float", 1.0, 0.0, 4.0)  # keyed nowhere in the intro
STEPS = ParamSpec("rec.steps", "int", 24, 4, 96)
PORT = "testctl:knobs"


class Time:
    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def bench(intro):
    engine = SceneEngine(intro)
    engine.registry.declare_all([EXPOSURE, STEPS])
    now = Time()
    wb = Workbench(engine, Clock(engine.duration, source=now), now=now)
    return wb, now


def keys_of(wb: Workbench, param_id: str) -> list[tuple[float, list, str | None]]:
    out = []
    for path in sorted(wb.engine.project.scenes.glob("*.toml")):
        for event in tomllib.loads(path.read_text()).get("events", []):
            if event["target"] == f"param:{param_id}":
                out.append((event["start"], event["params"], event.get("easing")))
    return out


def play(wb: Workbench, now: Time, messages: list[Incoming], fps: float = 50.0) -> None:
    """One message a frame while the clock plays."""
    for message in messages:
        now.t += 1.0 / fps
        wb.midi_frame([message])


def test_a_fader_played_while_recording_becomes_a_few_keys_on_the_beat(bench):
    wb, now = bench
    sunrise = wb.engine.project.scenes / "01_sunrise.toml"
    original = sunrise.read_bytes()
    wb.midi.arm(EXPOSURE.id)
    wb.midi_frame([Incoming(PORT, 0, "cc", 7, 32)])
    wb.midi.set_mode(EXPOSURE.id, smoothing=0.0)
    wb.toggle_recording()
    wb.seek(4.0)
    wb.toggle_play()
    # Up from 1.0 and down again over ~2.5 s, one CC a frame at 50 frames/s.
    ramp = [32 + i for i in range(0, 64)] + [96 - i for i in range(0, 64)]
    played = []
    for value in ramp:
        play(wb, now, [Incoming(PORT, 0, "cc", 7, value)])
        played.append((wb.clock.time, wb.registry.get(EXPOSURE.id)))
    assert wb.recording.held == {EXPOSURE.id}
    now.t += GESTURE_IDLE_S + 0.1  # the gesture ends: the take becomes keys
    wb.midi_frame([])
    keys = keys_of(wb, EXPOSURE.id)
    assert 3 <= len(keys) <= 8, keys  # a peak: a few keys, not 128
    tempo = wb.engine.song.tempo_map
    lines = grid_lines([line.seconds for line in tempo.beat_grid(0.0, 20.0)], 4)
    for start, _, _ in keys:
        assert min(abs(start - line) for line in lines) < 1e-6, f"{start}: not on the grid"
    curve = [(s, p[0]) for s, p, _ in keys]
    worst = max(abs(value_at(curve, t) - v) for t, v in played if curve[0][0] <= t <= curve[-1][0])
    assert worst < 0.2, "the keys keep the curve played (5 % of the range: the peak snapped)"
    assert wb.registry.get(EXPOSURE.id) == pytest.approx(1.0, abs=0.02)  # the tuned value back
    assert wb.recording.held == set()
    # One undo step gives the file back byte for byte.
    assert wb.undo()
    assert sunrise.read_bytes() == original and keys_of(wb, EXPOSURE.id) == []


def test_an_int_records_its_steps_and_disarming_ends_the_take(bench):
    wb, now = bench
    wb.midi.arm(STEPS.id)
    wb.midi_frame([Incoming(PORT, 0, "cc", 20, 1)])
    wb.midi.set_mode(STEPS.id, mode="relative-twos")
    wb.toggle_recording()
    wb.seek(10.0)
    wb.toggle_play()
    play(wb, now, [Incoming(PORT, 0, "cc", 20, 1)] * 3, fps=2.0)  # +1 every half second
    wb.toggle_recording()  # disarmed: the take is written now
    keys = keys_of(wb, STEPS.id)
    assert [p for _, p, _ in keys] == [[25], [26], [27]]
    assert {e for _, _, e in keys} == {"step"}
    # Not armed, not recorded.
    play(wb, now, [Incoming(PORT, 0, "cc", 20, 1)], fps=2.0)
    now.t += GESTURE_IDLE_S + 0.1
    wb.midi_frame([])
    assert len(keys_of(wb, STEPS.id)) == 3
