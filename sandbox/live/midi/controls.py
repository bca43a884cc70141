"""What controller messages do to parameters: learn, absolute and relative values, 14-bit pairs,
soft takeover, smoothing, notes and pads. No MIDI library and no GL: the window drains the input
queue (`sandbox.live.midi.ports`) once a frame and calls `feed` with each message, then `update`.

- Absolute CCs (7 bits), 14-bit pairs (MSB on CC 0-31, LSB on CC +32; an MSB alone counts with
  LSB 0, as the MIDI spec says a receiver resets it) and pitch bend (14 bits) map their position
  onto the parameter's range.
- Soft takeover: a control whose position is far from the value does nothing until it reaches or
  passes the value; until then `position(param)` says where it is (the slider shows it). A value
  changed elsewhere (the mouse, undo, a preset) lets go of the control again.
- Relative encoders send steps: two's complement (1 = +1, 127 = -1), binary offset (65 = +1,
  63 = -1) or sign bit (1 = +1, 65 = -1), chosen per mapping.
- Smoothing: a float follows its control's target exponentially with a time constant in
  seconds, from the real time between updates, so it looks the same at 20 and at 200 frames/s.
- Notes (and CC pads): a bool toggles or is held, an int steps (wrapping at its range), a float
  toggles or is held between its ends, a pad can recall a preset.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

from sandbox.core.atomic import write_atomic
from sandbox.core.errors import Problem, SandboxError
from sandbox.core.params import ParamSpec, Registry, Value
from sandbox.files.midi_map import (
    ABSOLUTE,
    RELATIVE_MODES,
    Mapping,
    MidiMapError,
    load_mappings,
    mappings_text,
    rebind,
)

TAKEOVER_NEAR = 2.5 / 127  # a control this close (of its travel) to the value takes it over
GESTURE_IDLE_S = 0.75  # controls still this long: their changes become one undo step
PAIR_WINDOW_S = 0.5  # after learning CC n < 32, a CC n+32 this soon makes it a 14-bit pair
SETTLED = 1e-5  # of the range: a smoothed value this close to its target is there
MAX_STEP_S = 0.25  # a longer gap between updates (a stall) is smoothed as this long
PAD_ON = 64  # a CC at or above this is a pad pressed


@dataclass(frozen=True)
class Incoming:
    """One message as the mappings see it. `kind`: cc, note_on, note_off or pitch_bend;
    `value`: 0..127, or 0..16383 for pitch bend (8192 at rest)."""

    port: str
    channel: int
    kind: str
    number: int
    value: int


def decode(port: str, data: list[int]) -> Incoming | None:
    """A message's bytes as an `Incoming`; None for what no mapping reads (clock, sysex, ...)."""
    if len(data) < 3 or data[0] < 0x80:
        return None
    kind, channel = data[0] & 0xF0, data[0] & 0x0F
    if kind == 0xB0:
        return Incoming(port, channel, "cc", data[1], data[2])
    if kind == 0x90 and data[2] > 0:
        return Incoming(port, channel, "note_on", data[1], data[2])
    if kind in (0x80, 0x90):  # note-on at velocity 0 is a note-off
        return Incoming(port, channel, "note_off", data[1], 0)
    if kind == 0xE0:
        return Incoming(port, channel, "pitch_bend", 0, data[1] | data[2] << 7)
    return None


def hears(mapping: Mapping, message: Incoming) -> bool:
    """Whether `mapping` listens to this message (a 14-bit pair hears both of its CCs)."""
    if (mapping.port, mapping.channel) != (message.port, message.channel):
        return False
    if mapping.control == "cc14":
        return message.kind == "cc" and message.number in (mapping.number, mapping.number + 32)
    if mapping.control == "note":
        return message.kind in ("note_on", "note_off") and message.number == mapping.number
    return mapping.control == message.kind and mapping.number == message.number


def relative_steps(mode: str, value: int) -> int:
    """The signed steps an encoder's CC value means in `mode`."""
    if mode == "relative-twos":
        return value - 128 if value >= 64 else value
    if mode == "relative-offset":
        return value - 64
    if mode == "relative-sign":
        return -(value & 0x3F) if value & 0x40 else value & 0x3F
    raise ValueError(f"not a relative mode: {mode}")


def smoothing_factor(seconds: float, tau: float) -> float:
    """How much of the way to its target a smoothed value goes in `seconds`."""
    return 1.0 if tau <= 0.0 else 1.0 - math.exp(-seconds / tau)


class Target(Protocol):
    """What the controls change (the workbench)."""

    @property
    def registry(self) -> Registry: ...

    def set_live(self, param_id: str, value: Any) -> bool: ...

    def commit_live(self) -> None: ...

    def recall_preset(self, name: str) -> bool: ...


