"""The timeline editor's ImGui side: event bars on lanes under the scrub bar, the Event panel
and the conflict question.

Lanes: one per target (camera, sun, music first), events that overlap on screen stacked; a bar
spans its event (an instant event is a diamond), coloured by the channel its action drives.
Drag a bar to move it, drag one of its ends to change its length; times snap to the beats of
the music (bars where beats are too close; Shift held: free); a click selects. The Event panel
edits the selected event's target, action, options, times, easing and numbers. What any of it
does is in `sandbox.live.timeline_editor`; this module only draws and forwards the mouse.
"""

from __future__ import annotations

from imgui_bundle import imgui

from sandbox.files.scene_edit import EventRow, parse_time
from sandbox.live.key_editor import curve_samples
from sandbox.live.timeline_editor import (
    Bar,
    EventKey,
    TimelineEditor,
    actions_for,
    targets_for,
)
from sandbox.live.workbench import Workbench
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.easing import EASINGS
from sandbox.timeline.keys import INTERPOLATIONS, KEY_ACTION, param_of

EVENT_WINDOW = "Event"
CONFLICT_POPUP = "Scene file changed on disk"
LANE_HEIGHT = 14.0  # sizes at 96 dpi
MIN_LANES_SHOWN = 3
EDGE_PX = 5.0  # the grip at each end of a bar that resizes instead of moving
MIN_BAR_PX = 9.0  # an instant event's diamond, and the narrowest bar
MAX_GUTTER_PX = 80.0  # longer target names are cut

_WARNING = imgui.ImVec4(1.0, 0.45, 0.4, 1.0)
_LANE_A, _LANE_B = 0xFF262626, 0xFF2E2E2E
_LANE_TEXT = 0xFFB0B0B0
_BAR_TEXT = 0xFF101010
_SELECTED = 0xFFFFFFFF
_PLAYHEAD = 0xFF3030FF
_CURVES = (0xFF60D0FF, 0xFF60FF90, 0xFFFF9060, 0xFFD0D0D0)  # a key lane's components, x y z w
CURVE_STEP_PX = 3.0  # a key lane's curve: one point every few pixels
# By the channel an action drives (ABGR); other channels get a colour from their name.
CHANNEL_COLOURS = {
    "position": 0xFFE0A050,
    "target": 0xFFC0C040,
    "up": 0xFFA0A040,
    "fov": 0xFFE0E070,
    "rotation": 0xFF50A0E0,
    "scale": 0xFF80C0F0,
    "opacity": 0xFFB0B0B0,
    "formation": 0xFFE070C0,
    "lift": 0xFF60C060,
    "launch": 0xFF5050E0,
    "explosion": 0xFF3080F0,
    "start": 0xFF40E0F0,
}


def channel_colour(channel: str) -> int:
    """A bar's colour: the table's, or a stable one derived from the channel's name."""
    if channel in CHANNEL_COLOURS:
        return CHANNEL_COLOURS[channel]
    h = sum(ord(c) * 31**i for i, c in enumerate(channel)) & 0xFFFFFF
    return 0xFF000000 | (h | 0x606060)


