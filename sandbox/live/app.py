"""The window: a moderngl-window WindowConfig that wires the pieces and owns the frame loop.

`sandbox live` (panel=True) and `sandbox play` (panel=False: the finished intro, no panel, exits
at the end) share it. The music is synthesised in the background, block by block
from the playhead, and plays as it comes (`sandbox.audio.loader`): `play` starts at once and shows
a progress bar (and a line on the terminal) only where the music due next is not there yet,
holding its clock; `live` starts at once and says when all the music is ready.
Each frame: file changes → engine, recovery tick, clock → audio; in `play`
the intro renders into the window; in `live` the docked panels leave a free area, the intro
renders into a target of that area's size (`sandbox.live.ui.view`) drawn there, the panels around it
(`sandbox.live.ui.panel_ui`). What any click or key does is in `sandbox.live.workbench`.

Environment variables (for tests, benchmarks and scripted runs):
- `SANDBOX_STATUS_FILE=PATH`: every ~0.25 s write a small JSON there atomically: time (and the
  `monotonic` time it was read at), playing, fps, frames drawn, the current problems as
  `path:line: message` strings, reloads, the program slots a save left to rebuild (`building`),
  dirty, preset, where the view is in the window (`view`: x, y, width, height in pixels),
  `free_camera`, the sound output (`audio`: its name or null),
  the timeline editor's event bars on screen (`event_bars`: "scene:n" -> x, y, width, height),
  the parameters panel's key buttons, sliders and group headers (`key_widgets`: "key:ID", "ID",
  "group:NAME" -> x, y, width, height), the animated parameters (`animated`),
  `selected_event`, the scene files with unsaved edits or a conflict, and the music (`music`:
  off, none, synthesising, ready or failed; `waiting_for_music`: `play` before its clock starts).
- `SANDBOX_TIME=SECONDS`: start at that time, paused in `live` (a deterministic first picture).
- `SANDBOX_AUDIO=0`: skip synthesising and playing the music.
- `SANDBOX_TEST_STALL=AT:SECONDS`: once the clock passes AT, hold the GIL for SECONDS in the frame
  loop, as moderngl does through a slow shader compile (the sound tests check it plays on).
- `MIDO_BACKEND=mido.backends.rtmidi/UNIX_JACK` (for one): the MIDI system
  (`sandbox.live.midi.ports`); the status file's `midi` says which ports are open, the
  mappings, learning, the mapped values and where each control is.
- `SANDBOX_WINDOW=NAME`: moderngl-window's window class (default `pyglet`; `headless` uses EGL).
- `SANDBOX_UI_SCALE=1.5`: the panels' scale, where the screen's own content scale is wrong.
- `XDG_CONFIG_HOME`: the panel layout is kept in `$XDG_CONFIG_HOME/intro-sandbox/imgui.ini`.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import moderngl
import moderngl_window as mglw
from PIL import Image

from sandbox.audio.loader import FAILED, MusicLoader
from sandbox.audio.playback import AudioPlayer
from sandbox.core.atomic import write_atomic
from sandbox.core.errors import SandboxError
from sandbox.core.progress import Progress
from sandbox.core.project import Project
from sandbox.engine.engine import Engine
from sandbox.files.watch import ChangeWatcher
from sandbox.live.clock import Clock
from sandbox.live.midi.ports import MidiInput, open_input
from sandbox.live.shortcuts import find as find_shortcut
from sandbox.live.shortcuts import key_names
from sandbox.live.ui.layout import layout_file
from sandbox.live.ui.panel_ui import PanelUI
from sandbox.live.ui.view import ViewTarget
from sandbox.live.workbench import Workbench, install_recovery_hooks, preview_size

TITLE = "Intro sandbox"
STATUS_PERIOD_S = 0.25
LETTERBOX_COLOUR = (0.05, 0.05, 0.05)  # around the view, where its aspect leaves bars
# `play` holds its clock this long before music not synthesised yet: the sound output's start and
# the first frames after the wait (slow on a busy machine) fit in it, so it is heard in step.
MUSIC_LEAD_S = 2.0
SYNTHESISING_NOTICE = "synthesising the music: it plays as it comes"
WAITING_TRACK, WAITING_BAR = (0.2, 0.2, 0.2), (0.85, 0.45, 0.2)  # `play` before its music


INSTALLED_COPY_WARNING = (
    "this is the bundled intro inside the installed package: a reinstall replaces it and "
    "what is saved here; run `sandbox new DIR` and open DIR to keep your work"
)


class IntroWindow(mglw.WindowConfig):
    """The live workbench (with `panel`) or the player; configured by `run_window`."""

    title = TITLE
    gl_version = (3, 3)
    aspect_ratio = None  # any window shape: the engine renders at the window's size
    resizable = True
    vsync = True
    log_level = 30  # warnings only: moderngl-window's INFO lines are noise in a terminal
    # Set on a subclass by `configure` before the window opens.
    project: Project
    options: argparse.Namespace
    panel = True

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.wnd.exit_key = None  # Esc goes through the workbench (and not while typing)
        self.wnd.title = f"{TITLE} — {self.project.root.name}{'' if self.panel else ' (play)'}"
        # The music first: it synthesises in a child process while the engine loads, from
        # where the intro starts.
        start = os.environ.get("SANDBOX_TIME")
        self.music = MusicLoader(
            self.project.music_file,
            self.project.cache / "audio",
            enabled=os.environ.get("SANDBOX_AUDIO", "1") != "0",
        )
        self.music.start(float(start) if start is not None else 0.0)
        # `play` starts its clock at once and holds it (a progress bar) only where the music
        # due next is not synthesised yet (a clock running ahead of it would skip music);
        # `live` never holds it.
        self._waiting: Progress | None = None
        preset = getattr(self.options, "preset", None)
        # The live window watches the project; its scene session tells the watcher of each
        # save it makes, so that our own writes are not taken for outside changes.
        self.watcher: ChangeWatcher | None = None
        if self.panel:
            folders = self.project.watched_folders()  # midi/ too, once it is made
            self.watcher = ChangeWatcher([*folders, *{self.project.midi} - set(folders)])
        self.engine = Engine(
            self.ctx,
            self.project,
            Path(preset) if preset else None,
            getattr(self.options, "set", []),
            expect_write=self.watcher.expect if self.watcher else None,
        )
        self.engine.load()
        self.engine.prewarm()
        self.clock = Clock(self.engine.duration)
        self.wb = Workbench(self.engine, self.clock)
        self.keys = {getattr(self.wnd.keys, n.upper()): n for n in key_names()}
        self._status_path = os.environ.get("SANDBOX_STATUS_FILE")
        self._status_due = 0.0
        self._frames = 0
        self._last_frame = time.perf_counter()
        self._frame_seconds = 0.0
        self.ui: PanelUI | None = None
        self.view: ViewTarget | None = None
        self._orbiting = False  # a left drag that began on the view
        self._direct = False  # the intro drew straight into the window this frame
        self._render_size = (0, 0)  # what the intro rendered at last frame
        self._drawn_at = float("inf")  # the clock time of the last frame drawn (none yet)
        self._mouse = (0.0, 0.0)
        if self.panel:
            self.ui = PanelUI(self.wnd, layout_file())
            self.view = ViewTarget(self.ctx)
            self.ui.budget.request(self.engine)
            if self.watcher is not None:
                self.watcher.start()
            self.wb.check_recovery()
            if self.project.is_installed_copy:
                self.wb.notice = INSTALLED_COPY_WARNING
                print(f"warning: {INSTALLED_COPY_WARNING}", file=sys.stderr)
            install_recovery_hooks(self.wb)
        self.midi: MidiInput | None = None
        if self.panel:
            self._start_midi()
        self.audio: AudioPlayer | None = None
        stall = os.environ.get("SANDBOX_TEST_STALL")
        self._stall = tuple(float(v) for v in stall.split(":")) if stall else None
        if start is not None:
            self.wb.seek(float(start))
        self._hold_for_music()
        if self._waiting is None and (start is None or not self.panel):
            self.clock.play()
        if self.panel and self.music.pending and not self.wb.notice:
            self.wb.notice = SYNTHESISING_NOTICE

    # -- the frame loop --------------------------------------------------------------------
    def on_render(self, time_s: float, frame_time: float) -> None:
        now = time.perf_counter()
        self._frame_seconds, self._last_frame = now - self._last_frame, now
        if self.watcher is not None:
            changed = self.watcher.poll()
            if changed:
                self.wb.files_changed(changed)
                if any(p.suffix == ".mid" for p in changed):
                    self._close_audio()  # before its file goes
                    self.music.start(self.clock.time)
                    if self.music.pending:
                        self.wb.notice = SYNTHESISING_NOTICE
                if self.ui is not None:
                    self.ui.budget.request(self.engine)
        if self.midi is not None:
            self.wb.midi_frame(self.wb.midi.decode_frame(self.midi.drain()))
            self.engine.held = self.wb.recording.held
        self.wb.tick()
        self._follow_audio(self.clock.time)
        self._hold_for_music()
        if self._waiting is not None:  # play, its music due but not ready: a bar, the clock held
            self._draw_waiting()
            self._frames += 1
            self._write_status(now)
            return
        t = self._drawn_at = self.clock.time
        self._stall_for_test(t)
        self.ctx.enable_only(moderngl.NOTHING)
        if self.ui is None or self.view is None:  # play: the intro fills the window
            self.wnd.use()
            self._render_size = tuple(self.wnd.buffer_size)
            stats = self.engine.render(t, self.wnd.buffer_size, self.wb.camera_override())
        else:  # live: the panels say where the view goes; the intro renders at that size
            rect = self.ui.begin(self.wb, self.engine, max(frame_time, 1e-4), self._panel_shown())
            shown = (int(rect.width), int(rect.height))
            size = preview_size(shown, self.wb.preview_scale)
            # The view is the whole window at full scale (F1, a window of the intro's shape):
            # draw straight in.
            whole = (rect.x, rect.y) == (0, 0) and shown == tuple(self.wnd.buffer_size)
            self._direct = whole and size == shown
            if not self._direct:
                self.view.resize(size, stretched=size != shown)
            (self.wnd if self._direct else self.view).use()
            self._render_size = size
            stats = self.engine.render(t, size, self.wb.camera_override())
        shot = self.wb.take_screenshot_request()
        if shot is not None:
            self._save_screenshot(shot)
        if self.ui is not None and self.view is not None:
            self.ui.stats.record(self._frame_seconds, stats.draw_calls, len(stats.bakes), now)
            self.wnd.use()
            if not self._direct:
                self.ctx.clear(*LETTERBOX_COLOUR)
            self.ui.finish(None if self._direct else self.view.texture)
        self._frames += 1
        self._write_status(now)
        if self.wb.quit_requested or (not self.panel and self.clock.at_end):
            self.wnd.close()

    def on_close(self) -> None:
        if self.watcher is not None:
            self.watcher.stop()
        if self.midi is not None:
            self.midi.close()
        self._close_audio()
        self.music.close()
        if self.panel:
            self.wb.flush_recovery()
        if self.ui is not None and self.view is not None:
            self.view.release()
            self.ui.release()
        self._write_status(float("inf"))

    # -- events ----------------------------------------------------------------------------
    def on_key_event(self, key: Any, action: Any, modifiers: Any) -> None:
        typing = False
        if self._panel_shown():
            self.ui.input.key(key, action, modifiers)
            typing = self.ui.io.want_text_input
        name = self.keys.get(key)
        if action != self.wnd.keys.ACTION_PRESS or name is None or typing:
            return
        ctrl = bool(modifiers.ctrl)
        shortcut = find_shortcut(name, ctrl)
        if shortcut is None or not (self.panel or shortcut.in_play):
            return
        if self._waiting is not None and name != "escape":  # no clock to steer before the music
            return
        self.wb.handle_key(name, shift=bool(modifiers.shift), ctrl=ctrl)

    # Orbit and zoom act on the view only: a drag that began on a panel never turns the camera.
    def on_mouse_position_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._mouse = (x, y)
        if self._panel_shown():
            self.ui.input.mouse_position(x, y)

    def on_mouse_drag_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self._mouse = (x, y)
        if self._panel_shown():
            self.ui.input.modifiers(self.wnd.modifiers)  # Shift pressed mid-drag: free time
            self.ui.input.mouse_position(x, y)
        if self._orbiting:
            self.wb.orbit(dx, dy)

    def on_mouse_scroll_event(self, x_offset: float, y_offset: float) -> None:
        if self._panel_shown():
            self.ui.input.scroll(x_offset, y_offset)
        if self.ui is not None and self.ui.over_view(*self._mouse):
            self.wb.zoom(y_offset)

    def on_mouse_press_event(self, x: int, y: int, button: int) -> None:
        self._mouse = (x, y)
        if self._panel_shown():
            self.ui.input.mouse_position(x, y)
            self.ui.input.mouse_button(button, True, self.wnd.modifiers)  # Ctrl+click
        left = button == self.wnd.mouse.left
        self._orbiting = left and self.ui is not None and self.ui.over_view(x, y)

    def on_mouse_release_event(self, x: int, y: int, button: int) -> None:
        if button == self.wnd.mouse.left:
            self._orbiting = False
        if self.ui is not None:  # also when hidden: no button may stay down in ImGui
            self.ui.input.mouse_position(x, y)
            self.ui.input.mouse_button(button, False)

    def on_unicode_char_entered(self, char: str) -> None:
        if self._panel_shown():
            self.ui.input.char(char)

    def _panel_shown(self) -> bool:
        return self.ui is not None and self.wb.panel_visible

    # -- helpers ---------------------------------------------------------------------------
    def _start_midi(self) -> None:
        """The controllers: every input port and the virtual one, or one line saying there is
        no MIDI system (and everything else works on)."""
        if self.watcher is not None:
            self.wb.midi.expect_write = self.watcher.expect
        self.wb.midi.load()
        self.midi, line = open_input()
        print(line, file=sys.stderr)
        for error in self.midi.errors if self.midi else []:
            print(error, file=sys.stderr)

    def _midi_status(self) -> dict[str, Any]:
        controls = self.wb.midi
        mapped = [m.param for m in controls.mappings if m.param in self.engine.registry.specs]
        return {
            "ports": self.midi.port_names() if self.midi else None,
            "opened": dict(self.midi.opened) if self.midi else {},  # monotonic times
            "mappings": [
                {"target": m.target, "control": m.describe(), "mode": m.mode}
                for m in controls.mappings
            ],
            "learning": controls.learning,
            "learn_mode": controls.learn_mode,
            "recording": self.wb.recording.armed,
            "problem": str(controls.problem) if controls.problem else None,
            "values": {p: self.engine.registry.get(p) for p in mapped},
            "positions": {p: controls.position(p) for p in mapped},
            "engaged": {p: controls.engaged(p) for p in mapped},
        }

    def _follow_audio(self, t: float) -> None:
        pcm = self.music.take()
        if pcm is not None:  # a new synthesis (at start, or the .mid was saved): its file plays
            self._close_audio()  # as it fills
            self.audio = AudioPlayer(pcm, self.music.settings.rate)
            if self.audio.silent:  # no output process maps it (and then removes its name)
                self.music.forget_name()
        if self.music.take_finished() and self.panel:
            self.wb.notice = f"music ready (synthesised in {self.music.seconds:.1f} s)"
        elif self.music.state == FAILED and self.music.message:
            self._close_audio()
            self.wb.notice = f"music: {self.music.message}"
            print(f"warning: music: {self.music.message}; playing without it", file=sys.stderr)
            self.music.message = ""
        self.music.want(t)  # a seek: the music under the playhead first
        ahead = self.music.ready_until(t) - t
        if self._waiting is not None and ahead >= 2 * MUSIC_LEAD_S:
            self._waiting.close()
            self._waiting = None
            self.clock.play()  # the first frame after the wait is the first sample heard
        if self.audio is not None:
            loop = self.clock.loop
            region = None if loop is None else (loop.start, loop.end)
            message = self.audio.update(t, self.clock.playing, self.clock.speed, region)
            if message:
                self.wb.notice = message

    def _close_audio(self) -> None:
        if self.audio is not None:
            self.audio.close()
            self.audio = None

    def _hold_for_music(self) -> None:
        """`play`: stop the clock MUSIC_LEAD_S before music that is not synthesised yet (the
        silence before the first note always is), so that the sound output has what is due
        when the clock gets there; it goes on once 2 MUSIC_LEAD_S are ready ahead of it."""
        if self.panel or self._waiting is not None or not self.music.pending:
            return
        hold = max(0.0, self.music.ready_until(self.clock.time) - MUSIC_LEAD_S)
        if self.clock.time < hold:
            return
        self.clock.pause()
        if self._drawn_at < hold < self.clock.time:  # a long frame (a busy machine) ran past it
            self.clock.seek(hold)
        self._waiting = Progress(100, "synthesising the music", "%")

    def _draw_waiting(self) -> None:
        """The music's progress as a bar across the window (and a line on the terminal)."""
        fraction = self.music.progress
        self._waiting.advance(round(100 * fraction) - self._waiting.done)
        width, height = self.wnd.buffer_size
        bar_width, bar_height = width * 3 // 5, max(4, height // 60)
        x, y = (width - bar_width) // 2, (height - bar_height) // 2
        fbo = self.wnd.fbo
        fbo.use()
        fbo.clear(*LETTERBOX_COLOUR)
        fbo.clear(*WAITING_TRACK, viewport=(x, y, bar_width, bar_height))
        done = round(bar_width * fraction)
        if done > 0:
            fbo.clear(*WAITING_BAR, viewport=(x, y, done, bar_height))

    def _stall_for_test(self, t: float) -> None:
        """SANDBOX_TEST_STALL: no other thread of this process runs while the loop spins."""
        if self._stall is None or t < self._stall[0]:
            return
        seconds, self._stall = self._stall[1], None
        interval = sys.getswitchinterval()
        sys.setswitchinterval(seconds + 1.0)  # a waiting thread may take the GIL only after this
        end = time.perf_counter() + seconds
        while time.perf_counter() < end:
            pass
        sys.setswitchinterval(interval)

    def _save_screenshot(self, path: Path) -> None:
        """The intro as rendered (the view's size in the live window, less at a preview scale
        below 1), without the panels."""
        if self.view is not None and not self._direct:
            image = self.view.image()
        else:
            width, height = self.wnd.buffer_size
            data = self.wnd.fbo.read(viewport=(0, 0, width, height), components=3)
            image = Image.frombytes("RGB", (width, height), data).transpose(Image.FLIP_TOP_BOTTOM)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            image.save(path)
            self.wb.notice = f"screenshot {self.project.relative(path)}"
        except OSError as exc:
            self.wb.notice = f"screenshot failed: {exc}"

    def _view_pixels(self) -> list[int] | None:
        """Where the intro is in the window: x, y (from the top left), width, height."""
        if self.ui is None:
            return None
        rect, scale = self.ui.view, self.wnd.pixel_ratio
        return [round(v * scale) for v in (rect.x, rect.y, rect.width, rect.height)]

    def _selected_event(self) -> str | None:
        row = self.wb.events.row(self.wb.events.selected)
        return row.ref if row else None

    def _write_status(self, now: float) -> None:
        if not self._status_path or now < self._status_due:
            return
        self._status_due = now + STATUS_PERIOD_S
        seconds = self._frame_seconds
        status = {
            "time": self.clock.time,
            "monotonic": time.monotonic(),  # when `time` was read: the same clock in every process
            "playing": self.clock.playing,
            "fps": 1.0 / seconds if seconds > 0 else 0.0,
            "frames": self._frames,
            "problems": [str(p) for p in [*self.engine.problems(), *self.engine.warnings()]],
            "reloads": list(self.engine.stats.reloads),
            # Program slots a save made stale, not swapped yet (built in the background).
            "building": self.engine.renderer.programs.queued,
            "params": sorted(self.engine.registry.specs),
            "dirty": self.wb.dirty,
            "preset": str(self.engine.preset_path),
            "panel": self._panel_shown(),
            "view": self._view_pixels(),
            # The live view's render size (the view's, or less at a preview scale below 1).
            "render_size": list(self._render_size),
            "preview_scale": self.wb.preview_scale,
            "free_camera": self.wb.camera.active,
            "notice": self.wb.notice,
            # The event bars drawn (window pixels) and the scene files not saved yet.
            "event_bars": {
                ref: [round(v * self.wnd.pixel_ratio) for v in rect]
                for ref, rect in self.wb.events.drawn.items()
            },
            "key_widgets": {
                name: [round(v * self.wnd.pixel_ratio) for v in rect]
                for name, rect in self.wb.keys.drawn.items()
            },
            "animated": list(self.engine.animated),
            "selected_event": self._selected_event(),
            "scenes_unsaved": sorted(p.name for p in self.wb.events.session.unsaved()),
            "scene_conflicts": sorted(p.name for p in self.wb.events.session.conflicts),
            "audio": None if self.audio is None else self.audio.backend.name,
            "music": self.music.state,
            "waiting_for_music": self._waiting is not None,
            "midi": self._midi_status(),
            "closing": now == float("inf"),
        }
        write_atomic(Path(self._status_path), json.dumps(status, indent=1))


