"""Transport panel: play/pause, time in seconds and frames, speed, loop, scenes, scrub bar, and
under it the events on lanes (`sandbox.live.ui.timeline_panel`), at the scrub bar's scale.

The scrub bar covers the whole intro: scene markers with names, bar/beat ticks from the music's
tempo map, the loop region and the playhead. Left-drag scrubs (each position is drawn at once);
right-drag sets the loop region. Every action goes through the workbench.
"""

from __future__ import annotations

from imgui_bundle import imgui

from sandbox.live.clock import SPEED_RANGE
from sandbox.live.ui.timeline_panel import TimelineLanes
from sandbox.live.workbench import PREVIEW_SCALES, Workbench, preview_label

FRAME_RATE = 60  # the frame numbering of `sandbox render`'s default
BAR_HEIGHT = 46.0
MIN_BEAT_SPACING_PX = 5.0  # beats closer than this are left out; bars stay

_BACKGROUND = 0xFF2A2A2A
_SCENE_A, _SCENE_B = 0xFF3A3A44, 0xFF443A3A
_SCENE_LINE = 0xFFB0B0B0
_BAR_TICK, _BEAT_TICK = 0xFFA0A0A0, 0xFF606060
_LOOP = 0x5533CC33
_PLAYHEAD = 0xFF3030FF
_TEXT = 0xFFE0E0E0