class TimelineLanes:
    """The bars under the scrub bar, drawn at the scrub bar's scale."""

    _grab_y: float | None = None  # where a Ctrl+drag of a key's value began (window points)

    def gutter(self, wb: Workbench) -> float:
        """Width left of time 0 for the lanes' names (the scrub bar starts after it too)."""
        scale = imgui.get_style().font_scale_dpi
        names = {row.target for row in wb.events.rows()}
        widest = max((imgui.calc_text_size(n).x for n in names), default=0.0)
        return min(widest, MAX_GUTTER_PX * scale) + 6 * scale

    def draw(self, wb: Workbench, x0: float, width: float, duration: float) -> None:
        """Lanes in a child region below the cursor, mapped like the scrub bar: x0 is time 0,
        x0 + width the end of the intro."""
        editor = wb.events
        editor.drawn = {}
        if duration <= 0:
            return
        scale = imgui.get_style().font_scale_dpi
        lane_h = LANE_HEIGHT * scale
        px_per_s = width / duration
        layout = editor.layout(px_per_s, MIN_BAR_PX * scale)
        rows = sum(layout.levels)
        problems = [s for s in editor.scenes() if s.problems]
        for scene in problems:
            imgui.text_colored(_WARNING, f"{scene.path.name}: problems (see the console)")
            imgui.set_item_tooltip("its events show again once the file is fixed")
        session = editor.session
        unsaved = [p.name for p in session.unsaved() if not editor.editing]
        if unsaved:
            imgui.text_colored(_WARNING, f"not saved: {', '.join(unsaved)} (Ctrl+S retries)")
            errors = [
                *session.write_errors.values(),
                *(f"{p.name}: conflict" for p in session.conflicts),
            ]
            imgui.set_item_tooltip("\n".join(errors) or "not written yet")
        avail = imgui.get_content_region_avail().y
        height = max(min(rows * lane_h, avail), MIN_LANES_SHOWN * lane_h)
        flags = imgui.WindowFlags_.no_scrollbar  # the wheel scrolls; no bar over the intro's end
        if imgui.begin_child("lanes", imgui.ImVec2(0, height), 0, flags):
            self._lanes(editor, layout, x0, width, duration, px_per_s, lane_h, wb.clock.time)
        imgui.end_child()

    def _lanes(
        self,
        editor: TimelineEditor,
        layout,
        x0: float,
        width: float,
        duration: float,
        px_per_s: float,
        lane_h: float,
        playhead: float,
    ) -> None:
        draw = imgui.get_window_draw_list()
        top = imgui.get_cursor_screen_pos().y
        left_edge = imgui.get_cursor_screen_pos().x
        clip_min = imgui.get_window_pos()  # the child region: bars outside it are scrolled away
        clip_bottom = clip_min.y + imgui.get_window_height()
        lane_top = []
        y = top
        for i, (target, levels) in enumerate(zip(layout.targets, layout.levels, strict=True)):
            lane_top.append(y)
            colour = _LANE_A if i % 2 == 0 else _LANE_B
            bottom = y + levels * lane_h
            draw.add_rect_filled(imgui.ImVec2(x0, y), imgui.ImVec2(x0 + width, bottom), colour)
            self._curve(editor, target, x0, y, width, bottom - y, px_per_s)
            name_at = imgui.ImVec2(left_edge, y)
            draw.push_clip_rect(name_at, imgui.ImVec2(x0 - 2, bottom), True)
            draw.add_text(name_at, _LANE_TEXT, target)
            draw.pop_clip_rect()
            y = bottom
        mouse = imgui.get_mouse_pos()
        mouse_t = min(max((mouse.x - x0) / px_per_s, 0.0), duration)
        for bar in layout.bars:
            left, right = _bar_span(bar.row, x0, px_per_s)
            y0 = lane_top[bar.lane] + bar.level * lane_h + 1
            self._bar(editor, bar, left, right, y0, lane_h - 2, mouse.x, mouse_t, px_per_s)
            if y0 >= clip_min.y and y0 + lane_h <= clip_bottom:  # on screen: tests may grab it
                editor.drawn[bar.row.ref] = (left, y0, right - left, lane_h - 2)
        # The empty parts of the lanes: a click there clears the selection.
        imgui.set_cursor_screen_pos(imgui.ImVec2(x0, top))
        imgui.invisible_button("##lanes", imgui.ImVec2(width, max(y - top, 1.0)))
        if imgui.is_item_clicked():
            editor.select(None)
        head = x0 + playhead * px_per_s
        draw.add_line(imgui.ImVec2(head, top), imgui.ImVec2(head, y), _PLAYHEAD, 2.0)

    def _curve(
        self,
        editor: TimelineEditor,
        target: str,
        x0: float,
        y: float,
        width: float,
        height: float,
        px_per_s: float,
    ) -> None:
        """An animated parameter's lane: its value over time, each component a line scaled
        to the keys' range (the keys themselves are the lane's diamonds)."""
        param_id = param_of(target)
        timeline = editor.wb.engine.timeline
        track = timeline.keys.get(param_id) if param_id and timeline is not None else None
        if track is None:
            return
        count = max(int(width / CURVE_STEP_PX), 2)
        points = curve_samples(track, 0.0, width / px_per_s, count)
        draw = imgui.get_window_draw_list()
        for component in range(len(points[0][1])):
            line = [
                imgui.ImVec2(x0 + t * px_per_s, y + height - 2 - v[component] * (height - 4))
                for t, v in points
            ]
            draw.add_polyline(line, _CURVES[component], 1.5, 0)

    def _bar(
        self,
        editor: TimelineEditor,
        bar: Bar,
        left: float,
        right: float,
        y0: float,
        height: float,
        mouse_x: float,
        mouse_t: float,
        px_per_s: float,
    ) -> None:
        row = bar.row
        key = bar.key
        instant = row.end_text is None
        imgui.set_cursor_screen_pos(imgui.ImVec2(left, y0))
        imgui.invisible_button(f"##{row.path.name}:{row.index}", imgui.ImVec2(right - left, height))
        mode = _grip(row, left, right, mouse_x)
        if imgui.is_item_hovered() or imgui.is_item_active():
            imgui.set_mouse_cursor(
                imgui.MouseCursor_.resize_ew if mode != "move" else imgui.MouseCursor_.hand
            )
        if imgui.is_item_hovered() and not imgui.is_item_active():
            imgui.set_tooltip(_tooltip(row))
        keys = editor.wb.keys
        param = param_of(row.target) if row.action == KEY_ACTION else None
        spec = editor.wb.registry.specs.get(param) if param else None
        if imgui.is_item_activated():
            if spec is not None and imgui.get_io().key_ctrl:  # Ctrl: the key's value, not time
                self._grab_y = imgui.get_mouse_pos().y
                keys.begin_value_drag(spec, row.start)
            else:
                self._grab_y = None
                editor.begin_drag(key, mode, mouse_t)
        if imgui.is_item_active():
            if self._grab_y is not None and spec is not None:
                keys.value_drag_to(spec, (self._grab_y - imgui.get_mouse_pos().y) / height)
            else:
                editor.drag_to(mouse_t, px_per_s, free=imgui.get_io().key_shift)
        if imgui.is_item_deactivated():
            keys.end_drag()
            editor.end_drag()
        if row.action == KEY_ACTION and imgui.begin_popup_context_item("interpolation"):
            imgui.text_disabled(f"{param_of(row.target)} at {row.start:.2f} s, on to the next key")
            for name in INTERPOLATIONS:
                if imgui.menu_item(name, "", name == row.easing, True)[0]:
                    editor.set_fields(key, {"easing": name}, f"interpolation of {row.ref}")
            imgui.end_popup()
        spec = ACTIONS.get(row.action)
        colour = channel_colour(spec.channel if spec else row.action)
        draw = imgui.get_window_draw_list()
        selected = editor.selected == key
        if instant:
            mid, half = (left + right) / 2, height / 2
            points = [
                imgui.ImVec2(mid, y0),
                imgui.ImVec2(mid + half, y0 + half),
                imgui.ImVec2(mid, y0 + height),
                imgui.ImVec2(mid - half, y0 + half),
            ]
            draw.add_convex_poly_filled(points, colour)
            if selected:
                draw.add_polyline(points, _SELECTED, 2.0, imgui.ImDrawFlags_.closed)
            return
        p0, p1 = imgui.ImVec2(left, y0), imgui.ImVec2(right, y0 + height)
        draw.add_rect_filled(p0, p1, colour, 2.0)
        label = row.action
        if imgui.calc_text_size(label).x + 6 < right - left:
            draw.push_clip_rect(p0, p1, True)
            draw.add_text(imgui.ImVec2(left + 3, y0), _BAR_TEXT, label)
            draw.pop_clip_rect()
        if selected:
            draw.add_rect(p0, p1, _SELECTED, 2.0, 2.0)


