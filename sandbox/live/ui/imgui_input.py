"""moderngl-window's input events fed to Dear ImGui through its queued input API, and ImGui's
mouse cursor shown on pyglet's window (the resize arrows tell where a dock splitter is).

Queued events (not polled state, as moderngl-window's own mixin does) keep a click shorter
than a frame: slow frames on llvmpipe would otherwise lose it.
"""

from __future__ import annotations

from typing import Any

from imgui_bundle import imgui

# moderngl-window key names -> ImGui keys (the keys text fields and navigation use).
_NAMED_KEYS = {
    "TAB": imgui.Key.tab,
    "LEFT": imgui.Key.left_arrow,
    "RIGHT": imgui.Key.right_arrow,
    "UP": imgui.Key.up_arrow,
    "DOWN": imgui.Key.down_arrow,
    "PAGE_UP": imgui.Key.page_up,
    "PAGE_DOWN": imgui.Key.page_down,
    "HOME": imgui.Key.home,
    "END": imgui.Key.end,
    "INSERT": imgui.Key.insert,
    "DELETE": imgui.Key.delete,
    "BACKSPACE": imgui.Key.backspace,
    "SPACE": imgui.Key.space,
    "ENTER": imgui.Key.enter,
    "ESCAPE": imgui.Key.escape,
    "MINUS": imgui.Key.minus,
    "PERIOD": imgui.Key.period,
    "COMMA": imgui.Key.comma,
    "SLASH": imgui.Key.slash,
    "SEMICOLON": imgui.Key.semicolon,
    "EQUAL": imgui.Key.equal,
    "LEFT_BRACKET": imgui.Key.left_bracket,
    "RIGHT_BRACKET": imgui.Key.right_bracket,
    "BACKSLASH": imgui.Key.backslash,
    **{f"F{n}": getattr(imgui.Key, f"f{n}") for n in range(1, 13)},
    **{f"NUMBER_{n}": getattr(imgui.Key, f"_{n}") for n in range(10)},
    **{f"NUMPAD_{n}": getattr(imgui.Key, f"keypad{n}") for n in range(10)},
    **{chr(c): getattr(imgui.Key, chr(c).lower()) for c in range(ord("A"), ord("Z") + 1)},
}


# ImGui's cursors -> pyglet's names (None: pyglet's default arrow).
_CURSORS = {
    imgui.MouseCursor_.arrow: None,
    imgui.MouseCursor_.text_input: "text",
    imgui.MouseCursor_.resize_all: "size",
    imgui.MouseCursor_.resize_ns: "size_up_down",
    imgui.MouseCursor_.resize_ew: "size_left_right",
    imgui.MouseCursor_.resize_nesw: "size_up_right",
    imgui.MouseCursor_.resize_nwse: "size_up_left",
    imgui.MouseCursor_.hand: "hand",
    imgui.MouseCursor_.wait: "wait",
    imgui.MouseCursor_.progress: "wait_arrow",
    imgui.MouseCursor_.not_allowed: "no",
}


def key_map(keys: Any) -> dict[Any, imgui.Key]:
    """The window's key codes (`wnd.keys`) that ImGui knows, mapped to ImGui keys."""
    return {getattr(keys, name): key for name, key in _NAMED_KEYS.items() if hasattr(keys, name)}


# moderngl-window key names of the modifier keys (pyglet's has no RIGHT_CTRL name).
_MODIFIER_NAMES = {
    "LEFT_CTRL": "ctrl",
    "RIGHT_CTRL": "ctrl",
    "LEFT_SHIFT": "shift",
    "RIGHT_SHIFT": "shift",
    "LEFT_ALT": "alt",
    "RIGHT_ALT": "alt",
}


def modifier_keys(keys: Any) -> dict[Any, str]:
    """The window's key codes of Ctrl, Shift and Alt -> "ctrl", "shift", "alt"."""
    found = {}
    for name, modifier in _MODIFIER_NAMES.items():
        code = getattr(keys, name, "undefined")
        if code != "undefined":
            found[code] = modifier
    return found


class ImGuiInput:
    """Forwards one window's events to ImGui's IO."""

    def __init__(self, window: Any):
        self.io = imgui.get_io()
        self._keys = key_map(window.keys)
        self._modifier_keys = modifier_keys(window.keys)
        self._press = window.keys.ACTION_PRESS
        mouse = window.mouse
        self._buttons = {mouse.left: 0, mouse.right: 1, mouse.middle: 2}
        # pyglet's own window, where there is one (not in the headless window).
        self._native = getattr(window, "_window", None)
        self._cursor: int | None = None
        if hasattr(self._native, "set_mouse_cursor"):
            self.io.backend_flags |= imgui.BackendFlags_.has_mouse_cursors

    def update_cursor(self) -> None:
        """Show the cursor ImGui asks for this frame (after the panels were built)."""
        cursor = imgui.get_mouse_cursor()
        if cursor == self._cursor or not hasattr(self._native, "set_mouse_cursor"):
            return
        self._cursor = cursor
        name = _CURSORS.get(cursor)
        native = self._native
        native.set_mouse_cursor(None if name is None else native.get_system_mouse_cursor(name))

    def key(self, key: Any, action: Any, modifiers: Any) -> None:
        """A key event. The modifiers it carries are those held before it (X11 reports the
        state before the event), so pressing Ctrl alone says "Ctrl up": a modifier key's own
        press or release sets that modifier instead, and ImGui sees Ctrl held for the click
        that follows (Ctrl+click on a slider types a value)."""
        io = self.io
        held = {"ctrl": modifiers.ctrl, "shift": modifiers.shift, "alt": modifiers.alt}
        own = self._modifier_keys.get(key)
        if own is not None:
            held[own] = action == self._press
        self._set_modifiers(**held)
        mapped = self._keys.get(key)
        if mapped is not None:
            io.add_key_event(mapped, action == self._press)

    def _set_modifiers(self, ctrl: Any, shift: Any, alt: Any) -> None:
        io = self.io
        io.add_key_event(imgui.Key.mod_ctrl, bool(ctrl))
        io.add_key_event(imgui.Key.mod_shift, bool(shift))
        io.add_key_event(imgui.Key.mod_alt, bool(alt))

    def mouse_position(self, x: float, y: float) -> None:
        self.io.add_mouse_pos_event(x, y)

    def modifiers(self, modifiers: Any) -> None:
        """The modifiers a mouse event says are held (pyglet reports them with each press and
        drag): ImGui sees Ctrl for Ctrl+click on a slider, Shift during a drag."""
        self._set_modifiers(modifiers.ctrl, modifiers.shift, modifiers.alt)

    def mouse_button(self, button: int, down: bool, modifiers: Any = None) -> None:
        """A button event; `modifiers` (held at the click) reach ImGui first."""
        if modifiers is not None:
            self.modifiers(modifiers)
        index = self._buttons.get(button)
        if index is not None:
            self.io.add_mouse_button_event(index, down)

    def scroll(self, x_offset: float, y_offset: float) -> None:
        self.io.add_mouse_wheel_event(x_offset, y_offset)

    def char(self, char: str) -> None:
        self.io.add_input_character(ord(char))
