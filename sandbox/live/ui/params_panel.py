"""Parameters panel: widgets generated from the registry, grouped by texture and object.

No widget is written for a particular parameter: the type and range of each `ParamSpec` pick
it — checkbox for bool, colour picker for color, drags for vectors and thresholds (names like
`fraction`, `transition`), sliders for other ranged numbers, a seed field with reroll and lock
for seeds. A `*` and a reset button show where a value differs from the loaded preset. Preset
commands (save, save as, load, revert, undo, redo) and the recovery offer live here too.
"""

from __future__ import annotations

from pathlib import Path

from imgui_bundle import imgui

from sandbox.core.params import ParamSpec, Value
from sandbox.files.midi_map import DEFAULT_SMOOTHING_S, MODES_OF, Mapping
from sandbox.live.key_editor import KeyState, animatable
from sandbox.live.ui.textures_panel import elided_text
from sandbox.live.workbench import Workbench

MIDI_TYPES = ("float", "int", "bool")  # what a controller can drive
CONTROL_MARK = imgui.ImVec4(1.0, 0.55, 0.1, 1.0)
THRESHOLD_WORDS = ("fraction", "transition", "threshold", "edge", "sharpness", "softness")
MODIFIED = imgui.ImVec4(1.0, 0.75, 0.2, 1.0)
KEY_HERE = imgui.ImVec4(0.95, 0.6, 0.1, 1.0)  # the key button: a key at the playhead
KEYED = imgui.ImVec4(0.25, 0.45, 0.8, 1.0)  # animated, no key here
KEY_MENU = "key menu"
RECOVERY_POPUP = "Unsaved changes found"


class ParamsPanel:
    """Draws every parameter; keeps only ImGui-side state (the save-as name, the filter)."""

    def __init__(self) -> None:
        self.save_as_name = ""
        self.filter = ""

    def draw(self, wb: Workbench) -> None:
        if imgui.begin("Parameters")[0]:
            self._body(wb)
        imgui.end()
        draw_recovery_offer(wb)

    def _body(self, wb: Workbench) -> None:
        modified = set(wb.modified_ids())  # once a frame: the comparisons add up over 100+ ids
        self._preset_bar(wb, bool(modified))
        imgui.separator()
        wb.keys.drawn.clear()
        _, self.filter = imgui.input_text("filter", self.filter)
        wb.keys.drawn["filter"] = _item_rect()
        for group, specs in wb.registry.groups().items():
            shown = [s for s in specs if self.filter.lower() in s.id]
            if not shown:
                continue
            changed = sum(s.id in modified for s in shown)
            header = f"{group}  ({changed} changed)###{group}" if changed else f"{group}###{group}"
            if self.filter:  # what a filter finds is shown, not folded away
                imgui.set_next_item_open(True)
            opened = imgui.collapsing_header(header)
            wb.keys.drawn[f"group:{group}"] = _item_rect()
            if opened:
                for spec in shown:
                    imgui.push_id(spec.id)
                    _param_row(wb, spec, spec.id in modified)
                    imgui.pop_id()

    def _preset_bar(self, wb: Workbench, dirty: bool) -> None:
        name = wb.engine.project.relative(wb.preset_path)
        imgui.text(f"preset: {name}{'  (unsaved changes)' if dirty else ''}")
        if imgui.button("Save"):
            wb.save()
        imgui.same_line()
        if imgui.button("Revert"):
            wb.revert()
        imgui.same_line()
        imgui.begin_disabled(not wb.can_undo)
        if imgui.button("Undo"):
            wb.undo()
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(not wb.can_redo)
        if imgui.button("Redo"):
            wb.redo()
        imgui.end_disabled()
        imgui.same_line()
        if imgui.button("Reroll seeds"):
            wb.reroll_all()
        imgui.set_item_tooltip("new random values for every unlocked seed")
        imgui.same_line()
        if imgui.checkbox("Record MIDI", wb.recording.armed)[0]:
            wb.toggle_recording()
        imgui.set_item_tooltip(
            "Ctrl+R: while playing, a mapped control's moves become its parameter's keys"
        )
        imgui.set_next_item_width(160 * imgui.get_style().font_scale_dpi)
        _, self.save_as_name = imgui.input_text("##saveas", self.save_as_name)
        imgui.same_line()
        if imgui.button("Save as") and self.save_as_name.strip():
            wb.save_as(_preset_file(wb, self.save_as_name.strip()))
        presets = sorted(
            p
            for p in wb.engine.project.presets.glob("*.toml")
            if not p.name.endswith(".recovery.toml")
        )
        imgui.set_next_item_width(160 * imgui.get_style().font_scale_dpi)
        if imgui.begin_combo("load", wb.preset_path.name):
            for path in presets:
                if imgui.selectable(path.name, path == wb.preset_path)[0]:
                    wb.load(path)
            imgui.end_combo()
        if imgui.begin_popup_context_item("preset-midi"):  # a pad that recalls a preset
            for path in presets:
                target = f"preset:{path.name}"
                if imgui.menu_item(f"Learn MIDI: a pad recalls {path.name}", "", False)[0]:
                    wb.midi.arm(target)
                forget = f"Forget {path.name}'s pad"
                if wb.midi.mapping_for(target) and imgui.menu_item(forget, "", False)[0]:
                    wb.midi.forget(target)
            imgui.end_popup()
        notice_line(wb.notice)


