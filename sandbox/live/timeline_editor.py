"""The timeline editor's commands: what a drag on an event bar, a field of the Event panel, the
add and delete buttons and the camera key do. No GL and no ImGui: the panel
(`sandbox.live.ui.timeline_panel`) only calls these, so every edit is tested without a window.

Edits go through the one edit layer (`sandbox.files.scene_edit`) into the engine's scene session
(texts in memory, each parsed once: `sandbox.files.scene_session`), handing over the Scene each
edit validated; the engine rebuilds its timeline from the session at once, so the next frame
shows the edit. Each edit is one step of the workbench's undo history (a drag
too: from mouse-down to release). Saving: every finished edit — a drag released, a field
committed, an event added or deleted, a camera key, an undo or redo — is written to its scene
file at once, and nothing is written while a drag is under way. So the files on disk (what the
person's editor, `sandbox check` and version control see) always show what the window shows,
and no second recovery mechanism is needed for scene edits; Ctrl+S saves the preset and retries
a scene write that failed.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from sandbox.core.errors import Problem, SandboxError, SceneError
from sandbox.core.project import Project
from sandbox.files.key_edit import NewKey, replace_keys
from sandbox.files.scene_edit import (
    At,
    EventRow,
    NewEvent,
    SceneEdit,
    TempoMapLike,
    add_event,
    edit_event,
    read_events,
    remove_event,
)
from sandbox.files.scene_session import SceneSession
from sandbox.files.scenes import BarBeat
from sandbox.timeline.actions import ACTIONS, ActionSpec
from sandbox.timeline.model import GLOBAL_TARGETS, TYPE_CHANNELS
from sandbox.timeline.state import WorldState


class EditorHost(Protocol):
    """All the editor knows of the workbench that owns it (sandbox.live.workbench.Workbench):
    it reaches the engine, the clock and the files through these alone."""

    notice: str

    @property
    def scene_session(self) -> SceneSession: ...  # the engine's scene texts

    @property
    def tempo(self) -> TempoMapLike | None: ...  # the music's, None without music

    @property
    def timeline(self) -> Any: ...  # the engine's last good Timeline (identity = its version)

    @property
    def playhead(self) -> float: ...

    @property
    def duration(self) -> float: ...

    @property
    def project(self) -> Project: ...

    def world(self, t: float) -> WorldState | None: ...

    def reload_scenes(self) -> None: ...  # the engine's timeline from the session's texts

    def push_files_step(self, label: str, files: list[FileChange]) -> None: ...

    def camera_override(self) -> Any: ...


MIN_SNAP_SPACING_PX = 6.0  # beats closer than this on screen: snap to bars instead
FREE_SNAP_S = 0.1  # without music, times snap to tenths of a second
KEY_TOLERANCE_S = 1.0 / 120.0  # half a frame at 60 fps: an event "ends at the playhead"
NEW_EVENT_S = 2.0  # length of an added event where there is no music (else one bar)
RESCUE_FOLDER = "unsaved-scenes"  # under the project's cache, for edits that could not be saved
DragMode = str  # "move", "start" or "end"


@dataclass(frozen=True)
class EventKey:
    """Which event: its scene file and its place among the file's [[events]] tables."""

    path: Path
    index: int


@dataclass(frozen=True)
class FileChange:
    """A scene file's text before and after one undoable step."""

    path: Path
    before: str
    after: str


@dataclass(frozen=True)
class SceneEvents:
    """One scene file as the editor shows it: its span, events and the targets it has."""

    path: Path
    name: str
    start: float
    end: float
    rows: tuple[EventRow, ...]
    targets: Mapping[str, str]  # target id -> type (objects of the scene and the globals)
    problems: tuple[Problem, ...] = ()


@dataclass(frozen=True)
class Bar:
    """Where an event is drawn: its lane (one per target) and level within the lane (events
    of one target that overlap on screen are stacked)."""

    row: EventRow
    lane: int
    level: int

    @property
    def key(self) -> EventKey:
        return EventKey(self.row.path, self.row.index)


