"""The live view's preview scale in the real window under Xvfb: R (and Shift+R) change the size
the intro renders at, and the picture shows it.

The sky shader is replaced by a checkerboard of 2×2 render pixels, so the scale can be read off
a screenshot: at all of the view a row of the window crosses from dark to light every 2 pixels,
at 1/4 every 8 (the small render stretched over the view, filtered), at 1/2 every 4.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.e2e

SKY = Path("shaders/objects/sky.frag")
CELL = 2  # render pixels per checkerboard cell
WIDTH, HEIGHT = 640, 360


def checkerboard_sky(source: str) -> str:
    """The sky shader with its output overwritten at the end of main() by 2×2-pixel cells."""
    output = re.search(r"^\s*out\s+vec4\s+(\w+)\s*;", source, re.M).group(1)
    end = source.rstrip().rfind("}")
    cells = f"floor(gl_FragCoord.xy / {CELL}.0)"
    checker = f"mod({cells}.x + {cells}.y, 2.0)"
    return f"{source[:end]}    {output} = vec4(vec3({checker}), 1.0);\n}}\n"


def crossings_per_row(pixels: np.ndarray) -> float:
    """How often a row goes from dark to light or back (the median over the rows)."""
    grey = pixels.astype(np.float32).mean(axis=2)
    light = grey > 0.5 * (grey.min() + grey.max())
    return float(np.median(np.count_nonzero(light[:, 1:] != light[:, :-1], axis=1)))


def test_the_preview_scale_renders_fewer_pixels_stretched_over_the_view(
    launch, small_intro, tmp_path
):
    root = small_intro
    sky = root / SKY
    sky.write_text(checkerboard_sky(sky.read_text()))
    env = {"SANDBOX_TIME": "45.0", "XDG_CONFIG_HOME": str(tmp_path / "config")}
    app = launch(root, "--size", f"{WIDTH}x{HEIGHT}", env=env)
    app.wait_for(lambda s: s["frames"] >= 3, 90, "the first frames")
    app.key("F1")  # the panel hidden: the view is the whole window
    status = app.wait_for(lambda s: not s["panel"], 10, "F1 to hide the panel")
    app.frames_later()
    status = app.status()
    assert status["preview_scale"] == 1.0 and status["render_size"] == [WIDTH, HEIGHT]
    full = crossings_per_row(app.screenshot(tmp_path / "all.png"))
    assert full > 0.8 * WIDTH / CELL, "the checkerboard should fill most of the sky"

    app.key("r", "r", "r")  # all → 3/4 → 1/2 → 1/4
    app.wait_for(lambda s: s["preview_scale"] == 0.25, 10, "R three times: 1/4")
    app.frames_later()
    assert app.status()["render_size"] == [WIDTH // 4, HEIGHT // 4]
    quarter = crossings_per_row(app.screenshot(tmp_path / "quarter.png"))
    assert full / quarter == pytest.approx(4.0, rel=0.2), (full, quarter)

    app.key("shift+r")  # back up to 1/2
    app.wait_for(lambda s: s["preview_scale"] == 0.5, 10, "Shift+R: 1/2")
    app.frames_later()
    assert app.status()["render_size"] == [WIDTH // 2, HEIGHT // 2]
    half = crossings_per_row(app.screenshot(tmp_path / "half.png"))
    assert full / half == pytest.approx(2.0, rel=0.2), (full, half)
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