@dataclass
class _State:
    """What a mapping remembers between messages."""

    engaged: bool = False
    position: float | None = None  # the control's last position, 0..1 (absolute controls)
    target: float | None = None  # where a smoothed float is going
    last_set: Value | None = None  # what this mapping last wrote (to see changes from elsewhere)
    msb: int = 0
    lsb: int = 0
    pressed: bool = False  # a CC pad's last state, for toggling on the press only


class MidiControls:
    """The mappings of a project and their live state; `learning` is the target armed for
    Learn (a parameter id or `preset:NAME`), `learn_mode` the key's mode (clicking a slider
    arms it)."""

    def __init__(self, path: Path, target: Target, now: Callable[[], float]):
        self.path = path
        self.target = target
        self.now = now
        self.mappings: list[Mapping] = []
        self.problem: Problem | None = None  # the file's error while the last good ones serve
        self.learning: str | None = None
        self.learn_mode = False
        self.notice = ""
        self.expect_write: Callable[[Path, bytes], None] | None = None  # the watcher's
        self.on_value: Callable[[str, Value], None] | None = None  # each value a control set
        self._states: dict[tuple[str, int, str, int], _State] = {}
        self._pair: tuple[Mapping, float] | None = None  # a learnt CC that may turn 14-bit
        self._last_update: float | None = None
        self._last_move: float | None = None

    # -- the file --------------------------------------------------------------------------
    def load(self) -> bool:
        """(Re)read the file; a bad file keeps the mappings in use and sets `problem`."""
        try:
            mappings = load_mappings(self.path)
        except MidiMapError as exc:
            self.problem = exc.problem
            self.notice = f"{exc} (the last good mappings stay)"
            return False
        self.problem = None
        self._use(mappings)
        return True

    def _use(self, mappings: list[Mapping]) -> None:
        self.mappings = mappings
        sources = {m.source for m in mappings}
        self._states = {k: s for k, s in self._states.items() if k in sources}

    def save(self, mappings: list[Mapping]) -> bool:
        """Write these mappings (atomically, comments kept) and use them."""
        try:
            old = self.path.read_text(encoding="utf-8") if self.path.exists() else ""
        except (OSError, UnicodeDecodeError):
            old = ""
        text = mappings_text(old, mappings)
        try:
            if self.expect_write is not None:
                self.expect_write(self.path, text.encode("utf-8"))
            write_atomic(self.path, text)
        except OSError as exc:
            self.notice = f"cannot write {self.path}: {exc}"
            return False
        self.problem = None
        self._use([replace(m, line=0) for m in mappings])
        return True

    # -- learn -----------------------------------------------------------------------------
    def arm(self, target: str) -> None:
        """Learn for `target`: the next control that moves is bound to it."""
        self.learning = target
        self.notice = f"Learn MIDI: move a control for {target}"

    def cancel_learn(self) -> None:
        self.learning = None

    def toggle_learn_mode(self) -> None:
        """The learn key: while on, a click on a slider arms it."""
        self.learn_mode = not self.learn_mode
        if not self.learn_mode:
            self.learning = None
        self.notice = (
            "MIDI learn mode: click a slider, move a control" if self.learn_mode else "learn off"
        )

    def forget(self, target: str) -> bool:
        """Remove the mappings of a parameter (or preset)."""
        kept = [m for m in self.mappings if m.target != target]
        return len(kept) != len(self.mappings) and self.save(kept)

    def mapping_for(self, target: str) -> Mapping | None:
        return next((m for m in self.mappings if m.target == target), None)

    def set_mode(self, target: str, **changes: Any) -> bool:
        """Change a mapping's mode, takeover or smoothing (from the slider's menu)."""
        mapping = self.mapping_for(target)
        if mapping is None:
            return False
        new = replace(mapping, **changes)
        return self.save([new if m is mapping else m for m in self.mappings])

    def _learn(self, message: Incoming) -> None:
        target = self.learning
        assert target is not None
        if message.kind == "note_off":
            return
        control = "note" if message.kind == "note_on" else message.kind
        if target.startswith("preset:"):
            mapping = Mapping(None, message.port, message.channel, control, message.number,
                              "preset", preset=target.removeprefix("preset:"))  # fmt: skip
        else:
            spec = self.target.registry.specs.get(target)
            if spec is None:
                self.learning = None
                return
            mode = _default_mode(spec, control)
            if mode is None:
                self.notice = f"{target} has no range: a relative encoder can drive it (mode)"
                return
            mapping = Mapping(target, message.port, message.channel, control, message.number, mode)
        self.learning = None
        if self.save(rebind(self.mappings, mapping)):
            self.notice = f"{target} <- {mapping.describe()}"
            is_msb = control == "cc" and message.number < 32 and mapping.mode == ABSOLUTE
            self._pair = (self.mappings[-1], self.now() + PAIR_WINDOW_S) if is_msb else None

    def _pair_up(self, message: Incoming) -> bool:
        """A learnt CC n < 32 followed at once by CC n+32 from the same control: 14 bits."""
        if self._pair is None:
            return False
        mapping, until = self._pair
        if self.now() > until:
            self._pair = None
            return False
        same = (message.port, message.channel) == (mapping.port, mapping.channel)
        if not (same and message.kind == "cc" and message.number == mapping.number + 32):
            return False
        self._pair = None
        paired = replace(mapping, control="cc14")
        if self.save([paired if m is mapping else m for m in self.mappings]):
            self.notice = f"{mapping.target} <- {paired.describe()} (a 14-bit pair)"
        return True

    # -- messages --------------------------------------------------------------------------
    def decode_frame(self, raw: Iterable[tuple[str, list[int]]]) -> list[Incoming]:
        """A frame's message bytes, decoded. A fader's, knob's or pitch bend's first and last
        positions in the frame stand for the ones between (kept: where it came from, for soft
        takeover, and where it went), which are not even decoded (a flood of CCs costs a dict
        entry each); encoders' steps, pads' presses and notes all count, and so does
        everything while learning."""
        batch = list(raw)
        pairing = self._pair is not None and self.now() <= self._pair[1]
        if self.learning is not None or pairing or len(batch) < 2:
            return [m for m in (decode(port, data) for port, data in batch) if m is not None]
        counted = {
            (m.port, 0xB0 | m.channel, m.number)
            for m in self.mappings
            if m.control == "cc" and m.mode != ABSOLUTE
        }
        first: dict[tuple[str, int, int], int] = {}
        last: dict[tuple[str, int, int], int] = {}
        keys = []
        for i, (port, data) in enumerate(batch):
            status = data[0]
            positional = len(data) == 3 and status & 0xF0 in (0xB0, 0xE0)
            key = (port, status, data[1] if status & 0xF0 == 0xB0 else 0) if positional else None
            keys.append(key)
            if key is not None:
                first.setdefault(key, i)
                last[key] = i
        out = []
        for i, (port, data) in enumerate(batch):
            key = keys[i]
            if key is None or key in counted or i in (first[key], last[key]):
                message = decode(port, data)
                if message is not None:
                    out.append(message)
        return out

    def feed(self, message: Incoming) -> None:
        """One message, on the GL thread (the window drains the input's queue each frame)."""
        if self._pair_up(message):
            return
        if self.learning is not None:
            self._learn(message)
            return
        for mapping in self._listening(message):
            state = self._states.setdefault(mapping.source, _State())
            self._last_move = self.now()
            self._apply(mapping, state, message)

    def _listening(self, message: Incoming) -> list[Mapping]:
        return [m for m in self.mappings if hears(m, message)]

    def _apply(self, mapping: Mapping, state: _State, message: Incoming) -> None:
        if mapping.mode == "preset":
            if message.kind == "note_on" and mapping.preset:
                self.target.recall_preset(mapping.preset)
            return
        spec = self.target.registry.specs.get(mapping.param or "")
        if spec is None:
            return  # its shader does not declare it now (an error, an edit): it waits
        if mapping.mode in RELATIVE_MODES:
            self._relative(mapping, spec, state, relative_steps(mapping.mode, message.value))
        elif mapping.mode == ABSOLUTE:
            self._absolute(mapping, spec, state, self._position(mapping, state, message))
        else:
            pad_down = message.kind == "cc" and message.value >= PAD_ON
            self._pad(mapping, spec, state, message.kind == "note_on" or pad_down)

    def _position(self, mapping: Mapping, state: _State, message: Incoming) -> float:
        if mapping.control == "cc14":
            if message.number == mapping.number:
                state.msb, state.lsb = message.value, 0
            else:
                state.lsb = message.value
            return (state.msb * 128 + state.lsb) / 16383.0
        if mapping.control == "pitch_bend":
            return message.value / 16383.0
        return message.value / 127.0

    def _absolute(self, mapping: Mapping, spec: ParamSpec, state: _State, x: float) -> None:
        low, high = spec.min, spec.max
        if low is None or high is None or high <= low:
            return
        current = self.target.registry.get(spec.id)
        if state.last_set is not None and current != state.last_set:
            state.engaged = False  # moved elsewhere since: take it over again
            state.target, state.last_set = None, current
        previous, state.position = state.position, x
        if mapping.takeover and not state.engaged:
            here = (float(current) - low) / (high - low)
            crossed = previous is not None and (previous - here) * (x - here) <= 0.0
            if not (crossed or abs(x - here) <= TAKEOVER_NEAR):
                return
        state.engaged = True
        value = low + x * (high - low)
        if spec.type == "int":
            self._write(spec, state, round(value))
        elif spec.type == "bool":
            self._write(spec, state, x >= 0.5)
        else:
            self._glide(mapping, spec, state, value)

    def _relative(self, mapping: Mapping, spec: ParamSpec, state: _State, steps: int) -> None:
        current = self.target.registry.get(spec.id)
        if state.last_set is not None and current != state.last_set:
            state.target, state.last_set = None, current
        low, high = spec.min, spec.max
        if mapping.step is not None:
            step = mapping.step
        elif spec.type == "int":
            step = 1.0
        elif low is not None and high is not None:
            step = (high - low) / 127.0
        else:
            step = 0.01
        base = state.target if state.target is not None else float(current)
        value = base + steps * step
        value = max(low, value) if low is not None else value
        value = min(high, value) if high is not None else value
        if spec.type == "int":
            self._write(spec, state, round(value))
        elif spec.type == "float":
            self._glide(mapping, spec, state, value)

    def _pad(self, mapping: Mapping, spec: ParamSpec, state: _State, pressed: bool) -> None:
        press = pressed and not state.pressed
        state.pressed = pressed
        current = self.target.registry.get(spec.id)
        low, high = spec.min, spec.max
        if spec.type == "bool":
            if mapping.mode == "hold":
                self._write(spec, state, pressed)
            elif press:
                self._write(spec, state, not current)
        elif spec.type == "int" and press:
            value = int(current) + int(mapping.step or 1)
            if high is not None and value > high:
                value = int(low) if low is not None else int(high)
            if low is not None and value < low:
                value = int(high) if high is not None else int(low)
            self._write(spec, state, value)
        elif spec.type == "float" and low is not None and high is not None:
            if mapping.mode == "hold":
                self._write(spec, state, high if pressed else low)
            elif press:
                self._write(spec, state, low if current >= (low + high) / 2 else high)

    def _glide(self, mapping: Mapping, spec: ParamSpec, state: _State, value: float) -> None:
        state.target = value
        if mapping.smoothing <= 0.0:
            self._write(spec, state, value)

    def _write(self, spec: ParamSpec, state: _State, value: Value) -> None:
        try:
            self.target.set_live(spec.id, value)
        except SandboxError:
            return
        state.last_set = self.target.registry.get(spec.id)
        if self.on_value is not None:
            self.on_value(spec.id, state.last_set)

    # -- each frame ------------------------------------------------------------------------
    def update(self) -> None:
        """Once a frame after the messages: smoothed values move on; a gesture that ended
        becomes one undo step."""
        now = self.now()
        seconds = 0.0 if self._last_update is None else min(now - self._last_update, MAX_STEP_S)
        self._last_update = now
        registry = self.target.registry
        for mapping in self.mappings:
            state = self._states.get(mapping.source)
            if state is None or state.target is None or mapping.param not in registry.specs:
                continue
            spec = registry.specs[mapping.param]
            current = float(registry.get(spec.id))
            if state.last_set is not None and current != state.last_set:
                state.target, state.engaged = None, False  # someone else moved it
                continue
            span = (spec.max - spec.min) if spec.min is not None and spec.max is not None else 1.0
            step = smoothing_factor(seconds, mapping.smoothing)
            value = current + (state.target - current) * step
            if abs(state.target - value) <= SETTLED * max(span, 1e-9):
                value, state.target = state.target, None
            self._write(spec, state, _tidy(value))
        if self._last_move is not None and now - self._last_move >= GESTURE_IDLE_S:
            self._last_move = None
            self.target.commit_live()

    def position(self, param_id: str) -> float | None:
        """Where the control of a parameter is (0..1) while it has not taken the value over."""
        mapping = self.mapping_for(param_id)
        if mapping is None or mapping.mode != ABSOLUTE:
            return None
        state = self._states.get(mapping.source)
        return None if state is None or state.engaged else state.position

    def engaged(self, param_id: str) -> bool:
        mapping = self.mapping_for(param_id)
        state = None if mapping is None else self._states.get(mapping.source)
        return bool(state and state.engaged)


def _default_mode(spec: ParamSpec, control: str) -> str | None:
    """A new mapping's mode: pads toggle a bool and step an int; faders and knobs are absolute
    (an unranged number has nothing to map a position onto: None)."""
    if control == "note":
        return "step" if spec.type == "int" else "toggle"
    if spec.type == "bool":
        return "toggle"
    ranged = spec.min is not None and spec.max is not None and spec.max > spec.min
    return ABSOLUTE if ranged else None


def _tidy(number: float) -> float:
    """Seven significant digits, as the panel's widgets keep (presets read 0.65, not 0.6499…)."""
    return float(f"{number:.7g}")