def _bar_span(row: EventRow, x0: float, px_per_s: float) -> tuple[float, float]:
    scale = imgui.get_style().font_scale_dpi
    left, right = x0 + row.start * px_per_s, x0 + row.end * px_per_s
    if row.end_text is None or right - left < MIN_BAR_PX * scale:
        half = MIN_BAR_PX * scale / 2
        mid = left if row.end_text is None else (left + right) / 2
        return mid - half, mid + half
    return left, right


def _grip(row: EventRow, left: float, right: float, mouse_x: float) -> str:
    """Which part of a bar the mouse is on: an end ("start", "end") or the body ("move")."""
    if row.end_text is None or right - left < 3 * EDGE_PX:
        return "move"
    if mouse_x - left < EDGE_PX:
        return "start"
    if right - mouse_x < EDGE_PX:
        return "end"
    return "move"


def _tooltip(row: EventRow) -> str:
    end = "instant" if row.end_text is None else f"{row.end_text}"
    span = f"{row.start:.2f} s" if row.end_text is None else f"{row.start:.2f}-{row.end:.2f} s"
    numbers = ", ".join(f"{v:g}" for v in row.params)
    options = "".join(f"  {k} {v}" for k, v in row.options.items())
    return (
        f"{row.ref}: {row.target} {row.action}{options}\n"
        f"{row.start_text} -> {end}  ({span}), easing {row.easing}\n"
        f"params [{numbers}]\n{row.path.name}:{row.line}\n"
        "drag: move, drag an end: resize (Shift: no snapping); click: edit in Event"
        + ("; Ctrl+drag: its value; right-click: interpolation" if row.action == KEY_ACTION else "")
    )