class TransportPanel:
    """Draws the transport; keeps only what ImGui needs between frames (the drag anchors)."""

    def __init__(self) -> None:
        self._loop_anchor: float | None = None
        self._grid_key: tuple[object, float] | None = None
        self._grid: list[tuple[float, bool]] = []
        self.lanes = TimelineLanes()

    def draw(self, wb: Workbench, song: object | None) -> None:
        """One frame of the panel; `song` is `engine.song` (None without music)."""
        if imgui.begin("Transport")[0]:
            self._body(wb, song)
        imgui.end()

    def _body(self, wb: Workbench, song: object | None) -> None:
        clock = wb.clock
        if imgui.button("Pause" if clock.playing else "Play"):
            wb.toggle_play()
        imgui.same_line()
        t = clock.time
        imgui.text(f"{t:7.2f} / {clock.duration:.2f} s  frame {round(t * FRAME_RATE)}")
        imgui.set_item_tooltip(f"of {round(clock.duration * FRAME_RATE)} frames at {FRAME_RATE}/s")
        imgui.same_line()  # one row for the transport: the lanes below need the height
        imgui.set_next_item_width(140 * imgui.get_style().font_scale_dpi)
        changed, speed = imgui.slider_float(
            "speed", clock.speed, *SPEED_RANGE, "%.2fx", imgui.SliderFlags_.logarithmic
        )
        if changed:
            wb.set_speed(speed)
        imgui.same_line()
        if imgui.button("1x"):
            wb.set_speed(1.0)
        imgui.same_line()
        self._preview_scale(wb)
        imgui.same_line()
        if clock.loop is not None:
            imgui.text(f"loop {clock.loop.start:.2f}-{clock.loop.end:.2f} s")
            imgui.same_line()
            if imgui.button("clear loop"):
                wb.clear_loop()
        else:
            imgui.text_disabled("no loop")
            imgui.set_item_tooltip("right-drag on the bar, or L: loop the scene")
        x0, width = self._scrub_bar(wb, song, self.lanes.gutter(wb))
        for scene in wb.scenes():
            imgui.push_id(scene.index)
            if imgui.button(scene.name):
                wb.jump_to_scene(scene.index)
            imgui.set_item_tooltip(f"jump to {scene.start:.2f} s")
            imgui.same_line()
            if imgui.small_button("loop"):
                wb.loop_scene(scene.index)
            imgui.pop_id()
            imgui.same_line()
        imgui.new_line()
        self.lanes.draw(wb, x0, width, clock.duration)

    @staticmethod
    def _preview_scale(wb: Workbench) -> None:
        """The view's render scale: all, 3/4, 1/2 or 1/4 of its size (R cycles it)."""
        imgui.set_next_item_width(64 * imgui.get_style().font_scale_dpi)
        if imgui.begin_combo("view", preview_label(wb.preview_scale)):
            for scale in PREVIEW_SCALES:
                if imgui.selectable(preview_label(scale), scale == wb.preview_scale)[0]:
                    wb.set_preview_scale(scale)
            imgui.end_combo()
        imgui.set_item_tooltip("render the view at this share of its size, shown stretched (R)")

    def _scrub_bar(self, wb: Workbench, song: object | None, gutter: float) -> tuple[float, float]:
        """The bar, right of a `gutter` (where the lanes below have their names); returns its
        left edge and width (the lanes share its scale)."""
        duration = wb.clock.duration
        imgui.set_cursor_screen_pos(imgui.get_cursor_screen_pos() + imgui.ImVec2(gutter, 0))
        origin = imgui.get_cursor_screen_pos()
        width = max(imgui.get_content_region_avail().x, 50.0)
        flags = imgui.ButtonFlags_.mouse_button_left | imgui.ButtonFlags_.mouse_button_right
        height = BAR_HEIGHT * imgui.get_style().font_scale_dpi
        imgui.invisible_button("scrub", imgui.ImVec2(width, height), flags)
        mouse_t = (imgui.get_mouse_pos().x - origin.x) / width * duration if duration else 0.0
        mouse_t = min(max(mouse_t, 0.0), duration)
        if imgui.is_item_activated():
            if imgui.is_mouse_down(imgui.MouseButton_.right):
                self._loop_anchor = mouse_t
            else:
                wb.begin_scrub()
        if imgui.is_item_active():
            if self._loop_anchor is not None:
                wb.set_loop(self._loop_anchor, mouse_t)
            else:
                wb.scrub(mouse_t)
        if imgui.is_item_deactivated():
            if self._loop_anchor is None:
                wb.end_scrub()
            self._loop_anchor = None
        if imgui.is_item_hovered() and duration:
            imgui.set_tooltip(f"{mouse_t:.2f} s  (left: scrub, right-drag: loop)")
        self._paint(wb, song, origin.x, origin.y, width, duration)
        return origin.x, width

    def _paint(
        self,
        wb: Workbench,
        song: object | None,
        x0: float,
        y0: float,
        width: float,
        duration: float,
    ) -> None:
        draw = imgui.get_window_draw_list()
        scale = imgui.get_style().font_scale_dpi  # sizes below are at 96 dpi
        y1 = y0 + BAR_HEIGHT * scale

        def x_at(t: float) -> float:
            return x0 + (t / duration * width if duration else 0.0)

        draw.add_rect_filled(imgui.ImVec2(x0, y0), imgui.ImVec2(x0 + width, y1), _BACKGROUND)
        for scene in wb.scenes():
            left, right = x_at(scene.start), x_at(scene.end)
            colour = _SCENE_A if scene.index % 2 == 0 else _SCENE_B
            strip = imgui.ImVec2(right, y0 + 16 * scale)
            draw.add_rect_filled(imgui.ImVec2(left, y0), strip, colour)
            draw.add_line(imgui.ImVec2(left, y0), imgui.ImVec2(left, y1), _SCENE_LINE)
            draw.add_text(imgui.ImVec2(left + 3 * scale, y0 + scale), _TEXT, scene.name)
        ticks = self._ticks(song, duration)
        beat_px = width / max(len(ticks), 1)
        for t, is_bar in ticks:
            if is_bar or beat_px >= MIN_BEAT_SPACING_PX:
                top = y1 - (14 if is_bar else 6) * scale
                colour = _BAR_TICK if is_bar else _BEAT_TICK
                draw.add_line(imgui.ImVec2(x_at(t), top), imgui.ImVec2(x_at(t), y1), colour)
        loop = wb.clock.loop
        if loop is not None:
            draw.add_rect_filled(
                imgui.ImVec2(x_at(loop.start), y0), imgui.ImVec2(x_at(loop.end), y1), _LOOP
            )
        head = x_at(wb.clock.time)
        draw.add_line(imgui.ImVec2(head, y0), imgui.ImVec2(head, y1), _PLAYHEAD, 2.0 * scale)

    def _ticks(self, song: object | None, duration: float) -> list[tuple[float, bool]]:
        """(time, starts a bar) of every beat, recomputed only when the song or span changes."""
        tempo_map = getattr(song, "tempo_map", None)
        key = (tempo_map, duration)  # holds the map itself: an id() could be reused
        if self._grid_key is None or key[0] is not self._grid_key[0] or key[1] != self._grid_key[1]:
            self._grid_key = key
            grid = tempo_map.beat_grid(0.0, duration) if tempo_map is not None else []
            self._grid = [(line.seconds, line.is_bar_start) for line in grid]
        return self._grid