def notice_line(notice: str) -> None:
    """The last notice on one line that is always there (empty or not, short or long: cut to
    the panel's width, whole in the tooltip and the console), so a notice never moves the
    widgets below it between a person's aim and their click."""
    line = " ".join(notice.split()) or " "
    elided_text(line, max(imgui.get_content_region_avail().x, 1.0))


def _preset_file(wb: Workbench, name: str) -> Path:
    """A bare name goes to the project's presets folder, with .toml added."""
    path = Path(name)
    if not path.suffix:
        path = path.with_suffix(".toml")
    return path if path.is_absolute() else wb.engine.project.presets / path


def _param_row(wb: Workbench, spec: ParamSpec, modified: bool) -> None:
    value = wb.registry.get(spec.id)
    keyable = animatable(spec)
    state = wb.keys.state(spec.id) if keyable else KeyState()
    if keyable:
        _key_button(wb, spec, state, value)
        imgui.same_line()
    if state.animated:
        _animated_widget(wb, spec)
    elif spec.is_seed:
        _seed_widgets(wb, spec, value)
    else:
        alt = keyable and imgui.get_io().key_alt
        frame = imgui.calc_item_width()  # the slider's own width, without its label
        changed, new = _widget(spec, value)
        if keyable:
            wb.keys.drawn[spec.id] = _item_rect()
        if alt and imgui.is_item_activated():  # Alt+click: animate, a key at the playhead
            wb.keys.key_here(spec, value)
        elif not alt:
            # Begin before the first change, commit on release: a drag is one undo step.
            if imgui.is_item_activated():
                wb.begin_edit(spec.id)
                if wb.midi.learn_mode and spec.type in MIDI_TYPES:
                    wb.midi.arm(spec.id)
            if changed:
                wb.set_param(spec.id, new)
            if imgui.is_item_deactivated():
                wb.end_edit()
        if spec.type in MIDI_TYPES:
            draw_midi(wb, spec, frame)
    imgui.set_item_tooltip(_tooltip(wb, spec))
    if modified:
        imgui.same_line()
        imgui.text_colored(MODIFIED, "*")
        imgui.same_line()
        if imgui.small_button("reset"):
            wb.reset_param(spec.id)
        imgui.set_item_tooltip(f"back to the preset's {_show(wb.baseline(spec.id))}")


def _item_rect() -> tuple[float, float, float, float]:
    """The last item's rect, or an empty one when the window's scrolling hides part of it."""
    low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    top, height = imgui.get_window_pos().y, imgui.get_window_size().y
    if low.y < top or high.y > top + height:
        return (0.0, 0.0, 0.0, 0.0)
    return (low.x, low.y, high.x - low.x, high.y - low.y)


