"""The panel's key commands (docs/keys.md): what the key button beside a slider, Alt+click on
the slider, a drag of an animated slider, previous/next key and "remove animation" do. No GL
and no ImGui: the parameters panel only calls these, so every command is tested without a
window.

Edits go through the timeline editor (`sandbox.live.timeline_editor`) into the scene files, so each
is one step of the workbench's undo history (a slider drag too, from mouse-down to release)
and is written to its file when it ends, exactly like an event edit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sandbox.core.params import ParamSpec, Value
from sandbox.files.key_edit import SAME_TIME_S, NewKey, remove_keys, set_key
from sandbox.files.scene_edit import SceneEdit
from sandbox.timeline.keys import STEP, KeyTrack, typed_value

VALUE_PER_LANE = 0.1  # a key's value drag: a tenth of the parameter's range per lane height


@dataclass(frozen=True)
class KeyState:
    """Where a parameter's keys are from the playhead: one here, some before, some after."""

    here: bool = False
    before: bool = False
    after: bool = False

    @property
    def animated(self) -> bool:
        return self.here or self.before or self.after


def components(spec: ParamSpec, value: Value) -> tuple[float, ...]:
    """A parameter's value as a key's numbers."""
    if isinstance(value, tuple):
        return tuple(float(v) for v in value)
    return (float(value),)


def animatable(spec: ParamSpec) -> bool:
    """A uniform parameter (a bake one is baked once at load) that is not a seed."""
    return spec.kind == "uniform" and not spec.is_seed


