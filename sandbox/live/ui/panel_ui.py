"""The live window's ImGui side: context, renderer, input, the docked panels and the view.

A frame is `begin` (lay out the dock space and draw the panels; returns where the intro goes),
the intro rendered into that rectangle's target, then `finish` (the intro's texture into the
free area, the panels over everything, into the window's framebuffer).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import moderngl
from imgui_bundle import imgui, implot

from sandbox.core.errors import SandboxError
from sandbox.engine.engine import Engine
from sandbox.gl.timings import FrameTimer
from sandbox.live.shortcuts import help_text
from sandbox.live.ui.budget_meter import BudgetMeter
from sandbox.live.ui.console import draw_console
from sandbox.live.ui.imgui_input import ImGuiInput
from sandbox.live.ui.imgui_renderer import ImGuiRenderer
from sandbox.live.ui.layout import MIN_VIEW, Rect, dock_space, keep_dock_space_alive, letterbox
from sandbox.live.ui.params_panel import ParamsPanel
from sandbox.live.ui.stats import StatsPanel
from sandbox.live.ui.textures_panel import TexturesPanel
from sandbox.live.ui.timeline_panel import EventPanel
from sandbox.live.ui.transport import TransportPanel
from sandbox.live.workbench import Workbench

# `SANDBOX_UI_SCALE=1.5` overrides the screen's content scale (screens that misreport their DPI).
SCALE_VARIABLE = "SANDBOX_UI_SCALE"
FIRST_TAB = "Stats"  # the tab shown first where several share a node


class PanelUI:
    """Owns the ImGui context for one window; the layout persists in `ini_path`."""

    def __init__(self, window: Any, ini_path: Path):
        self.window = window
        imgui.create_context()
        implot.create_context()
        self.io = imgui.get_io()
        self.io.config_flags |= imgui.ConfigFlags_.docking_enable
        ini_path.parent.mkdir(parents=True, exist_ok=True)
        self._build_default = not ini_path.exists()
        self.io.set_ini_filename(str(ini_path))
        self.scale = content_scale(window)
        style = imgui.get_style()
        style.scale_all_sizes(self.scale)
        style.font_scale_dpi = self.scale  # glyphs rasterised at that size: crisp, not stretched
        self.renderer = ImGuiRenderer(window.ctx)
        self.input = ImGuiInput(window)
        self.transport = TransportPanel()
        self.params = ParamsPanel()
        self.event = EventPanel()
        self.textures = TexturesPanel(self.renderer)
        self.stats = StatsPanel()
        self.budget = BudgetMeter()
        self.view = Rect(0, 0, 0, 0)  # where the intro was shown last frame (points)
        self._timer = FrameTimer()  # the engine's, from `begin`: `finish` times the panel

    def begin(self, wb: Workbench, engine: Engine, delta_time: float, panels: bool) -> Rect:
        """Start a frame: the dock space and (with `panels`) every panel. Returns the view's
        rectangle in framebuffer pixels, whole pixels, at the intro's aspect ratio."""
        self._timer = engine.timings
        io = self.io
        width, height = self.window.size
        buffer_width, buffer_height = self.window.buffer_size
        io.display_size = imgui.ImVec2(width, height)
        scale = (buffer_width / max(width, 1), buffer_height / max(height, 1))
        io.display_framebuffer_scale = imgui.ImVec2(*scale)
        io.delta_time = delta_time
        imgui.new_frame()
        if panels:
            free = dock_space(self._build_default)
            self._panels(wb, engine)
            if self._build_default:
                imgui.set_window_focus(FIRST_TAB)  # not the last window docked
                self._build_default = False
        else:  # keep the docked layout alive while it is hidden
            keep_dock_space_alive()
            free = Rect(0, 0, width, height)
        pixels = _snap(letterbox(free), scale)
        self.view = Rect(
            pixels.x / scale[0],
            pixels.y / scale[1],
            pixels.width / scale[0],
            pixels.height / scale[1],
        )
        return pixels

    def finish(self, view: moderngl.Texture | None) -> None:
        """Draw the intro's `view` texture (None: the intro is in the framebuffer already) and
        the panels into the bound framebuffer."""
        if view is not None:
            rect = self.view
            imgui.get_background_draw_list().add_image(
                self.renderer.texture_ref(view, opaque=True),
                imgui.ImVec2(rect.x, rect.y),
                imgui.ImVec2(rect.x + rect.width, rect.y + rect.height),
                imgui.ImVec2(0, 1),  # GL's rows start at the bottom
                imgui.ImVec2(1, 0),
            )
        self.input.update_cursor()
        with self._timer.section("panel"):
            imgui.render()
            self.renderer.render(imgui.get_draw_data())

    def over_view(self, x: float, y: float) -> bool:
        """Is the window point (x, y) on the intro, not on a panel?"""
        return self.view.contains(x, y) and not self.io.want_capture_mouse

    def reset_layout(self) -> None:
        """Back to the default layout at the next frame."""
        self._build_default = True

    def _panels(self, wb: Workbench, engine: Engine) -> None:
        self.transport.draw(wb, engine.song)
        self.params.draw(wb)
        self.event.draw(wb)
        draw_console([*engine.problems(), *engine.warnings()], engine.stats.reloads, wb.notice)
        self.stats.draw(engine.timings)
        self.textures.draw(engine.bakes.textures, engine.bakes.passes)
        self.budget.draw()
        if imgui.begin("Shortcuts")[0]:
            imgui.text_unformatted(help_text())
            if imgui.button("Reset layout"):
                self.reset_layout()
        imgui.end()

    def release(self) -> None:
        """Free the GL objects and the ImGui context (the layout is saved first)."""
        imgui.save_ini_settings_to_disk(self.io.get_ini_filename())
        self.textures.release()
        self.renderer.release()
        implot.destroy_context()
        imgui.destroy_context()


def content_scale(window: Any) -> float:
    """How much larger than at 96 dpi to draw the UI, beyond the framebuffer's own scale (a
    Retina framebuffer already has 2 pixels per point; a 144 dpi X11 screen has 1 and 1.5)."""
    override = os.environ.get(SCALE_VARIABLE)
    if override:
        try:
            return max(float(override), 0.5)
        except ValueError:
            raise SandboxError(
                f"{SCALE_VARIABLE}={override!r}: expected a number like 1.5"
            ) from None
    screen = getattr(getattr(window, "_window", None), "screen", None)  # pyglet's window
    get_scale = getattr(screen, "get_scale", None)
    if get_scale is None:
        return 1.0
    return max(float(get_scale()) / max(window.pixel_ratio, 1.0), 1.0)


def _snap(rect: Rect, scale: tuple[float, float]) -> Rect:
    """`rect` (points) in whole framebuffer pixels, at least MIN_VIEW per side."""
    x, y = math.ceil(rect.x * scale[0]), math.ceil(rect.y * scale[1])
    right = math.floor((rect.x + rect.width) * scale[0])
    bottom = math.floor((rect.y + rect.height) * scale[1])
    return Rect(x, y, max(right - x, MIN_VIEW), max(bottom - y, MIN_VIEW))
