"""The window's shortcuts, in one table: what `--help` and the panel's Shortcuts tab print, which
keys the window listens to (and which of them `sandbox play` answers), and what each one does
to the workbench.

A key is named as moderngl-window names it, lower case (`space`, `left`, `f12`, `s`); the window
maps its key codes through `getattr(wnd.keys, name.upper())`. Actions call workbench methods by
name, so this module imports nothing of the workbench (it stays a leaf: the CLI reads it too).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

SEEK_STEP_S = 1.0
SEEK_BIG_STEP_S = 10.0

Action = Callable[[Any, bool], Any]  # (workbench, shift held) -> anything


@dataclass(frozen=True)
class Shortcut:
    """One key (with or without Ctrl), how the help names it, what it does."""

    key: str
    label: str
    does: str
    action: Action
    ctrl: bool = False
    in_play: bool = False  # `sandbox play` (the finished intro, no panel) answers to it too


def _seek(sign: int) -> Action:
    return lambda wb, shift: wb.seek_by(sign * (SEEK_BIG_STEP_S if shift else SEEK_STEP_S))


def _undo_or_redo(wb: Any, shift: bool) -> Any:
    return wb.redo() if shift else wb.undo()  # Ctrl+Shift+Z redoes, as in most editors


def _steps(sign: str) -> str:
    return f"seek {sign}{SEEK_STEP_S:g} s (shift: {sign}{SEEK_BIG_STEP_S:g} s)"


SHORTCUTS: tuple[Shortcut, ...] = (
    Shortcut("space", "space", "play / pause", lambda wb, _: wb.toggle_play(), in_play=True),
    Shortcut("left", "left", _steps("-"), _seek(-1), in_play=True),
    Shortcut("right", "right", _steps("+"), _seek(+1), in_play=True),
    Shortcut("home", "Home", "start", lambda wb, _: wb.seek_start(), in_play=True),
    Shortcut("end", "End", "end", lambda wb, _: wb.seek_end(), in_play=True),
    Shortcut("l", "L", "loop the current scene", lambda wb, _: wb.toggle_loop_current_scene()),
    Shortcut(
        "r",
        "R",
        "preview scale: all, 3/4, 1/2, 1/4 of the view (shift: back)",
        lambda wb, shift: wb.cycle_preview_scale(shift),
    ),
    Shortcut("f1", "F1", "hide / show the panel", lambda wb, _: wb.toggle_panel()),
    Shortcut("f5", "F5", "force reload of every file", lambda wb, _: wb.reload()),
    Shortcut("s", "Ctrl+S", "save preset", lambda wb, _: wb.save(), ctrl=True),
    Shortcut("z", "Ctrl+Z", "undo (shift: redo)", _undo_or_redo, ctrl=True),
    Shortcut("y", "Ctrl+Y", "redo", lambda wb, _: wb.redo(), ctrl=True),
    Shortcut("f12", "F12", "screenshot", lambda wb, _: wb.request_screenshot(), in_play=True),
    Shortcut("c", "C", "back to the scripted camera", lambda wb, _: wb.scripted_camera()),
    Shortcut("m", "M", "MIDI learn mode (click a slider)", lambda wb, _: wb.toggle_midi_learn()),
    Shortcut(
        "r",
        "Ctrl+R",
        "arm MIDI recording into keys",
        lambda wb, _: wb.toggle_recording(),
        ctrl=True,
    ),
    # The timeline editor's (sandbox/live/timeline_editor.py): the camera key, add and delete.
    Shortcut("k", "K", "camera key at the playhead", lambda wb, _: wb.camera_key()),
    Shortcut(
        "insert",
        "Insert",
        "add an event at the playhead",
        lambda wb, _: wb.add_event_at_playhead(),
    ),
    Shortcut(
        "delete", "Delete", "delete the selected event", lambda wb, _: wb.delete_selected_event()
    ),
    Shortcut("escape", "Esc", "quit", lambda wb, _: wb.request_quit(), in_play=True),
)
# The mouse, for the help only (the window's mouse handlers act on it).
MOUSE_HELP = (
    ("mouse drag", "orbit a free camera"),
    ("wheel", "zoom"),
    # The timeline's bars under the scrub bar (each finished edit is saved to its scene file).
    ("drag a bar", "move the event (Shift: no snapping)"),
    ("drag an end", "change its length"),
    ("click a bar", "select it, edit it in Event"),
)

_BY_KEY = {(s.key, s.ctrl): s for s in SHORTCUTS}


def find(key: str, ctrl: bool = False) -> Shortcut | None:
    """The shortcut for a key name with Ctrl held or not; None when that is no shortcut."""
    return _BY_KEY.get((key, ctrl))


def key_names() -> list[str]:
    """Every key name the window listens to, each once."""
    return list(dict.fromkeys(s.key for s in SHORTCUTS))


def _rows(play: bool) -> Iterator[tuple[str, str]]:
    for shortcut in SHORTCUTS:
        if shortcut.in_play or not play:
            yield shortcut.label, shortcut.does
    if not play:
        yield from MOUSE_HELP


def help_text(play: bool = False) -> str:
    """The shortcuts as two columns of `key  what it does`, under a heading; `play`: only the
    keys `sandbox play` answers to."""
    cells = [f"{label:<12} {does}" for label, does in _rows(play)]
    width = max(len(cell) for cell in cells) + 3
    lines = [
        "".join(cell.ljust(width) for cell in cells[i : i + 2]).rstrip()
        for i in range(0, len(cells), 2)
    ]
    heading = "window shortcuts (play):" if play else "window shortcuts (live):"
    return "\n".join([heading, *("  " + line for line in lines)]) + "\n"