class EventPanel:
    """The selected event's fields; commits go through the timeline editor."""

    def __init__(self) -> None:
        self._shown: EventKey | None = None
        self._typing: dict[str, str] = {}  # time fields being typed in, by field

    def draw(self, wb: Workbench) -> None:
        editor = wb.events
        # A new selection brings this panel forward once the mouse is released: focusing a
        # window ends the drag of an item in another one (ImGui clears its active item).
        if editor.selected != self._shown and not imgui.is_any_item_active():
            self._shown, self._typing = editor.selected, {}
            if editor.selected is not None:
                imgui.set_window_focus(EVENT_WINDOW)
        if imgui.begin(EVENT_WINDOW)[0]:
            self._body(wb, editor)
        imgui.end()
        draw_conflict_question(wb)

    def _body(self, wb: Workbench, editor: TimelineEditor) -> None:
        if imgui.button("Add at playhead (Ins)"):
            editor.add_at_playhead()
        imgui.set_item_tooltip("on the selected event's target (else the camera), one bar long")
        imgui.same_line()
        imgui.begin_disabled(not wb.camera.active)
        if imgui.button("Camera key (K)"):
            editor.camera_key()
        imgui.end_disabled()
        imgui.set_item_tooltip(
            "the free camera's place and aim as camera move_to/look_at ending at the playhead"
        )
        imgui.push_text_wrap_pos(0.0)
        imgui.text_disabled("Drags snap to beats (Shift: free); each finished edit is saved.")
        imgui.pop_text_wrap_pos()
        imgui.separator()
        row = editor.row(editor.selected)
        if row is None or editor.selected is None:
            imgui.text_wrapped(
                "Click an event's bar under the scrub bar to edit it here. Insert adds one at "
                "the playhead; with the free camera placed (drag on the picture), K keys the "
                "camera there."
            )
            return
        key = editor.selected
        scene = editor.scene_of(key.path)
        targets = scene.targets if scene else {}
        imgui.text(f"{row.ref}   {wb.engine.project.relative(row.path)}:{row.line}")
        choice = _combo("target", row.target, targets_for(row.action, targets))
        if choice is not None:
            editor.set_fields(key, {"target": choice}, f"target of {row.ref}")
        choice = _combo("action", row.action, actions_for(targets.get(row.target, "")))
        if choice is not None:
            editor.change_action(key, choice)
        spec = ACTIONS.get(row.action)
        for name, option in (spec.options if spec else {}).items():
            choice = _combo(name, row.options.get(name, option.default or ""), option.choices)
            if choice is not None:
                editor.set_fields(key, {name: choice}, f"{name} of {row.ref}")
        self._time_field(editor, key, row, "start", row.start_text, row.start)
        end_text = "" if row.end_text is None else row.end_text
        self._time_field(editor, key, row, "end", end_text, row.end)
        curves = INTERPOLATIONS if row.action == KEY_ACTION else EASINGS  # a key's: on to the next
        choice = _combo("easing", row.easing, list(curves))
        if choice is not None:
            editor.set_fields(key, {"easing": choice}, f"easing of {row.ref}")
        _params(editor, key, row)
        if imgui.button("Seek to start"):
            wb.seek(row.start)
        imgui.same_line()
        if imgui.button("Delete (Del)"):
            editor.delete_selected()

    def _time_field(
        self,
        editor: TimelineEditor,
        key: EventKey,
        row: EventRow,
        name: str,
        written: str,
        seconds: float,
    ) -> None:
        """A time as written ("10.0", "22:3"); typed values are committed on Enter or leaving."""
        imgui.set_next_item_width(120 * imgui.get_style().font_scale_dpi)
        _, text = imgui.input_text(name, self._typing.get(name, written))
        if imgui.is_item_active():
            self._typing[name] = text
        if imgui.is_item_deactivated_after_edit():
            self._typing.pop(name, None)
            editor.set_fields(key, {name: parse_time(text)}, f"{name} of {row.ref}")
        elif not imgui.is_item_active():
            self._typing.pop(name, None)
        imgui.set_item_tooltip(
            "seconds from the scene's start, or bar:beat (music time, e.g. 22:3)"
            + ("; empty: an instant event" if name == "end" else "")
        )
        imgui.same_line()
        imgui.text_disabled(f"= {seconds:.3f} s")


