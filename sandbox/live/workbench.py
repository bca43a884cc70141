"""The command layer: everything a click, key or drag in the live window does.

The ImGui panels and the window's event handlers only call these methods, so every action —
transport, parameters, undo/redo, presets, the recovery file, screenshots, the free camera — is
testable without a window or GL. Commands that can fail because of the user (a bad preset file,
a full disk) never raise: they return False and leave a one-line `notice` for the panel.

Undo: a command is one step; a drag is one step too (`begin_edit` on mouse-down, `set_param`
while dragging, `end_edit` on release). Timeline edits (`events`, a `TimelineEditor`) share the
history: their steps hold scene file texts. Recovery: unsaved changes go to
`<preset>.recovery.toml` next to the preset, ~1 s after the last change and at exit or crash;
a clean save deletes it; on start a recovery file newer than the preset is offered.
"""

from __future__ import annotations

import atexit
import contextlib
import random
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

from sandbox.core.atomic import write_atomic
from sandbox.core.errors import Problem, SandboxError
from sandbox.core.params import Registry, Value
from sandbox.core.project import Project
from sandbox.files.presets import Preset, load_preset, preset_text, preset_values
from sandbox.files.scene_session import SceneSession
from sandbox.live import shortcuts
from sandbox.live.clock import Clock, LoopRegion
from sandbox.live.free_camera import FreeCamera
from sandbox.live.key_editor import KeyEditor
from sandbox.live.midi.controls import Incoming, MidiControls
from sandbox.live.midi.recording import Recording
from sandbox.live.timeline_editor import FileChange, TimelineEditor
from sandbox.timeline.state import CameraState, WorldState

RECOVERY_DEBOUNCE_S = 1.0
SEED_RANGE = (0, 2**31 - 1)  # for seeds declared without a range
HISTORY_LIMIT = 500


class EngineLike(Protocol):
    """What the workbench needs of `sandbox.engine.engine.Engine` (a fake with these is enough)."""

    project: Project
    registry: Registry
    preset: Preset
    preset_path: Path
    song: Any  # sandbox.audio.midi.Song, or None without music
    scene_session: SceneSession  # the scene files' texts, edited by the timeline editor

    @property
    def duration(self) -> float: ...

    @property
    def timeline(self) -> Any: ...

    def load_scenes(self) -> bool: ...

    def files_changed(self, paths: set[Path]) -> list[str]: ...

    def world(self, t: float) -> WorldState | None: ...

    def save_preset(self, path: Path | None = None) -> Path: ...

    def load_preset(self, path: Path) -> None: ...

    def reload_everything(self) -> None: ...

    def problems(self) -> list[Problem]: ...


@dataclass(frozen=True)
class SceneSpan:
    """A scene as the transport shows it: index in play order, name and absolute span."""

    index: int
    name: str
    start: float
    end: float


@dataclass
class Step:
    """One undoable change: (id, value before, value after) for each parameter it touched,
    and the text before and after of each scene file it edited."""

    label: str
    changes: list[tuple[str, Value, Value]]
    files: list[FileChange] = field(default_factory=list)


@dataclass
class _OpenEdit:
    param_id: str
    before: Value


# The live view's render scales, largest first (the transport's choice and the R key's cycle).
PREVIEW_SCALES = (1.0, 0.75, 0.5, 0.25)


def preview_label(scale: float) -> str:
    """How the panel names a preview scale: `all`, `3/4`, `1/2`, `1/4`."""
    return {1.0: "all", 0.75: "3/4", 0.5: "1/2", 0.25: "1/4"}[scale]


def preview_size(size: tuple[int, int], scale: float) -> tuple[int, int]:
    """The render size of a view of `size` pixels at preview `scale` (at least 1x1)."""
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


