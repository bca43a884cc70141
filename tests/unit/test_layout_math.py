"""Layout arithmetic and where the layout is kept (no window, no GL)."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from sandbox.core.errors import SandboxError
from sandbox.live.ui.layout import (
    BOTTOM_SHARE,
    INTRO_ASPECT,
    SIDE_SHARE,
    Rect,
    config_folder,
    layout_file,
    letterbox,
)
from sandbox.live.ui.panel_ui import SCALE_VARIABLE, content_scale


@pytest.mark.parametrize(
    ("area", "expected"),
    [
        (Rect(0, 0, 1600, 900), Rect(0, 0, 1600, 900)),  # the same shape: all of it
        (Rect(0, 0, 1000, 900), Rect(0, 168.75, 1000, 562.5)),  # too tall: bars above, below
        (Rect(10, 20, 1600, 450), Rect(410, 20, 800, 450)),  # too wide: bars left, right
    ],
)
def test_letterbox_centres_the_largest_rectangle_of_the_aspect(area: Rect, expected: Rect):
    assert letterbox(area) == pytest.approx(expected)
    boxed = letterbox(area)
    assert boxed.width / boxed.height == pytest.approx(INTRO_ASPECT)


def test_default_layout_leaves_the_view_half_a_default_window():
    """The default split of a 1280x720 window, before the 2-px splitters."""
    free = Rect(0, 0, 1280 * (1 - SIDE_SHARE), 720 * (1 - BOTTOM_SHARE))
    assert letterbox(free).area / (1280 * 720) > 0.52


def test_rect_contains_its_top_left_but_not_its_far_edges():
    rect = Rect(10, 20, 30, 40)
    assert rect.contains(10, 20) and rect.contains(39.9, 59.9)
    assert not rect.contains(40, 30) and not rect.contains(20, 60) and not rect.contains(9, 30)


def test_the_layout_lives_in_the_config_folder(monkeypatch, tmp_path: Path):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert layout_file() == tmp_path / "intro-sandbox" / "imgui.ini"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    if sys.platform.startswith("linux"):
        assert config_folder() == tmp_path / "home" / ".config" / "intro-sandbox"


def _window(screen_scale: float | None, pixel_ratio: float) -> SimpleNamespace:
    screen = None if screen_scale is None else SimpleNamespace(get_scale=lambda: screen_scale)
    return SimpleNamespace(_window=SimpleNamespace(screen=screen), pixel_ratio=pixel_ratio)


@pytest.mark.parametrize(
    ("screen_scale", "pixel_ratio", "expected"),
    [
        (1.5, 1.0, 1.5),  # a 144 dpi X11 or Windows screen: one pixel per point, UI 1.5x
        (2.0, 2.0, 1.0),  # Retina: the framebuffer has the pixels already
        (None, 1.0, 1.0),  # the headless window: no screen
    ],
)
def test_content_scale(monkeypatch, screen_scale, pixel_ratio, expected):
    monkeypatch.delenv(SCALE_VARIABLE, raising=False)
    assert content_scale(_window(screen_scale, pixel_ratio)) == expected


def test_content_scale_override_and_its_error(monkeypatch):
    monkeypatch.setenv(SCALE_VARIABLE, "1.25")
    assert content_scale(_window(1.0, 1.0)) == 1.25
    monkeypatch.setenv(SCALE_VARIABLE, "big")
    with pytest.raises(SandboxError, match="SANDBOX_UI_SCALE='big': expected a number"):
        content_scale(_window(1.0, 1.0))