def _key_button(wb: Workbench, spec: ParamSpec, state: KeyState, value: Value) -> None:
    """The key button: `+` animates (a key at the playhead); once animated `<#>` shows keys
    before (<), here (#, else o) and after (>) the playhead; right-click for the menu."""
    if state.animated:
        label = f"{'<' if state.before else ' '}{'#' if state.here else 'o'}"
        label += ">" if state.after else " "
        colour = KEY_HERE if state.here else KEYED
        imgui.push_style_color(imgui.Col_.button, colour)
    else:
        label = " + "
    if imgui.small_button(f"{label}##key"):
        shown = wb.keys.value(spec) if state.animated else value
        wb.keys.key_here(spec, shown if shown is not None else value)
    if state.animated:
        imgui.pop_style_color()
    wb.keys.drawn[f"key:{spec.id}"] = _item_rect()
    imgui.set_item_tooltip(
        "a key at the playhead (right-click: previous/next key, remove animation)"
        if state.animated
        else "animate: a key at the playhead (or Alt+click the slider)"
    )
    if imgui.begin_popup_context_item(KEY_MENU):
        if imgui.menu_item("Previous key", "", False, state.before)[0]:
            wb.keys.jump(spec.id, -1)
        if imgui.menu_item("Next key", "", False, state.after)[0]:
            wb.keys.jump(spec.id, +1)
        if imgui.menu_item("Remove animation", "", False, True)[0]:
            wb.keys.remove_animation(spec.id)
        imgui.end_popup()


def _animated_widget(wb: Workbench, spec: ParamSpec) -> None:
    """The slider of an animated parameter: it shows the value at the playhead, and a drag
    writes (or moves in value) the key at the playhead, one undo step on release."""
    shown = wb.keys.value(spec)
    changed, new = _widget(spec, shown if shown is not None else wb.registry.get(spec.id))
    wb.keys.drawn[spec.id] = _item_rect()
    if imgui.is_item_activated():
        wb.keys.begin_drag(spec)
    if changed:
        wb.keys.drag_to(spec, new)
    if imgui.is_item_deactivated():
        wb.keys.end_drag()


def draw_midi(wb: Workbench, spec: ParamSpec, frame_width: float) -> None:
    """What a slider shows of its controller: where an untaken control is (a mark on the
    slider), Learn armed, and its right-click menu (Learn MIDI, the mapping's mode, Forget)."""
    low = imgui.get_item_rect_min()
    height = imgui.get_item_rect_size().y
    position = wb.midi.position(spec.id)
    if position is not None:  # soft takeover: the control is here, the value elsewhere
        x = low.x + max(0.0, min(1.0, position)) * frame_width
        colour = imgui.get_color_u32(CONTROL_MARK)
        imgui.get_window_draw_list().add_line((x, low.y), (x, low.y + height), colour, 2.0)
    mapping = wb.midi.mapping_for(spec.id)
    if imgui.begin_popup_context_item(f"midi-{spec.id}"):
        if imgui.menu_item("Learn MIDI", "", wb.midi.learning == spec.id)[0]:
            wb.midi.arm(spec.id)
        wb.keys.drawn["menu:learn"] = _item_rect()  # for the tests, beside the sliders
        if mapping is not None:
            _mapping_menu(wb, mapping)
        imgui.end_popup()
    if wb.midi.learning == spec.id:
        imgui.same_line()
        imgui.text_colored(MODIFIED, "move a control...")
    elif mapping is not None:
        imgui.same_line()
        imgui.text_disabled("MIDI")
        imgui.set_item_tooltip(f"{mapping.describe()} ({mapping.mode}); right-click to change")


def _mapping_menu(wb: Workbench, mapping: Mapping) -> None:
    imgui.separator()
    imgui.text_disabled(mapping.describe())
    for mode in MODES_OF[mapping.control]:
        if mode != "preset" and imgui.menu_item(mode, "", mapping.mode == mode)[0]:
            wb.midi.set_mode(mapping.target, mode=mode)
    if imgui.menu_item("soft takeover", "", mapping.takeover)[0]:
        wb.midi.set_mode(mapping.target, takeover=not mapping.takeover)
    smooth = mapping.smoothing > 0.0
    if imgui.menu_item("smoothing", "", smooth)[0]:
        wb.midi.set_mode(mapping.target, smoothing=0.0 if smooth else DEFAULT_SMOOTHING_S)
    if imgui.menu_item("Forget MIDI", "", False)[0]:
        wb.midi.forget(mapping.target)