@dataclass
class Workbench:
    """Commands over an engine and a clock; holds the live window's UI state that is not ImGui's."""

    engine: EngineLike
    clock: Clock
    now: Callable[[], float] = time.monotonic
    rng: random.Random = field(default_factory=random.Random)
    panel_visible: bool = True
    quit_requested: bool = False
    notice: str = ""
    locked: set[str] = field(default_factory=set)
    camera: FreeCamera = field(default_factory=FreeCamera)
    recovery_offer: Path | None = None
    _undo: list[Step] = field(default_factory=list)
    _redo: list[Step] = field(default_factory=list)
    _edit: _OpenEdit | None = None
    _scrub_resume: bool | None = None
    _last_change: float | None = None  # when the values last changed, not yet in recovery
    _screenshot: Path | None = None
    _shots: int = 0
    preview_scale: float = 1.0  # of the view's size the live intro renders at (PREVIEW_SCALES)
    _live: dict[str, Value] = field(default_factory=dict)  # before-values of controller changes
    events: TimelineEditor = field(init=False)
    keys: KeyEditor = field(init=False)  # the panel's key buttons (docs/keys.md)
    midi: MidiControls = field(init=False)
    recording: Recording = field(init=False)  # MIDI recorded into keys

    def __post_init__(self) -> None:
        self.events = TimelineEditor(self)
        self.keys = KeyEditor(self)
        self.midi = MidiControls(self.engine.project.midi_mappings, self, self.now)
        self.recording = Recording(self)
        self.midi.on_value = self.recording.sample

    # -- transport -------------------------------------------------------------------------
    # The timeline editor's keys (sandbox/live/shortcuts.py): on the editor, through the workbench.
    def camera_key(self) -> Any:
        return self.events.camera_key()

    def add_event_at_playhead(self) -> Any:
        return self.events.add_at_playhead()

    def delete_selected_event(self) -> Any:
        return self.events.delete_selected()

    # -- what the timeline editor sees (its EditorHost) ---------------------------------------
    @property
    def scene_session(self) -> SceneSession:
        return self.engine.scene_session

    @property
    def tempo(self) -> Any:
        song = self.engine.song
        return song.tempo_map if song is not None else None

    @property
    def timeline(self) -> Any:
        return self.engine.timeline

    @property
    def playhead(self) -> float:
        return self.clock.time

    @property
    def duration(self) -> float:
        return self.clock.duration

    @property
    def project(self) -> Project:
        return self.engine.project

    def world(self, t: float) -> WorldState | None:
        return self.engine.world(t)

    def reload_scenes(self) -> None:
        """The engine's timeline again from the scene session (after an edit of its texts)."""
        self.engine.load_scenes()
        self.sync_duration()

    def sync_duration(self) -> None:
        """Follow the engine's duration (it changes when scenes are edited)."""
        self.clock.duration = self.engine.duration
        if self.clock.loop is not None and self.clock.loop.start >= self.clock.duration:
            self.clock.set_loop(None)

    def toggle_play(self) -> None:
        self.clock.toggle()

    def seek(self, t: float) -> None:
        self.clock.seek(t)

    def seek_by(self, seconds: float) -> None:
        self.clock.seek(self.clock.time + seconds)

    def seek_start(self) -> None:
        self.clock.seek(0.0)

    def seek_end(self) -> None:
        self.clock.seek(self.clock.duration)

    def set_speed(self, speed: float) -> None:
        self.clock.set_speed(speed)

    def set_preview_scale(self, scale: float) -> None:
        """Render the live view at `scale` of its size (one of PREVIEW_SCALES), shown stretched
        to the whole view: fewer pixels for a heavy shader on a laptop or software GL."""
        if scale not in PREVIEW_SCALES:
            raise ValueError(f"preview scale {scale} is not one of {PREVIEW_SCALES}")
        self.preview_scale = scale
        self.notice = f"preview at {preview_label(scale)} of the view"

    def cycle_preview_scale(self, back: bool = False) -> None:
        """The next smaller preview scale, after the smallest all of it again (`back`: larger)."""
        index = PREVIEW_SCALES.index(self.preview_scale) + (-1 if back else 1)
        self.set_preview_scale(PREVIEW_SCALES[index % len(PREVIEW_SCALES)])

    def begin_scrub(self) -> None:
        """Mouse-down on the scrub bar: hold the clock still while the mouse moves."""
        if self._scrub_resume is None:
            self._scrub_resume = self.clock.playing
            self.clock.pause()

    def scrub(self, t: float) -> None:
        """Mouse moved on the scrub bar: show time t right away."""
        self.clock.seek(t)

    def end_scrub(self) -> None:
        """Mouse released: carry on playing if it was playing."""
        if self._scrub_resume:
            self.clock.play()
        self._scrub_resume = None

    def set_loop(self, start: float, end: float) -> None:
        """Loop [start, end) (given either way round); an empty region clears the loop."""
        low, high = sorted((max(0.0, start), min(self.clock.duration, end)))
        self.clock.set_loop(LoopRegion(low, high) if high - low > 1e-3 else None)

    def clear_loop(self) -> None:
        self.clock.set_loop(None)

    def scenes(self) -> list[SceneSpan]:
        timeline = self.engine.timeline
        if timeline is None:
            return []
        return [SceneSpan(i, s.name, s.start, s.end) for i, s in enumerate(timeline.scenes)]

    def current_scene(self) -> SceneSpan | None:
        t = self.clock.time
        scenes = self.scenes()
        started = [s for s in scenes if s.start <= t]
        return started[-1] if started else (scenes[0] if scenes else None)

    def jump_to_scene(self, index: int) -> None:
        scenes = self.scenes()
        if 0 <= index < len(scenes):
            self.clock.seek(scenes[index].start)

    def loop_scene(self, index: int) -> None:
        scenes = self.scenes()
        if 0 <= index < len(scenes):
            self.set_loop(scenes[index].start, scenes[index].end)

    def toggle_loop_current_scene(self) -> None:
        """L: loop the scene playing now, or stop looping."""
        scene = self.current_scene()
        if self.clock.loop is not None or scene is None:
            self.clear_loop()
        else:
            self.loop_scene(scene.index)

    # -- parameters ------------------------------------------------------------------------
    @property
    def registry(self) -> Registry:
        return self.engine.registry

    def baseline(self, param_id: str) -> Value:
        """The value in the loaded preset (the default where the preset does not say)."""
        spec = self.registry.spec(param_id)
        return self.engine.preset.values.get(param_id, spec.default)

    def is_modified(self, param_id: str) -> bool:
        return self.registry.get(param_id) != self.baseline(param_id)

    def modified_ids(self) -> list[str]:
        return [spec.id for spec in self.registry if self.is_modified(spec.id)]

    @property
    def dirty(self) -> bool:
        """Are there changes not in the preset file?"""
        return bool(self.modified_ids())

    def begin_edit(self, param_id: str) -> None:
        """Mouse-down on a widget: what follows until `end_edit` is one undo step."""
        self.end_edit()
        self._edit = _OpenEdit(param_id, self.registry.get(param_id))

    def end_edit(self) -> None:
        """Mouse released: commit the open edit as one step (none when nothing changed)."""
        edit, self._edit = self._edit, None
        if edit is not None and edit.param_id in self.registry.specs:
            after = self.registry.get(edit.param_id)
            if after != edit.before:
                self._push(Step(f"set {edit.param_id}", [(edit.param_id, edit.before, after)]))

    def set_param(self, param_id: str, value: Any) -> bool:
        """Set one value (validated); one undo step unless a drag on it is open."""
        try:
            before = self.registry.get(param_id)
            changed = self.registry.set(param_id, value)
        except SandboxError as exc:
            return self._fail(exc)
        if changed:
            self._changed()
            if self._edit is None or self._edit.param_id != param_id:
                after = self.registry.get(param_id)
                self._push(Step(f"set {param_id}", [(param_id, before, after)]))
        return changed

    def set_live(self, param_id: str, value: Any) -> bool:
        """A value from a controller: no undo step each time; `commit_live` makes the changes
        since the last commit one step (the controls call it when they have been still)."""
        before = self.registry.get(param_id)
        changed = self.registry.set(param_id, value)
        if changed:
            self._live.setdefault(param_id, before)
            self._changed()
        return changed

    def commit_live(self) -> None:
        """The controller changes so far as one undo step; what was recorded becomes keys
        instead (one step each, `Recording.finish`)."""
        live, self._live = self._live, {}
        recorded = self.recording.held
        self.recording.finish(live)
        changes = [
            (pid, before, self.registry.get(pid))
            for pid, before in live.items()
            if pid not in recorded
            and pid in self.registry.specs
            and self.registry.get(pid) != before
        ]
        if changes:
            self._push(Step("MIDI " + ", ".join(pid for pid, _, _ in changes), changes))

    def recall_preset(self, name: str) -> bool:
        """A pad's preset, by file name in the project's presets/ folder."""
        return self.load(self.engine.project.presets / name)

    def toggle_recording(self) -> None:
        """Ctrl+R: arm recording (moving a mapped control while playing writes its keys)."""
        self.recording.toggle()

    def toggle_midi_learn(self) -> None:
        """The learn key: clicking a slider then arms it for the next control that moves."""
        self.midi.toggle_learn_mode()

    def midi_frame(self, messages: Iterable[Incoming]) -> None:
        """Once a frame, on the GL thread: the messages that arrived, then smoothing."""
        for message in messages:
            self.midi.feed(message)
        self.midi.update()
        if self.midi.notice:
            self.notice, self.midi.notice = self.midi.notice, ""

    def reset_param(self, param_id: str, to_default: bool = False) -> bool:
        """Back to the loaded preset's value (or the declared default)."""
        try:
            spec = self.registry.spec(param_id)
        except SandboxError as exc:
            return self._fail(exc)
        return self.set_param(param_id, spec.default if to_default else self.baseline(param_id))

    def toggle_lock(self, param_id: str) -> None:
        """A locked seed is left alone by reroll."""
        self.locked ^= {param_id}

    def is_locked(self, param_id: str) -> bool:
        return param_id in self.locked

    def reroll(self, param_id: str) -> bool:
        """A new random seed for `param_id`, unless it is locked."""
        return self._apply(f"reroll {param_id}", self._new_seeds([param_id]))

    def reroll_all(self) -> bool:
        """New random seeds for every unlocked seed parameter, as one undo step."""
        seeds = [spec.id for spec in self.registry if spec.is_seed]
        return self._apply("reroll all seeds", self._new_seeds(seeds))

    def _new_seeds(self, param_ids: Iterable[str]) -> dict[str, Value]:
        out: dict[str, Value] = {}
        for param_id in param_ids:
            spec = self.registry.specs.get(param_id)
            if spec is None or param_id in self.locked or not spec.is_seed:
                continue
            low = int(spec.min) if spec.min is not None else SEED_RANGE[0]
            high = int(spec.max) if spec.max is not None else SEED_RANGE[1]
            if high <= low:
                continue
            current = self.registry.get(param_id)
            seed = current
            while seed == current:
                seed = self.rng.randint(low, high)
            out[param_id] = seed
        return out

    # -- undo / redo -----------------------------------------------------------------------
    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def undo(self) -> bool:
        self.end_edit()
        self.commit_live()
        if not self._undo:
            return False
        step = self._undo.pop()
        files = [(c.path, c.after, c.before) for c in reversed(step.files)]
        if files and not self.events.restore(files, f"undo {step.label}"):
            return False  # a file changed since: the step is dropped, the notice says why
        self._restore([(pid, before) for pid, before, _ in reversed(step.changes)])
        self._redo.append(step)
        self.notice = f"undid {step.label}"
        return True

    def redo(self) -> bool:
        self.end_edit()
        self.commit_live()
        if not self._redo:
            return False
        step = self._redo.pop()
        files = [(c.path, c.before, c.after) for c in step.files]
        if files and not self.events.restore(files, f"redo {step.label}"):
            return False
        self._restore([(pid, after) for pid, _, after in step.changes])
        self._undo.append(step)
        self.notice = f"redid {step.label}"
        return True

    def push_files_step(self, label: str, files: list[FileChange]) -> None:
        """Record a timeline edit (scene file texts before and after) as one undo step."""
        self._push(Step(label, [], files))

    def _restore(self, values: list[tuple[str, Value]]) -> None:
        for param_id, value in values:
            if param_id in self.registry.specs:  # a shader edit may have removed it since
                try:
                    self.registry.set(param_id, value)
                except SandboxError:
                    self.registry.reset(param_id)  # its range changed since: best effort
        self._changed()

    def _push(self, step: Step) -> None:
        self._undo.append(step)
        del self._undo[:-HISTORY_LIMIT]
        self._redo.clear()

    def _apply(self, label: str, values: dict[str, Value]) -> bool:
        """Set several values as one undo step; False when none changed or one was invalid."""
        changes = []
        try:
            for param_id, value in values.items():
                before = self.registry.get(param_id)
                if self.registry.set(param_id, value):
                    changes.append((param_id, before, self.registry.get(param_id)))
        except SandboxError as exc:
            self._restore([(pid, before) for pid, before, _ in reversed(changes)])
            return self._fail(exc)
        if changes:
            self._push(Step(label, changes))
            self._changed()
        return bool(changes)

    # -- presets ---------------------------------------------------------------------------
    @property
    def preset_path(self) -> Path:
        return self.engine.preset_path

    def save(self) -> bool:
        """Ctrl+S: write the loaded preset (a clean save deletes the recovery file), and any
        scene edit whose write failed before."""
        preset = self.save_as(self.engine.preset_path)
        return self.events.save_all() and preset

    def save_as(self, path: Path) -> bool:
        old_recovery = self.recovery_path
        try:
            saved = self.engine.save_preset(Path(path))
        except (SandboxError, OSError) as exc:
            return self._fail(exc)
        for recovery in {old_recovery, self.recovery_path}:
            recovery.unlink(missing_ok=True)
        self._last_change = None
        self.recovery_offer = None
        self.notice = f"saved {self.engine.project.relative(saved)}"
        return True

    def load(self, path: Path) -> bool:
        """Load another preset; the change of values is one undo step."""
        path = Path(path)
        try:
            load_preset(path, self.registry)  # validate first: the engine would only log it
        except SandboxError as exc:
            return self._fail(exc)
        before = dict(self.registry.values)
        self.engine.load_preset(path)
        self._record_bulk(f"load {path.name}", before)
        self.recovery_offer = None
        self.notice = f"loaded {self.engine.project.relative(path)}"
        return True

    def revert(self) -> bool:
        """Every value back to the loaded preset, as one undo step."""
        self.end_edit()
        return self._apply("revert", {spec.id: self.baseline(spec.id) for spec in self.registry})

    def _record_bulk(self, label: str, before: dict[str, Value]) -> None:
        after = self.registry.values
        changes = [(i, before[i], after[i]) for i in after if i in before and before[i] != after[i]]
        if changes:
            self._push(Step(label, changes))
            self._changed()

    # -- recovery file ---------------------------------------------------------------------
    @property
    def recovery_path(self) -> Path:
        path = self.engine.preset_path
        return path.with_name(f"{path.stem}.recovery.toml")

    def check_recovery(self) -> Path | None:
        """On start: offer a recovery file newer than the preset it belongs to."""
        recovery, preset = self.recovery_path, self.engine.preset_path
        try:
            saved = recovery.stat().st_mtime
            newer = not preset.exists() or saved > preset.stat().st_mtime
        except OSError:
            newer = False  # no recovery file (or unreadable): nothing to offer
        self.recovery_offer = recovery if newer else None
        return self.recovery_offer

    def restore_recovery(self) -> bool:
        """ "Restore unsaved changes": apply the recovery file's values as one undo step."""
        offer, self.recovery_offer = self.recovery_offer, None
        if offer is None:
            return False
        try:
            recovered = load_preset(offer, self.registry)
        except SandboxError as exc:
            return self._fail(exc)
        ok = self._apply("restore unsaved changes", recovered.values)
        self.notice = "restored unsaved changes" if ok else self.notice
        return ok

    def discard_recovery(self) -> None:
        """ "Discard": forget the recovery file."""
        if self.recovery_offer is not None:
            self.recovery_offer.unlink(missing_ok=True)
        self.recovery_offer = None

    def tick(self) -> None:
        """Once a frame: write the recovery file ~1 s after the last change."""
        if self._last_change is not None and self.now() - self._last_change >= RECOVERY_DEBOUNCE_S:
            self.flush_recovery()

    def flush_recovery(self) -> None:
        """Write unsaved changes to the recovery file now (or remove it when there are none).

        An offered recovery file is left alone until it is restored or discarded.
        """
        self._last_change = None
        if not self.events.editing:
            try:
                for path in self.events.rescue_unsaved():
                    where = self.engine.project.relative(path)
                    self.notice = f"unsaved scene edits kept in {where}"
            except OSError as exc:
                self.notice = f"cannot keep unsaved scene edits: {exc}"
        if self.recovery_offer is not None:
            return
        try:
            if self.dirty:
                values = preset_values(self.registry.values, self.engine.preset.unknown)
                write_atomic(self.recovery_path, preset_text(values))
            else:
                self.recovery_path.unlink(missing_ok=True)
        except OSError as exc:
            self.notice = f"cannot write recovery file: {exc}"

    def _changed(self) -> None:
        self._last_change = self.now()

    # -- other commands --------------------------------------------------------------------
    def files_changed(self, paths: set[Path]) -> list[str]:
        """Files the watcher reported: the timeline editor first (a scene file changed under
        unsaved edits is a conflict), then the engine reloads what reads them."""
        self.events.disk_changed(paths)
        mappings = self.engine.project.midi_mappings
        if mappings in paths or mappings.resolve() in paths:
            self.midi.load()  # a bad file keeps the last good mappings, its notice says where
        reloaded = self.engine.files_changed(paths)
        self.sync_duration()
        return reloaded

    def reload(self) -> None:
        """F5: rebuild everything from disk."""
        self.engine.reload_everything()
        self.midi.load()
        self.sync_duration()
        self.notice = "reloaded every file"

    def toggle_panel(self) -> None:
        self.panel_visible = not self.panel_visible

    def request_quit(self) -> None:
        self.quit_requested = True

    def request_screenshot(self) -> Path:
        """F12: the window saves the next frame to the returned path."""
        self._shots += 1
        stamp = time.strftime("%Y%m%d-%H%M%S")
        name = f"shot-{stamp}-{self._shots:03d}-t{self.clock.time:07.3f}.png"
        self._screenshot = self.engine.project.root / "screenshots" / name
        return self._screenshot

    def take_screenshot_request(self) -> Path | None:
        """For the window: the pending screenshot path, once."""
        path, self._screenshot = self._screenshot, None
        return path

    # -- free camera -----------------------------------------------------------------------
    def orbit(self, dx_pixels: float, dy_pixels: float) -> None:
        """Mouse drag on the picture: orbit, taking over from the scripted camera first."""
        if self._take_over():
            self.camera.orbit(dx_pixels, dy_pixels)

    def zoom(self, steps: float) -> None:
        if self._take_over():
            self.camera.zoom(steps)

    def scripted_camera(self) -> None:
        """C: back to the scripted camera (the script was never changed)."""
        self.camera.active = False

    def camera_override(self) -> CameraState | None:
        """The camera to draw with, or None for the scripted one."""
        return self.camera.state() if self.camera.active else None

    def _take_over(self) -> bool:
        if not self.camera.active:
            world = self.engine.world(self.clock.time)
            if world is None:
                return False
            self.camera.take_over(world.camera)
        return True

    # -- keys ------------------------------------------------------------------------------
    def handle_key(self, key: str, shift: bool = False, ctrl: bool = False) -> bool:
        """A shortcut by key name (the table is live/shortcuts.py); returns whether it was one."""
        shortcut = shortcuts.find(key, ctrl)
        if shortcut is None:
            return False
        shortcut.action(self, shift)
        return True

    def _fail(self, exc: SandboxError | OSError) -> bool:
        self.notice = str(exc)
        return False


def install_recovery_hooks(workbench: Workbench) -> None:
    """Write unsaved changes on normal exit (atexit), SIGTERM and an uncaught exception."""
    atexit.register(workbench.flush_recovery)
    if threading.current_thread() is threading.main_thread():
        # The default SIGTERM action skips atexit; exiting through SystemExit runs it.
        signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    previous = sys.excepthook

    def hook(kind: type[BaseException], value: BaseException, tb: TracebackType | None) -> None:
        with contextlib.suppress(Exception):  # the crash report below matters more
            workbench.flush_recovery()
        previous(kind, value, tb)

    sys.excepthook = hook