def configure(project: Project, options: argparse.Namespace, panel: bool) -> type[IntroWindow]:
    """A WindowConfig subclass bound to this project and these command-line options."""
    size = tuple(getattr(options, "size", None) or (1280, 720))
    return type(
        "LiveWindow" if panel else "PlayWindow",
        (IntroWindow,),
        {
            "project": project,
            "options": options,
            "panel": panel,
            "window_size": size,
            "fullscreen": bool(getattr(options, "fullscreen", False)),
        },
    )


def window_arguments(window: str | None = None) -> list[str]:
    """moderngl-window's own command line: which window class (and EGL when headless)."""
    name = window or os.environ.get("SANDBOX_WINDOW", "pyglet")
    return ["--window", name, *(["--backend", "egl"] if name == "headless" else [])]


def create_window(
    project: Project, options: argparse.Namespace, panel: bool, window: str | None = None
) -> IntroWindow:
    """Open the window and load the project into it (the benchmarks drive frames themselves)."""
    config = mglw.create_window_config_instance(
        configure(project, options, panel), args=window_arguments(window)
    )
    assert isinstance(config, IntroWindow)
    return config


def run_window(project: Project, args: argparse.Namespace, panel: bool) -> int:
    """`sandbox live` (panel) or `sandbox play`: run until the window closes; exit status."""
    window = os.environ.get("SANDBOX_WINDOW", "pyglet")
    on_x11 = sys.platform.startswith("linux") and window != "headless"
    if on_x11 and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise SandboxError(
            "no display to open a window on (DISPLAY is not set). On a machine without a "
            "screen: `xvfb-run -a sandbox play` plays the intro on a virtual screen, "
            "`sandbox still --time 30` renders a frame, `sandbox render` makes the video"
        )
    try:
        mglw.run_window_config_instance(create_window(project, args, panel))
    except Exception as exc:
        if type(exc).__name__ != "NoSuchDisplayException":  # pyglet's, not importable early
            raise
        raise SandboxError(f"cannot open a window: {exc}") from None
    return 0