def _widget(spec: ParamSpec, value: Value) -> tuple[bool, Value]:
    """The ImGui widget for a parameter's type and range; returns (changed, new value)."""
    label = spec.display_label
    low, high = spec.min, spec.max
    ranged = low is not None and high is not None
    if spec.type == "bool":
        return imgui.checkbox(label, bool(value))
    if spec.type == "color":
        changed, colour = imgui.color_edit3(label, list(value))  # type: ignore[arg-type]
        return changed, tuple(_tidy(c) for c in colour)
    if spec.type in ("vec2", "vec3", "vec4"):
        drag = {"vec2": imgui.drag_float2, "vec3": imgui.drag_float3, "vec4": imgui.drag_float4}
        speed = spec.step or _speed(spec)
        changed, items = drag[spec.type](label, list(value), speed, low or 0.0, high or 0.0)
        return changed, tuple(_tidy(v) for v in items)
    if spec.type == "int":
        if ranged and high - low <= 4096:  # type: ignore[operator]
            return imgui.slider_int(label, int(value), int(low), int(high))  # type: ignore[arg-type]
        return imgui.drag_int(label, int(value), spec.step or 1.0, int(low or 0), int(high or 0))
    if ranged and not any(word in spec.name for word in THRESHOLD_WORDS):
        changed, number = imgui.slider_float(label, float(value), low, high, "%.4g")  # type: ignore[arg-type]
        return changed, _tidy(number)
    speed = spec.step or _speed(spec)
    changed, number = imgui.drag_float(label, float(value), speed, low or 0.0, high or 0.0, "%.4f")
    return changed, _tidy(number)


def _tidy(number: float) -> float:
    """ImGui edits 32-bit floats: keep the digits they hold, so presets read 0.65, not 0.6499…"""
    return float(f"{number:.7g}")


def _speed(spec: ParamSpec) -> float:
    """Drag speed: a few hundred pixels across the range, or 0.01 for an open range."""
    if spec.min is not None and spec.max is not None and spec.max > spec.min:
        return (spec.max - spec.min) / 400.0
    return 0.01


def _seed_widgets(wb: Workbench, spec: ParamSpec, value: Value) -> None:
    locked = wb.is_locked(spec.id)
    imgui.set_next_item_width(120 * imgui.get_style().font_scale_dpi)
    imgui.begin_disabled(locked)
    changed, new = imgui.input_int(spec.display_label, int(value))
    if changed:
        wb.set_param(spec.id, new)
    imgui.same_line()
    if imgui.small_button("reroll"):
        wb.reroll(spec.id)
    imgui.end_disabled()
    imgui.same_line()
    if imgui.checkbox("lock", locked)[0]:
        wb.toggle_lock(spec.id)


def _tooltip(wb: Workbench, spec: ParamSpec) -> str:
    where = f"\n{spec.origin}" if spec.origin else ""
    span = f"  {spec.min}..{spec.max}" if spec.min is not None or spec.max is not None else ""
    return (
        f"{spec.id} ({spec.type}, {spec.kind}){span}\npreset: {_show(wb.baseline(spec.id))}{where}"
    )


def _show(value: Value) -> str:
    if isinstance(value, tuple):
        return "(" + ", ".join(f"{v:.3g}" for v in value) + ")"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def draw_recovery_offer(wb: Workbench) -> None:
    """The start-up question about a recovery file: restore the unsaved changes or discard."""
    if wb.recovery_offer is None:
        return
    if not imgui.is_popup_open(RECOVERY_POPUP):
        imgui.open_popup(RECOVERY_POPUP)
    opened, _ = imgui.begin_popup_modal(RECOVERY_POPUP, None, imgui.WindowFlags_.always_auto_resize)
    if opened:
        imgui.text(f"{wb.engine.project.relative(wb.recovery_offer)} holds changes that were")
        imgui.text(f"never saved to {wb.preset_path.name} (the app quit or crashed).")
        if imgui.button("Restore unsaved changes"):
            wb.restore_recovery()
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Discard"):
            wb.discard_recovery()
            imgui.close_current_popup()
        imgui.end_popup()
