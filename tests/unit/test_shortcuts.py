"""One key table (sandbox.live.shortcuts) feeds the help, the window's key map and the workbench."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from sandbox.live import shortcuts


class Recorder:
    """A workbench stand-in that records which of its methods a shortcut called."""

    def __init__(self) -> None:
        self.calls: list[tuple] = []

    def __getattr__(self, name: str):
        return lambda *args: self.calls.append((name, *args))


@pytest.mark.parametrize("shortcut", shortcuts.SHORTCUTS, ids=lambda s: s.label)
def test_each_shortcut_is_in_the_help_and_acts(shortcut):
    assert f"{shortcut.label:<12} {shortcut.does}" in shortcuts.help_text()
    in_play_help = f"{shortcut.label:<12} {shortcut.does}" in shortcuts.help_text(play=True)
    assert in_play_help == shortcut.in_play
    wb = Recorder()
    shortcut.action(wb, False)
    assert len(wb.calls) == 1
    assert shortcuts.find(shortcut.key, shortcut.ctrl) is shortcut


def test_shift_changes_the_seek_step_and_turns_undo_into_redo():
    wb = Recorder()
    shortcuts.find("left").action(wb, True)
    shortcuts.find("right").action(wb, False)
    shortcuts.find("z", ctrl=True).action(wb, True)
    shortcuts.find("z", ctrl=True).action(wb, False)
    assert wb.calls == [
        ("seek_by", -shortcuts.SEEK_BIG_STEP_S),
        ("seek_by", shortcuts.SEEK_STEP_S),
        ("redo",),
        ("undo",),
    ]
    assert shortcuts.find("s") is None  # save needs Ctrl


def test_the_window_listens_to_every_key_of_the_table():
    pytest.importorskip("moderngl_window")
    from sandbox.live.app import IntroWindow

    pressed = []
    keys = SimpleNamespace(ACTION_PRESS="press", **{n.upper(): n for n in shortcuts.key_names()})
    fake = SimpleNamespace(
        panel=False,
        keys={n: n for n in shortcuts.key_names()},
        wnd=SimpleNamespace(keys=keys),
        wb=SimpleNamespace(handle_key=lambda name, shift, ctrl: pressed.append((name, ctrl))),
        _panel_shown=lambda: False,
        _waiting=None,
    )
    for shortcut in shortcuts.SHORTCUTS:
        mods = SimpleNamespace(ctrl=shortcut.ctrl, shift=False)
        IntroWindow.on_key_event(fake, shortcut.key, "press", mods)
    assert pressed == [(s.key, s.ctrl) for s in shortcuts.SHORTCUTS if s.in_play]
    fake.panel = True
    pressed.clear()
    for shortcut in shortcuts.SHORTCUTS:
        mods = SimpleNamespace(ctrl=shortcut.ctrl, shift=False)
        IntroWindow.on_key_event(fake, shortcut.key, "press", mods)
    assert pressed == [(s.key, s.ctrl) for s in shortcuts.SHORTCUTS]