@dataclass(frozen=True)
class LaneLayout:
    """Lanes (target names, levels each) and the bars on them, for one scale of the bar."""

    targets: tuple[str, ...]
    levels: tuple[int, ...]
    bars: tuple[Bar, ...]


@dataclass
class _Drag:
    key: EventKey
    mode: DragMode
    grab: float  # the time under the mouse when the drag began
    start: float  # the event's span when the drag began (absolute seconds)
    end: float
    has_end: bool
    scene_start: float
    scene_end: float
    applied: tuple[float, float] | None = None


@dataclass
class TimelineEditor:
    """Event editing in the live window; holds the selection and the open drag."""

    wb: EditorHost
    selected: EventKey | None = None
    # Bars drawn in the last frame, by "scene:number": (x, y, width, height) in window points,
    # for the status file (tests drag them with xdotool).
    drawn: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    _drag: _Drag | None = None
    _gesture: dict[Path, str] | None = None  # texts before the open gesture, by file
    _gesture_label: str = ""
    _cache_key: tuple[int, Any] | None = None
    _scenes: list[SceneEvents] = field(default_factory=list)
    _read_cache: dict[Path, tuple[str, Any, SceneEvents]] = field(default_factory=dict)
    _grid_key: Any = None
    _grid: tuple[list[float], list[float]] = ([], [])

    # -- what there is ---------------------------------------------------------------------
    @property
    def session(self) -> SceneSession:
        return self.wb.scene_session

    @property
    def tempo(self) -> TempoMapLike | None:
        return self.wb.tempo

    def scenes(self) -> list[SceneEvents]:
        """Every scene file with its events, from the current (maybe unsaved) texts."""
        key = (self.session.revision, self.wb.timeline)
        old = self._cache_key
        if old is None or key[0] != old[0] or key[1] is not old[1]:
            self._cache_key = key
            self._scenes = [self._read(path) for path in self.session.paths()]
        return self._scenes

    def _read(self, path: Path) -> SceneEvents:
        """One file's events; kept while its text and the music are the same (a drag edits
        one file: the others are not parsed again at each step)."""
        tempo = self.tempo
        try:
            text = self.session.text(path)
            parsed = self.session.parse(path, _bar_beat(tempo))
        except SceneError as exc:
            return SceneEvents(path, path.stem, 0.0, 0.0, (), {}, (exc.problem,))
        known = self._read_cache.get(path)
        if known is not None and known[0] == text and known[1] is tempo:
            return known[2]
        scene, rows, problems = read_events(text, path, tempo, parsed)
        if scene is None:
            found = SceneEvents(path, path.stem, 0.0, 0.0, (), {}, tuple(problems))
        else:
            targets = {t: t for t in GLOBAL_TARGETS}
            targets.update({decl.id: decl.type for decl in scene.objects})
            found = SceneEvents(path, scene.name, scene.start, scene.end, tuple(rows), targets)
        self._read_cache[path] = (text, tempo, found)
        return found

    def rows(self) -> list[EventRow]:
        return [row for scene in self.scenes() for row in scene.rows]

    def row(self, key: EventKey | None) -> EventRow | None:
        """The event `key` names (None when there is no such event now)."""
        if key is None:
            return None
        for scene in self.scenes():
            if scene.path == key.path and 0 <= key.index < len(scene.rows):
                return scene.rows[key.index]
        return None

    def scene_of(self, path: Path) -> SceneEvents | None:
        return next((s for s in self.scenes() if s.path == path), None)

    def scene_at(self, t: float) -> SceneEvents | None:
        """The scene playing at t (the last one started; the first before any)."""
        valid = [s for s in self.scenes() if not s.problems]
        started = [s for s in valid if s.start <= t]
        return started[-1] if started else (valid[0] if valid else None)

    def layout(self, px_per_s: float, min_px: float) -> LaneLayout:
        """Lanes by target (camera, sun, music first, then in order of appearance) and each
        event's level, so that no two bars of a lane overlap at this scale."""
        rows = self.rows()
        order = [t for t in GLOBAL_TARGETS if any(r.target == t for r in rows)]
        order += list(dict.fromkeys(r.target for r in rows if r.target not in order))
        ends: dict[str, list[float]] = {t: [] for t in order}  # right edge (px) per level
        bars = []
        for row in sorted(rows, key=lambda r: (r.start, r.end)):
            left = row.start * px_per_s
            right = max(row.end * px_per_s, left + min_px)
            levels = ends[row.target]
            level = next((i for i, edge in enumerate(levels) if edge <= left), len(levels))
            if level == len(levels):
                levels.append(right)
            levels[level] = right
            bars.append(Bar(row, order.index(row.target), level))
        return LaneLayout(tuple(order), tuple(max(len(ends[t]), 1) for t in order), tuple(bars))

    # -- snapping --------------------------------------------------------------------------
    def snap(self, t: float, px_per_s: float, free: bool = False) -> float:
        """t on the music's grid: the nearest beat, or bar where beats are under
        MIN_SNAP_SPACING_PX apart on screen; tenths of a second without music; t when free."""
        if free:
            return t
        beats, bars = self._beat_grid()
        if not beats:
            return round(t / FREE_SNAP_S) * FREE_SNAP_S
        spacing = (beats[-1] - beats[0]) / max(len(beats) - 1, 1) * px_per_s
        return _nearest(bars if spacing < MIN_SNAP_SPACING_PX and bars else beats, t)

    def _beat_grid(self) -> tuple[list[float], list[float]]:
        tempo = self.tempo
        duration = self.wb.duration
        old = self._grid_key
        if old is None or old[0] is not tempo or old[1] != duration:
            self._grid_key = (tempo, duration)
            lines = tempo.beat_grid(0.0, duration) if tempo is not None else []  # type: ignore[attr-defined]
            self._grid = ([g.seconds for g in lines], [g.seconds for g in lines if g.is_bar_start])
        return self._grid

    # -- selection -------------------------------------------------------------------------
    def select(self, key: EventKey | None) -> None:
        self.selected = key

    # -- drags on the bars -----------------------------------------------------------------
    def begin_drag(self, key: EventKey, mode: DragMode, grab: float) -> None:
        """Mouse-down on a bar (mode "move") or on one of its ends ("start", "end")."""
        self.end_drag()
        row, scene = self.row(key), self.scene_of(key.path)
        if row is None or scene is None:
            return
        self.select(key)
        has_end = row.end_text is not None
        mode = mode if has_end else "move"  # an instant event has no length to change
        self._drag = _Drag(key, mode, grab, row.start, row.end, has_end, scene.start, scene.end)
        self.begin_gesture(f"{'move' if mode == 'move' else 'resize'} {row.ref}")

    def drag_to(self, t: float, px_per_s: float, free: bool = False) -> bool:
        """The mouse is at time t: move or resize the dragged event (snapped unless `free`)."""
        drag = self._drag
        if drag is None:
            return False
        span = self._dragged_span(drag, t, px_per_s, free)
        if span == drag.applied or (drag.applied is None and span == (drag.start, drag.end)):
            return False
        changes: dict[str, Any] = {}
        if drag.mode in ("move", "start"):
            changes["start"] = At(span[0])
        if drag.has_end and drag.mode in ("move", "end"):
            changes["end"] = At(span[1])
        path, index = drag.key.path, drag.key.index
        # Each step of the drag edits the text it began with, so that the values keep their
        # spelling and a drag back to where it began gives the file back byte for byte.
        base = self._gesture.get(path) if self._gesture else None
        applied = self._apply(
            path,
            lambda text: edit_event(text, path, index, changes, self.tempo),
            self._gesture_label,
            base,
        )
        if applied:
            drag.applied = span
        return applied

    def _dragged_span(
        self, drag: _Drag, t: float, px_per_s: float, free: bool
    ) -> tuple[float, float]:
        low, high = drag.scene_start, drag.scene_end

        def snap(value: float, began: float) -> float:
            """On the grid, or back where the drag began when that is nearer."""
            snapped = self.snap(value, px_per_s, free)
            return began if abs(value - began) < abs(value - snapped) else snapped

        if drag.mode == "start":
            return (min(max(snap(t, drag.start), low), drag.end), drag.end)
        if drag.mode == "end":
            return (drag.start, max(snap(t, drag.end), drag.start))
        start = snap(drag.start + t - drag.grab, drag.start)
        start = min(max(start, low), high)
        return (start, start + drag.end - drag.start if drag.has_end else start)

    def end_drag(self) -> None:
        """Mouse released: the drag is one undo step, written to its file now."""
        if self._drag is not None:
            self._drag = None
            self.end_gesture()

    @property
    def editing(self) -> bool:
        """Is a drag or another gesture under way (its edits not written yet)?"""
        return self._gesture is not None

    # -- edits -----------------------------------------------------------------------------
    def begin_gesture(self, label: str) -> None:
        """What follows until `end_gesture` (a drag, a slider held down) is one undo step,
        written to the file at its end."""
        self.end_gesture()
        self._gesture, self._gesture_label = {}, label

    def end_gesture(self) -> None:
        gesture, self._gesture = self._gesture, None
        if not gesture:
            return
        changes = [FileChange(p, before, self.session.text(p)) for p, before in gesture.items()]
        changes = [c for c in changes if c.before != c.after]
        if changes:
            self.wb.push_files_step(self._gesture_label, changes)
            self._save([c.path for c in changes])

    def cancel_gesture(self) -> None:
        """Undo what the open gesture changed, without a step."""
        gesture, self._gesture = self._gesture, None
        if gesture:
            for path, before in gesture.items():
                self.session.set_text(path, before)
            self._reload()

    def set_fields(self, key: EventKey, changes: Mapping[str, Any], label: str = "") -> bool:
        """Change fields of an event (see `scene_edit.edit_event`); False (with a notice)
        when the edit is refused."""
        row = self.row(key)
        name = row.ref if row else f"event {key.index + 1}"
        return self._apply(
            key.path,
            lambda text: edit_event(text, key.path, key.index, changes, self.tempo),
            label or f"edit {name}",
        )

    def change_action(self, key: EventKey, action: str) -> bool:
        """A new action for an event: its numbers kept where they still fit (same channel),
        else the channel's value at the event's start; its options defaulted."""
        row, spec = self.row(key), ACTIONS.get(action)
        if row is None or spec is None:
            return False
        old = ACTIONS.get(row.action)
        changes: dict[str, Any] = {"action": action}
        same_channel = old is not None and old.channel == spec.channel
        if not (same_channel and spec.params.accepts(len(row.params))):
            value = self._channel_value(row.target, spec.channel, row.start)
            changes["params"] = default_params(spec, value) or None
        for name, option in spec.options.items():
            if name not in row.options:
                changes[name] = option.default or option.choices[0]
        return self.set_fields(key, changes, f"action of {row.ref}")

    def add_at_playhead(self, target: str | None = None, action: str | None = None) -> bool:
        """A new event starting at the playhead, on `target` (default: the selected event's
        target where this scene has it, else the camera), lasting one bar of the music."""
        t = self.wb.playhead
        scene = self.scene_at(t)
        if scene is None:
            self.wb.notice = "no scene to add an event to (see the console)"
            return False
        selected = self.row(self.selected)
        if target is None:
            target = selected.target if selected and selected.target in scene.targets else "camera"
        kind = scene.targets.get(target)
        if kind is None:
            self.wb.notice = f"{scene.name} has no target '{target}'"
            return False
        if action is None:
            wanted = selected.action if selected else None
            action = wanted if wanted in actions_for(kind) else next(iter(actions_for(kind)), None)
        spec = ACTIONS.get(action) if action else None
        if spec is None:
            self.wb.notice = f"no action can act on {kind} '{target}'"
            return False
        start = min(max(t, scene.start), scene.end)
        event = NewEvent(
            target,
            spec.name,
            At(start),
            At(min(start + self._new_length(start), scene.end)),
            default_params(spec, self._channel_value(target, spec.channel, start)),
            None,
            {k: o.default or o.choices[0] for k, o in spec.options.items()},
        )
        added: list[int] = []

        def change(text: str) -> SceneEdit:
            edit = add_event(text, scene.path, event, self.tempo)
            added.append(edit.index)
            return edit

        if not self._apply(scene.path, change, f"add {target} {spec.name}"):
            return False
        self.select(EventKey(scene.path, added[0]))
        self.wb.notice = f"added {scene.name}:{added[0] + 1} ({target} {spec.name})"
        return True

    def delete_selected(self) -> bool:
        """Delete the selected event."""
        key, row = self.selected, self.row(self.selected)
        if key is None or row is None:
            self.wb.notice = "select an event to delete (click its bar)"
            return False
        ok = self._apply(
            key.path,
            lambda text: remove_event(text, key.path, key.index, self.tempo),
            f"delete {row.ref}",
        )
        if ok:
            self.select(None)
            self.wb.notice = f"deleted {row.ref} ({row.target} {row.action})"
        return ok

    def camera_key(self) -> bool:
        """K: the free camera's place and aim become camera events ending at the playhead —
        the move_to and look_at under the playhead are updated, or new ones added from where
        the previous ones end — as one undo step."""
        camera = self.wb.camera_override()
        if camera is None:
            self.wb.notice = "place the free camera first (drag on the picture), then press K"
            return False
        t = self.wb.playhead
        scene = self.scene_at(t)
        if scene is None:
            self.wb.notice = "no scene to key the camera in (see the console)"
            return False
        self.begin_gesture(f"camera key at {t:.2f} s")
        for action, value in (("move_to", camera.position), ("look_at", camera.target)):
            if not self._key(scene, t, action, tuple(round(v, 4) for v in value)):
                self.cancel_gesture()  # both events or neither; the notice says why
                return False
        self.end_gesture()
        self.wb.notice = f"camera key at {t:.2f} s in {scene.name}"
        return True

    def _key(self, scene: SceneEvents, t: float, action: str, value: tuple[float, ...]) -> bool:
        scene = self.scene_of(scene.path) or scene  # the first key changed the rows
        keyed = [r for r in scene.rows if r.target == "camera" and r.action == action]
        # Under the playhead: begun before it and not ended before it (one starting at the
        # playhead is not: keying it would squash it to nothing).
        under = [r for r in keyed if r.start + KEY_TOLERANCE_S < t <= r.end + KEY_TOLERANCE_S]
        if under:
            row = under[-1]  # the last one started wins the channel
            changes: dict[str, Any] = {"params": value}
            if row.end_text is not None and abs(row.end - t) > KEY_TOLERANCE_S:
                changes["end"] = At(max(t, row.start))
            return self.set_fields(EventKey(scene.path, row.index), changes, "camera key")
        start = max([r.end for r in keyed if r.end <= t] or [scene.start])
        event = NewEvent("camera", action, At(start), At(t), value)
        return self._apply(
            scene.path, lambda text: add_event(text, scene.path, event, self.tempo), "camera key"
        )

    # -- keys ----------------------------------------------------------------------------
    def replace_keys(
        self,
        param_id: str,
        keys: Sequence[NewKey],
        span: tuple[float, float],
        label: str = "",
    ) -> bool:
        """Replace `param_id`'s keys whose time is in `span` (absolute seconds, both ends
        included) by `keys` (absolute times, all inside `span`), in every scene file the span
        crosses, as ONE step of Ctrl+Z/Y, written to the files at once (a MIDI recording, a
        Rocket import, a curve redrawn). A key goes to the scene playing at its time (at a
        boundary, the scene that starts there); keys of the parameter outside the span and
        the rest of each file stay byte for byte. An empty `keys` clears the span. Validated
        as `sandbox check` does: False, with the reason in `wb.notice`, when refused, and then
        nothing has changed."""
        low, high = span
        valid = [s for s in self.scenes() if not s.problems]
        crossed = [s for s in valid if s.start <= high and s.end >= low]
        owners: dict[Path, list[NewKey]] = {s.path: [] for s in crossed}
        for key in sorted(keys, key=lambda k: k.time):
            playing = [s for s in valid if s.start <= key.time <= s.end]
            if not playing or playing[-1].path not in owners:
                self.wb.notice = f"key at {key.time:g} s: no scene of the span plays then"
                return False
            owners[playing[-1].path].append(key)
        self.begin_gesture(label or f"keys of {param_id}")
        for scene in crossed:
            part = (max(low, scene.start), min(high, scene.end))
            mine = owners[scene.path]
            path = scene.path

            def change(
                text: str, path: Path = path, mine: list[NewKey] = mine, part: Any = part
            ) -> SceneEdit:
                return replace_keys(text, path, param_id, mine, part, self.tempo)

            if not self._apply(path, change, self._gesture_label):
                self.cancel_gesture()
                return False
        self.end_gesture()
        return True

    def _new_length(self, t: float) -> float:
        _, bars = self._beat_grid()
        i = bisect_left(bars, t + 1e-6)
        if 0 < i < len(bars):
            return bars[i] - bars[i - 1]
        return NEW_EVENT_S

    def _channel_value(self, target: str, channel: str, t: float) -> Any:
        """The value a target's channel has at t (for a new event's numbers), or None."""
        world = self.wb.world(t)
        if world is None:
            return None
        if target == "camera":
            return getattr(world.camera, channel, None)
        if target == "sun":
            sun = world.sun
            if channel == "position":
                return tuple(d * sun.distance for d in sun.direction)
            return {"scale": sun.size, "opacity": sun.opacity}.get(channel)
        state = world.objects.get(target)
        return getattr(state, channel, None) if state is not None else None

    # -- files -----------------------------------------------------------------------------
    def _apply(
        self, path: Path, change: Callable[[str], SceneEdit], label: str, base: str | None = None
    ) -> bool:
        """Run one edit of a file's text (of `base` instead of the current text when given):
        shown at once; one undo step and saved unless a gesture is open. False when refused
        (the notice says why)."""
        if path in self.session.conflicts:
            self.wb.notice = f"{self._name(path)} changed on disk: keep yours or take theirs first"
            return False
        try:
            before = self.session.text(path)
            edit = change(before if base is None else base)
        except SandboxError as exc:
            self.wb.notice = str(exc)
            return False
        after = edit.text
        if after == before:
            return True  # valid, and nothing to record
        self.session.set_text(path, after, edit.parsed, _bar_beat(self.tempo))
        self._reload()
        if self._gesture is not None:
            self._gesture.setdefault(path, before)
        else:
            self.wb.push_files_step(label, [FileChange(path, before, after)])
            self._save([path])
        return True

    def edit_file(
        self,
        path: Path,
        change: Callable[[str], SceneEdit],
        label: str,
        from_gesture_start: bool = False,
    ) -> bool:
        """One edit of a scene file's text through the editor (shown at once; one undo step,
        saved, unless a gesture is open); with `from_gesture_start`, of the text the open
        gesture began with, so the steps of a drag replace each other. False when refused."""
        base = self._gesture.get(path) if from_gesture_start and self._gesture else None
        return self._apply(path, change, label, base)

    def restore(self, texts: Sequence[tuple[Path, str, str]], label: str) -> bool:
        """Undo/redo: each file from its expected current text to another; refused (False,
        with a notice) when a file no longer holds what the step left in it."""
        self.end_drag()
        self.end_gesture()
        for path, current, _ in texts:
            try:
                now = self.session.text(path)
            except SceneError:
                now = None
            if now != current or path in self.session.conflicts:
                self.wb.notice = f"cannot {label}: {self._name(path)} changed since"
                return False
        for path, _, new in texts:
            self.session.set_text(path, new)
        self._reload()
        self._save([path for path, _, _ in texts])
        if self.row(self.selected) is None:
            self.select(None)
        return True

    def save_all(self) -> bool:
        """Ctrl+S: write every scene file with unsaved edits (after a failed write)."""
        return self._save(list(self.session.unsaved()))

    def _save(self, paths: Sequence[Path]) -> bool:
        ok = True
        for path in paths:
            if self.session.save(path):
                continue
            ok = False
            if path in self.session.conflicts:
                self.wb.notice = self._conflict_notice(path)
            else:
                self.wb.notice = self.session.write_errors.get(path, "not saved")
        return ok

    def _reload(self) -> None:
        self.wb.reload_scenes()

    def disk_changed(self, paths: set[Path]) -> None:
        """Before the engine reloads: files the watcher reported; unsaved edits of a file
        changed on disk become a conflict (and stay in the picture until it is resolved)."""
        for path in sorted(paths):
            if self.session.disk_changed(path) == "conflict":
                self.end_drag()
                self.wb.notice = self._conflict_notice(path)

    def resolve(self, path: Path, keep_mine: bool) -> bool:
        """The person's answer to a conflict: keep their own edits or take the disk's."""
        try:
            kept = self.session.resolve(path, keep_mine)
        except OSError as exc:
            self.wb.notice = f"cannot resolve the conflict of {self._name(path)}: {exc}"
            return False
        self._reload()
        other = "the file on disk" if keep_mine else "your edits"
        where = f"{other} kept as {self._name(kept)}" if kept else "the file had been deleted"
        self.wb.notice = f"{'kept yours' if keep_mine else 'took theirs'}: {where}"
        if self.row(self.selected) is None:
            self.select(None)
        return True

    def rescue_unsaved(self) -> list[Path]:
        """Scene edits that could not be saved (a failed write, an open conflict), copied
        under the project's cache: the recovery hooks call it, at exit too."""
        if not self.session.unsaved():
            return []
        return self.session.rescue(self.wb.project.cache / RESCUE_FOLDER)

    def _conflict_notice(self, path: Path) -> str:
        name = self._name(path)
        return f"{name} changed on disk while you had unsaved edits: keep yours or take theirs"

    def _name(self, path: Path) -> str:
        return self.wb.project.relative(path)


