"""Controller messages on the workbench's parameters: learn, absolute and 14-bit values,
relative encoders, soft takeover, smoothing by time, notes and pads, the mapping file and undo.
Messages are fed as the window feeds them; the MIDI ports themselves are tested end to end."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.core.params import ParamSpec
from sandbox.files.midi_map import load_mappings
from sandbox.files.presets import save_preset
from sandbox.live.clock import Clock
from sandbox.live.midi.controls import Incoming, decode, relative_steps, smoothing_factor
from sandbox.live.workbench import Workbench
from tests.unit.test_workbench import FakeEngine

PORT = "testctl:knobs"


class Time:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def bench(tmp_path: Path) -> tuple[Workbench, Time]:
    engine = FakeEngine(tmp_path)
    engine.registry.declare_all(
        [
            ParamSpec("glow.level", "float", 0.5, 0.0, 1.0),
            ParamSpec("glow.on", "bool", False),
            ParamSpec("glow.count", "int", 2, 1, 4),
            ParamSpec("glow.gain", "float", 1.0),  # no range
        ]
    )
    clock = Time()
    return Workbench(engine, Clock(engine.duration), now=clock), clock


def cc(number: int, value: int, channel: int = 0, port: str = PORT) -> Incoming:
    return Incoming(port, channel, "cc", number, value)


def learn(wb: Workbench, target: str, *messages: Incoming) -> None:
    wb.midi.arm(target)
    wb.midi_frame(messages)


def settle(wb: Workbench, clock: Time, seconds: float = 2.0, fps: float = 60.0) -> None:
    for _ in range(round(seconds * fps)):
        clock.t += 1.0 / fps
        wb.midi_frame([])


def test_learn_binds_the_first_control_that_moves_and_saves_it(bench):
    wb, _ = bench
    learn(wb, "glow.level", cc(7, 64), cc(8, 10))  # CC 7 moved first: CC 8 is not bound
    assert [(m.param, m.port, m.channel, m.control, m.number) for m in wb.midi.mappings] == [
        ("glow.level", PORT, 0, "cc", 7)
    ]
    assert "glow.level" in wb.notice and wb.midi.learning is None
    saved = load_mappings(wb.engine.project.midi_mappings)
    assert saved == [m.__class__(**{**m.__dict__, "line": saved[0].line}) for m in wb.midi.mappings]
    # Learn again on another control: the parameter moves to it.
    learn(wb, "glow.level", Incoming(PORT, 2, "pitch_bend", 0, 8192))
    assert [(m.control, m.channel) for m in wb.midi.mappings] == [("pitch_bend", 2)]


def test_absolute_cc_maps_onto_the_range_after_taking_over(bench):
    wb, clock = bench
    learn(wb, "glow.level", cc(7, 0))
    wb.midi_frame([cc(7, 127)])  # far from 0.5: takeover holds it
    settle(wb, clock)
    assert wb.registry.get("glow.level") == 0.5
    assert wb.midi.position("glow.level") == pytest.approx(1.0)  # shown on the slider
    wb.midi_frame([cc(7, 70), cc(7, 60)])  # passes 0.5 (63.5/127): taken over
    settle(wb, clock)
    assert wb.midi.engaged("glow.level") and wb.midi.position("glow.level") is None
    assert wb.registry.get("glow.level") == pytest.approx(60 / 127, abs=1e-6)
    wb.midi_frame([cc(7, 0)])
    settle(wb, clock)
    assert wb.registry.get("glow.level") == 0.0
    # The mouse sets it elsewhere: the control lets go until it comes back to the value.
    wb.set_param("glow.level", 0.9)
    wb.midi_frame([cc(7, 10)])
    settle(wb, clock)
    assert wb.registry.get("glow.level") == 0.9 and not wb.midi.engaged("glow.level")


def test_without_takeover_the_control_jumps(bench):
    wb, _ = bench
    learn(wb, "glow.level", cc(7, 0))
    assert wb.midi.set_mode("glow.level", takeover=False, smoothing=0.0)
    wb.midi_frame([cc(7, 127)])
    assert wb.registry.get("glow.level") == 1.0


def test_smoothing_depends_on_time_not_on_frames(bench):
    wb, clock = bench
    learn(wb, "glow.level", cc(7, 0))
    assert wb.midi.set_mode("glow.level", takeover=False, smoothing=0.1)
    values = []
    for fps in (20.0, 240.0):
        wb.set_param("glow.level", 0.0)
        wb.midi_frame([cc(7, 127)])
        settle(wb, clock, seconds=0.1, fps=fps)
        values.append(wb.registry.get("glow.level"))
        settle(wb, clock)
    # After one time constant: 1 - e^-1 of the way, at either frame rate.
    assert values[0] == pytest.approx(values[1], abs=1e-3)
    assert values[0] == pytest.approx(smoothing_factor(0.1, 0.1), abs=1e-3)
    assert wb.registry.get("glow.level") == 1.0  # and it arrives


def test_a_14_bit_pair_is_learnt_from_msb_then_lsb(bench):
    wb, clock = bench
    learn(wb, "glow.level", cc(1, 64), cc(33, 0))
    assert [(m.control, m.number) for m in wb.midi.mappings] == [("cc14", 1)]
    wb.midi.set_mode("glow.level", smoothing=0.0)
    wb.midi_frame([cc(1, 64), cc(33, 0)])  # 8192 / 16383: next to 0.5, taken over
    wb.midi_frame([cc(1, 100), cc(33, 77)])
    assert wb.registry.get("glow.level") == pytest.approx((100 * 128 + 77) / 16383, abs=1e-6)
    wb.midi_frame([cc(33, 78)])  # LSB alone: the finer step
    assert wb.registry.get("glow.level") == pytest.approx((100 * 128 + 78) / 16383, abs=1e-6)
    # A CC 33 long after learning another CC is a control of its own, not an LSB.
    learn(wb, "glow.count", cc(2, 1))
    clock.t += 5
    wb.midi_frame([cc(34, 5)])
    assert wb.midi.mapping_for("glow.count").control == "cc"


@pytest.mark.parametrize(
    ("mode", "up", "down"),
    [("relative-twos", 1, 127), ("relative-offset", 65, 63), ("relative-sign", 1, 65)],
)
def test_relative_encoders_step_in_each_encoding(bench, mode, up, down):
    wb, _ = bench
    assert relative_steps(mode, up) == 1 and relative_steps(mode, down) == -1
    learn(wb, "glow.count", cc(20, up))
    wb.midi.set_mode("glow.count", mode=mode)
    wb.midi_frame([cc(20, up)])
    assert wb.registry.get("glow.count") == 3
    wb.midi_frame([cc(20, down), cc(20, down), cc(20, down), cc(20, down)])
    assert wb.registry.get("glow.count") == 1  # held at the range's end
    # An unranged float takes a relative encoder (and refuses an absolute mapping).
    learn(wb, "glow.gain", cc(21, 64))
    assert wb.midi.mapping_for("glow.gain") is None and "no range" in wb.notice
    learn(wb, "glow.level", cc(22, up))
    wb.midi.set_mode("glow.level", mode=mode, smoothing=0.0, step=0.1)
    wb.midi_frame([cc(22, up), cc(22, up)])
    assert wb.registry.get("glow.level") == pytest.approx(0.7)


def test_notes_toggle_hold_and_step_and_a_pad_recalls_a_preset(bench, tmp_path):
    wb, _ = bench
    on = Incoming(PORT, 9, "note_on", 36, 100)
    off = Incoming(PORT, 9, "note_off", 36, 0)
    learn(wb, "glow.on", on, off)
    wb.midi_frame([on, off])
    assert wb.registry.get("glow.on") is True
    wb.midi_frame([on, off])
    assert wb.registry.get("glow.on") is False
    wb.midi.set_mode("glow.on", mode="hold")
    wb.midi_frame([on])
    assert wb.registry.get("glow.on") is True
    wb.midi_frame([off])
    assert wb.registry.get("glow.on") is False
    # An int steps on each press, round its range.
    pad = Incoming(PORT, 9, "note_on", 38, 90)
    learn(wb, "glow.count", pad)
    assert wb.midi.mapping_for("glow.count").mode == "step"
    seen = []
    for _ in range(4):
        wb.midi_frame([pad, Incoming(PORT, 9, "note_off", 38, 0)])
        seen.append(wb.registry.get("glow.count"))
    assert seen == [3, 4, 1, 2]
    # A pad recalls a preset.
    wb.registry.set("glow.level", 0.25)
    save_preset(wb.engine.project.presets / "dim.toml", wb.registry, {})
    wb.registry.set("glow.level", 0.75)
    learn(wb, "preset:dim.toml", Incoming(PORT, 9, "note_on", 40, 127))
    wb.midi_frame([Incoming(PORT, 9, "note_on", 40, 127)])
    assert wb.registry.get("glow.level") == 0.25


def test_only_the_learnt_port_and_channel_drive_it(bench):
    wb, _ = bench
    learn(wb, "glow.level", cc(7, 64))
    wb.midi.set_mode("glow.level", smoothing=0.0)
    wb.midi_frame([cc(7, 64)])
    wb.midi_frame([cc(7, 0, channel=1), cc(7, 0, port="intro-sandbox")])
    assert wb.registry.get("glow.level") == pytest.approx(64 / 127)


def test_a_gesture_is_one_undo_step(bench):
    wb, clock = bench
    learn(wb, "glow.level", cc(7, 64))
    wb.midi.set_mode("glow.level", smoothing=0.0)
    for value in (64, 70, 80, 90, 100):
        wb.midi_frame([cc(7, value)])
        clock.t += 0.05
    settle(wb, clock, seconds=1.0)
    assert wb.registry.get("glow.level") == pytest.approx(100 / 127)
    assert wb.undo()
    assert wb.registry.get("glow.level") == 0.5


def test_a_bad_mapping_file_keeps_the_last_good_mappings(bench):
    wb, _ = bench
    learn(wb, "glow.level", cc(7, 64))
    path = wb.engine.project.midi_mappings
    good = path.read_text()
    assert good.startswith("# MIDI mappings")
    path.write_text(good.replace('control = "cc"', 'control = "knob"'))
    assert not wb.midi.load()
    line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if '"knob"' in t)
    expected = "control 'knob': expected one of cc, cc14, note, pitch_bend"
    assert str(wb.midi.problem) == f"{path}:{line}: {expected}"
    assert len(wb.midi.mappings) == 1  # still working
    path.write_text("# mine\n" + good.replace("number = 7", "number = 9  # the big knob"))
    assert wb.midi.load() and wb.midi.mappings[0].number == 9 and wb.midi.problem is None
    # A learn keeps the person's comments.
    learn(wb, "glow.on", Incoming(PORT, 0, "note_on", 50, 1))
    text = path.read_text()
    assert "# mine" in text and "# the big knob" in text and "note" in text


def test_message_bytes_decode_to_what_mappings_read():
    assert decode(PORT, [0xB3, 7, 100]) == Incoming(PORT, 3, "cc", 7, 100)
    assert decode(PORT, [0x90, 36, 0]) == Incoming(PORT, 0, "note_off", 36, 0)
    assert decode(PORT, [0x99, 36, 1]) == Incoming(PORT, 9, "note_on", 36, 1)
    assert decode(PORT, [0xE0, 0, 64]) == Incoming(PORT, 0, "pitch_bend", 0, 8192)
    assert decode(PORT, [0xE0, 127, 127]).value == 16383
    assert decode(PORT, [0xF8]) is None and decode(PORT, [0xFE]) is None  # clock, sensing
    assert decode(PORT, [0xC0, 5]) is None  # a program change drives nothing


def test_a_frame_of_many_messages_keeps_each_faders_last_and_every_step(bench):
    wb, clock = bench
    learn(wb, "glow.level", cc(7, 64))
    wb.midi.set_mode("glow.level", smoothing=0.0)
    learn(wb, "glow.count", cc(20, 1))
    wb.midi.set_mode("glow.count", mode="relative-twos")
    clock.t += 1.0  # past the window in which a learnt CC may turn out a 14-bit pair
    raw = [(PORT, [0xB0, 7, v]) for v in range(64, 128)] + [(PORT, [0xB0, 20, 1])] * 2
    raw += [(PORT, [0xB0, 7, 100]), (PORT, [0xE0, 0, 64]), (PORT, [0xE0, 0, 65])]
    raw += [(PORT, [0x90, 36, 1]), (PORT, [0x80, 36, 0]), (PORT, [0x90, 36, 1])]
    frame = wb.midi.decode_frame(raw)
    assert frame == [
        cc(7, 64), cc(20, 1), cc(20, 1), cc(7, 100), Incoming(PORT, 0, "pitch_bend", 0, 64 << 7),
        Incoming(PORT, 0, "pitch_bend", 0, 65 << 7),
        Incoming(PORT, 0, "note_on", 36, 1), Incoming(PORT, 0, "note_off", 36, 0),
        Incoming(PORT, 0, "note_on", 36, 1),
    ]  # fmt: skip
    wb.midi_frame(frame)
    # From next to the value (taken over) to where it went.
    assert wb.registry.get("glow.level") == pytest.approx(100 / 127)
    assert wb.registry.get("glow.count") == 4  # both steps
    wb.midi.arm("glow.on")  # while learning, every message counts
    assert len(wb.midi.decode_frame(raw)) == len(raw)