class KeyEditor:
    """Key commands on the workbench `wb` (its engine, clock, timeline editor and notice)."""

    def __init__(self, wb: Any):
        self.wb = wb
        self._dragging: str | None = None
        self._value_drag: tuple[float, tuple[float, ...]] | None = None  # time, value at start
        # Where the panel drew each key button ("key:ID"), slider ("ID"), group header
        # ("group:NAME") and its filter field ("filter") last frame, in window points, for
        # the status file (tests click them; 0, 0, 0, 0: scrolled out of sight).
        self.drawn: dict[str, tuple[float, float, float, float]] = {}

    # -- what there is ---------------------------------------------------------------------
    def _track(self, param_id: str) -> Any:
        timeline = self.wb.engine.timeline
        return timeline.keys.get(param_id) if timeline is not None else None

    def state(self, param_id: str, t: float | None = None) -> KeyState:
        track = self._track(param_id)
        if track is None:
            return KeyState()
        t = self.wb.clock.time if t is None else t
        times = [k.time for k in track.keys]
        return KeyState(
            any(abs(k - t) < SAME_TIME_S for k in times),
            any(k < t - SAME_TIME_S for k in times),
            any(k > t + SAME_TIME_S for k in times),
        )

    def value(self, spec: ParamSpec, t: float | None = None) -> Value | None:
        """The animated value at t (the playhead), or None when the parameter has no keys."""
        track = self._track(spec.id)
        if track is None:
            return None
        return typed_value(spec, track.value(self.wb.clock.time if t is None else t))

    # -- edits -----------------------------------------------------------------------------
    def key_here(self, spec: ParamSpec, value: Value) -> bool:
        """The key button (or Alt+click): a key of `value` at the playhead, which animates
        the parameter if it was not; one undo step, written at once."""
        return self._set(spec, value, f"key {spec.id}", from_gesture_start=False)

    def begin_drag(self, spec: ParamSpec) -> None:
        """Mouse-down on an animated slider: the drag writes the key at the playhead."""
        self.end_drag()
        self._dragging = spec.id
        self.wb.events.begin_gesture(f"key {spec.id}")

    def drag_to(self, spec: ParamSpec, value: Value) -> bool:
        """The slider's new value during a drag (or one change without a drag)."""
        if self._dragging != spec.id:
            return self.key_here(spec, value)
        return self._set(spec, value, f"key {spec.id}", from_gesture_start=True)

    def end_drag(self) -> None:
        """Mouse released: the drag is one undo step, written to its file now."""
        if self._dragging is not None:
            self._dragging = None
            self._value_drag = None
            self.wb.events.end_gesture()

    def begin_value_drag(self, spec: ParamSpec, time: float) -> None:
        """Ctrl+drag of a key's diamond on the timeline: its value follows the mouse up and
        down, one undo step on release (`end_drag`)."""
        self.end_drag()
        track = self._track(spec.id)
        key = (
            next((k for k in track.keys if abs(k.time - time) < SAME_TIME_S), None)
            if track
            else None
        )
        if key is None:
            return
        self._dragging = spec.id
        self._value_drag = (time, key.value)
        self.wb.events.begin_gesture(f"value of the key of {spec.id} at {time:.2f} s")

    def value_drag_to(self, spec: ParamSpec, rise: float) -> bool:
        """The mouse has risen `rise` lanes' heights since the drag began: the key's value
        moves by `rise` × VALUE_PER_LANE of the parameter's range (or of 1 when it has none),
        every component alike, clamped to the range."""
        if self._dragging != spec.id or self._value_drag is None:
            return False
        time, value = self._value_drag
        span = (spec.max - spec.min) if spec.min is not None and spec.max is not None else 1.0
        low = -float("inf") if spec.min is None else spec.min
        high = float("inf") if spec.max is None else spec.max
        moved = tuple(min(max(v + rise * VALUE_PER_LANE * span, low), high) for v in value)
        key = NewKey(time, moved)  # the key there: its value changes, its easing stays
        events = self.wb.events
        scene = events.scene_at(time)
        if scene is None:
            return False
        path = scene.path

        def change(text: str) -> SceneEdit:
            return set_key(text, path, spec.id, key, events.tempo)

        return events.edit_file(path, change, f"value of {spec.id}", from_gesture_start=True)

    def jump(self, param_id: str, direction: int) -> bool:
        """Move the playhead to the parameter's previous (-1) or next (+1) key."""
        track = self._track(param_id)
        t = self.wb.clock.time
        if track is None:
            self.wb.notice = f"{param_id} has no keys"
            return False
        times = [k.time for k in track.keys]
        found = (
            [k for k in times if k < t - SAME_TIME_S]
            if direction < 0
            else [k for k in times if k > t + SAME_TIME_S]
        )
        if not found:
            self.wb.notice = f"no key of {param_id} {'before' if direction < 0 else 'after'} here"
            return False
        self.wb.seek(max(found) if direction < 0 else min(found))
        return True

    def remove_animation(self, param_id: str) -> bool:
        """Every key of the parameter removed (it is its tuned value again), one undo step."""
        events = self.wb.events
        if self._track(param_id) is None:
            return False
        events.begin_gesture(f"remove animation of {param_id}")
        for scene in events.scenes():
            path = scene.path

            def change(text: str, path: Any = path) -> SceneEdit:
                return remove_keys(text, path, param_id, None, events.tempo)

            if not events.edit_file(path, change, f"remove animation of {param_id}"):
                events.cancel_gesture()
                return False
        events.end_gesture()
        self.wb.notice = f"{param_id}: animation removed"
        return True

    def _set(self, spec: ParamSpec, value: Value, label: str, from_gesture_start: bool) -> bool:
        events = self.wb.events
        t = self.wb.clock.time
        scene = events.scene_at(t)
        if scene is None:
            self.wb.notice = "no scene to key in (see the console)"
            return False
        t = min(max(t, scene.start), scene.end)
        step = STEP if spec.type in ("int", "bool") else None
        key = NewKey(t, components(spec, value), step)
        path = scene.path

        def change(text: str) -> SceneEdit:
            return set_key(text, path, spec.id, key, events.tempo)

        return events.edit_file(path, change, label, from_gesture_start)


def curve_samples(
    track: KeyTrack, start: float, end: float, count: int
) -> list[tuple[float, tuple[float, ...]]]:
    """`count` points (time, each component scaled to 0..1 over the keys' own range) of a
    track's value from `start` to `end`: the curve the timeline draws in its lane."""
    values = [k.value for k in track.keys]
    low = [min(v[c] for v in values) for c in range(len(values[0]))]
    high = [max(v[c] for v in values) for c in range(len(values[0]))]
    points = []
    for i in range(count):
        t = start + (end - start) * i / max(count - 1, 1)
        value = track.value(t)
        points.append(
            (
                t,
                tuple(
                    (x - a) / (b - a) if b > a else 0.5
                    for x, a, b in zip(value, low, high, strict=True)
                ),
            )
        )
    return points