def actions_for(target_type: str) -> list[str]:
    """The actions that can act on a target of this type, in the registry's order."""
    channels = TYPE_CHANNELS.get(target_type, ())
    return [name for name, spec in ACTIONS.items() if spec.channel in channels]


def targets_for(action: str, targets: Mapping[str, str]) -> list[str]:
    """The targets of a scene (id -> type) that `action` can act on."""
    spec = ACTIONS.get(action)
    if spec is None:
        return list(targets)
    return [t for t, kind in targets.items() if spec.channel in TYPE_CHANNELS.get(kind, ())]


def default_params(spec: ActionSpec, value: Any) -> tuple[float, ...]:
    """Numbers for a new event of `spec`: the channel's current `value` where it fits the
    action's numbers (no jump when the event starts), else the schema's defaults and the
    lowest in-range number for each required one."""
    schema = spec.params
    names = schema.names
    if schema.repeat:
        if isinstance(value, tuple) and len(value) == schema.repeat:
            return tuple(float(v) for v in value)
        return (0.0,) * schema.repeat * schema.min_groups
    if isinstance(value, tuple) and len(value) == len(names) and names:
        return tuple(float(v) for v in value)
    required = len(names) - len(schema.defaults)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and required == 1:
        return (float(value),)
    numbers = []
    for name in names[:required]:
        low, high = schema.ranges.get(name, (-math.inf, math.inf))
        numbers.append(min(max(0.0, low), high))
    return tuple(numbers)


def _bar_beat(tempo: TempoMapLike | None) -> BarBeat | None:
    """The reader of "bar:beat" times that scenes are parsed with (one per song)."""
    return tempo.bar_beat_to_seconds if tempo is not None else None


def _nearest(grid: list[float], t: float) -> float:
    i = bisect_left(grid, t)
    candidates = grid[max(i - 1, 0) : i + 1]
    return min(candidates, key=lambda g: abs(g - t)) if candidates else t