def _combo(label: str, current: str, choices: list[str] | tuple[str, ...]) -> str | None:
    """A combo box; the choice made this frame, if it differs from `current`."""
    picked = None
    imgui.set_next_item_width(160 * imgui.get_style().font_scale_dpi)
    if imgui.begin_combo(label, current):
        for choice in choices:
            if imgui.selectable(choice, choice == current)[0] and choice != current:
                picked = choice
        imgui.end_combo()
    return picked


def _params(editor: TimelineEditor, key: EventKey, row: EventRow) -> None:
    """The event's numbers: one field per named number, one per point (a group of numbers)
    for actions that take points; a drag on a field is one undo step."""
    spec = ACTIONS.get(row.action)
    if spec is None:
        return
    schema = spec.params
    values = list(schema.complete(tuple(row.params))) if not schema.repeat else list(row.params)
    size = schema.repeat or 1
    drags = {1: imgui.drag_float, 2: imgui.drag_float2, 3: imgui.drag_float3, 4: imgui.drag_float4}
    for first in range(0, len(values), size):
        group = values[first : first + size]
        if schema.repeat:
            label = f"point {first // size + 1}"
        else:
            label = schema.names[first] if first < len(schema.names) else f"#{first + 1}"
        low, high = schema.ranges.get(label, (0.0, 0.0))
        speed = max(max(abs(v) for v in group) * 0.005, 0.01)
        shown = group[0] if size == 1 else group
        changed, edited = drags.get(size, imgui.drag_float)(label, shown, speed, low, high, "%.4g")
        if imgui.is_item_activated():
            editor.begin_gesture(f"{label} of {row.ref}")
        if changed:
            numbers = [edited] if size == 1 else list(edited)
            new = list(values)
            # ImGui's floats are 32-bit: keep the digits they hold (0.65, not 0.6499...).
            new[first : first + size] = [float(f"{n:.7g}") for n in numbers]
            editor.set_fields(key, {"params": new})
        if imgui.is_item_deactivated():
            editor.end_gesture()
    if schema.repeat:
        if imgui.small_button("+ point"):
            editor.set_fields(key, {"params": values + values[-schema.repeat :]}, "add a point")
        imgui.same_line()
        enough = len(values) > schema.repeat * schema.min_groups
        imgui.begin_disabled(not enough)
        if imgui.small_button("- point"):
            editor.set_fields(key, {"params": values[: -schema.repeat]}, "remove a point")
        imgui.end_disabled()


def draw_conflict_question(wb: Workbench) -> None:
    """Ask what to do with a scene file that changed on disk under unsaved edits."""
    conflicts = wb.events.session.conflicts
    if not conflicts:
        return
    path = next(iter(conflicts))
    if not imgui.is_popup_open(CONFLICT_POPUP):
        imgui.open_popup(CONFLICT_POPUP)
    opened, _ = imgui.begin_popup_modal(CONFLICT_POPUP, None, imgui.WindowFlags_.always_auto_resize)
    if opened:
        name = wb.engine.project.relative(path)
        deleted = conflicts[path].theirs is None
        imgui.text(f"{name} was {'deleted' if deleted else 'changed'} on disk while the window")
        imgui.text("had edits of it that were not saved yet. Nothing is lost either way:")
        imgui.text("the version you do not pick is kept beside it as a .conflict.toml file.")
        if imgui.button("Keep mine"):
            wb.events.resolve(path, keep_mine=True)
            imgui.close_current_popup()
        imgui.same_line()
        if imgui.button("Take theirs"):
            wb.events.resolve(path, keep_mine=False)
            imgui.close_current_popup()
        imgui.end_popup()
