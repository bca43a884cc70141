"""Where the panels and the intro's view go: a dock space whose central node is the view.

Panels dock around a central node that no panel may dock into (`no_docking_over_central_node`)
and that ImGui leaves transparent (`passthru_central_node`); the intro is drawn there, letterboxed
at its own aspect ratio, so it is never under a docked panel. The first start (no saved layout)
builds the default: parameters on the right, transport and console at the bottom, stats, the
selected event, textures, budget and shortcuts tabbed under the parameters. ImGui saves whatever
the person makes of it in `layout_file()`, in their config folder: a layout belongs to the
person, not to the intro.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

from imgui_bundle import imgui
from imgui_bundle.imgui import internal

APP_FOLDER = "intro-sandbox"
# The intro's own shape: `sandbox render`'s 1920x1080 and the window's default 1280x720.
INTRO_ASPECT = 16 / 9
DOCKSPACE = "Workbench"
# Share of the window the default layout gives the side column and the bottom row: 27 % each
# leaves 73 % x 73 % = 53 % of a 16:9 window to the 16:9 view.
SIDE_SHARE = 0.27
BOTTOM_SHARE = 0.27
RIGHT_TOP_WINDOWS = ("Parameters",)
RIGHT_BOTTOM_WINDOWS = ("Stats", "Event", "Textures", "###Budget", "Shortcuts")
BOTTOM_LEFT_WINDOWS = ("Transport",)
BOTTOM_RIGHT_WINDOWS = ("Console",)
MIN_VIEW = 16  # pixels per side: the engine needs a real target


@dataclass(frozen=True)
class Rect:
    """A rectangle in ImGui's coordinates (points, y down)."""

    x: float
    y: float
    width: float
    height: float

    @property
    def area(self) -> float:
        return self.width * self.height

    def contains(self, x: float, y: float) -> bool:
        return self.x <= x < self.x + self.width and self.y <= y < self.y + self.height


def config_folder() -> Path:
    """The person's config folder for the sandbox: $XDG_CONFIG_HOME where set (anywhere),
    else %APPDATA% on Windows, ~/Library/Application Support on macOS, ~/.config elsewhere."""
    if os.environ.get("XDG_CONFIG_HOME"):
        base = Path(os.environ["XDG_CONFIG_HOME"])
    elif sys.platform == "win32" and os.environ.get("APPDATA"):
        base = Path(os.environ["APPDATA"])
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Application Support"
    else:
        base = Path.home() / ".config"
    return base / APP_FOLDER


def layout_file() -> Path:
    """Where ImGui keeps the panel layout between runs."""
    return config_folder() / "imgui.ini"


def letterbox(area: Rect, aspect: float = INTRO_ASPECT) -> Rect:
    """The largest rectangle of `aspect` (width / height) centred in `area`."""
    width = min(area.width, area.height * aspect)
    height = width / aspect
    return Rect(
        area.x + (area.width - width) / 2, area.y + (area.height - height) / 2, width, height
    )


def dock_space(build_default: bool) -> Rect:
    """Submit this frame's dock space over the window (building the default layout first when
    asked); returns the central node's rectangle, where the view goes."""
    viewport = imgui.get_main_viewport()
    dock_id = imgui.get_id(DOCKSPACE)
    if build_default:
        _build_default(dock_id, viewport)
    flags = (
        imgui.DockNodeFlags_.passthru_central_node
        | imgui.DockNodeFlags_.no_docking_over_central_node
    )
    imgui.dock_space_over_viewport(dock_id, viewport, flags)
    central = internal.dock_builder_get_central_node(dock_id)
    if central is None:  # every panel undocked: the whole window is free
        return Rect(viewport.work_pos.x, viewport.work_pos.y, *viewport.work_size)
    return Rect(central.pos.x, central.pos.y, central.size.x, central.size.y)


def keep_dock_space_alive() -> None:
    """While the panels are hidden: keep the docked layout without drawing it."""
    flags = imgui.DockNodeFlags_.keep_alive_only | imgui.DockNodeFlags_.passthru_central_node
    imgui.dock_space_over_viewport(imgui.get_id(DOCKSPACE), flags=flags)  # no background


def _build_default(dock_id: int, viewport: imgui.Viewport) -> None:
    internal.dock_builder_remove_node(dock_id)
    internal.dock_builder_add_node(dock_id, internal.DockNodeFlagsPrivate_.dock_space)
    internal.dock_builder_set_node_size(dock_id, viewport.work_size)
    split = internal.dock_builder_split_node
    right = split(dock_id, imgui.Dir.right, SIDE_SHARE)
    bottom = split(right.id_at_opposite_dir, imgui.Dir.down, BOTTOM_SHARE)
    right_bottom = split(right.id_at_dir, imgui.Dir.down, 0.45)
    bottom_right = split(bottom.id_at_dir, imgui.Dir.right, 0.35)
    for names, node in (
        (RIGHT_TOP_WINDOWS, right_bottom.id_at_opposite_dir),
        (RIGHT_BOTTOM_WINDOWS, right_bottom.id_at_dir),
        (BOTTOM_LEFT_WINDOWS, bottom_right.id_at_opposite_dir),
        (BOTTOM_RIGHT_WINDOWS, bottom_right.id_at_dir),
    ):
        for name in names:
            internal.dock_builder_dock_window(name, node)
    internal.dock_builder_finish(dock_id)
