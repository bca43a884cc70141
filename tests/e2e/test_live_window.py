"""The live window end to end under Xvfb: hot reload of a shader, a broken shader, recovery.

The app runs on a copy of the bundled intro with small bake textures. What it shows is read from
screenshots of the real window (panel hidden with F1) and from its status file
(`SANDBOX_STATUS_FILE`): frames drawn, the console's problems, the clock.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sandbox.audio.midi import load_midi
from sandbox.core.project import MUSIC_FILE
from sandbox.files.scenes import load_scenes

pytestmark = pytest.mark.e2e

SKY = Path("shaders/objects/sky.frag")


def magenta_share(pixels: np.ndarray) -> float:
    r, g, b = (pixels[..., i].astype(int) for i in range(3))
    return float(np.mean((r > 200) & (g < 60) & (b > 200)))


def green_share(pixels: np.ndarray) -> float:
    r, g, b = (pixels[..., i].astype(int) for i in range(3))
    return float(np.mean((r < 60) & (g > 200) & (b < 60)))


def paint_sky(source: str, colour: str) -> str:
    """The sky shader with its output overwritten by `colour` at the end of main()."""
    output = re.search(r"^\s*out\s+vec4\s+(\w+)\s*;", source, re.M).group(1)
    end = source.rstrip().rfind("}")
    return f"{source[:end]}    {output} = vec4({colour}, 1.0);\n}}\n"


def open_view_without_magenta(launch, root: Path, at: float, size: str, tmp_path: Path):
    """The window on `root` held at `at`, its panel hidden (F1), showing no magenta yet."""
    env = {"SANDBOX_TIME": f"{at:.3f}", "XDG_CONFIG_HOME": str(tmp_path / "config")}
    app = launch(root, "--size", size, env=env)
    app.wait_for(lambda s: s["frames"] >= 3, 90, "the first frames")
    app.key("F1")
    app.wait_for(lambda s: not s["panel"], 10, "F1 to hide the panel")
    app.frames_later()
    assert magenta_share(app.screenshot(tmp_path / "before.png")) < 0.01
    return app


def test_edit_break_and_fix_a_shader_in_the_running_window(launch, small_intro, tmp_path):
    root = small_intro
    tempo = load_midi(root / "music" / MUSIC_FILE).tempo_map  # scenes may use bar:beat
    timeline = load_scenes(root / "scenes", tempo.bar_beat_to_seconds)
    deep_space = timeline.scenes[len(timeline.scenes) // 2]
    start = (deep_space.start + deep_space.end) / 2

    env = {"SANDBOX_TIME": f"{start:.3f}", "XDG_CONFIG_HOME": str(tmp_path / "config")}
    app = launch(root, "--size", "640x360", env=env)
    first = app.wait_for(lambda s: s["frames"] >= 3, 90, "the first frames")
    baseline_problems = set(first["problems"])
    assert first["time"] == pytest.approx(start, abs=1e-3) and not first["playing"]

    app.key("F1")  # hide the panel: screenshots show the picture alone
    app.wait_for(lambda s: not s["panel"], 10, "F1 to hide the panel")
    app.frames_later()
    before = app.screenshot(tmp_path / "before.png")
    assert before.shape[:2] == (360, 640)
    assert magenta_share(before) < 0.01

    # 1. Edit the shader on disk: the sky turns magenta within a few frames.
    sky = root / SKY
    original = sky.read_text()
    sky.write_text(paint_sky(original, "1.0, 0.0, 1.0"))
    app.wait_for(lambda s: "objects" in s["reloads"], 20, "the shader reload")
    app.frames_later()
    edited = app.screenshot(tmp_path / "edited.png")
    assert magenta_share(edited) > 0.2, "the sky should be magenta after the edit"

    # 2. Break it: the app stays alive, the console shows path:line, the last good program stays.
    lines = original.splitlines()
    main_line = next(i for i, text in enumerate(lines) if text.startswith("void main"))
    broken = [*lines[: main_line + 1], "    this is not glsl;", *lines[main_line + 1 :]]
    sky.write_text("\n".join(broken) + "\n")
    bad_line = main_line + 2
    status = app.wait_for(
        lambda s: any("sky.frag" in p for p in s["problems"]), 20, "the compile error"
    )
    errors = [p for p in status["problems"] if "sky.frag" in p]
    assert any(re.search(rf"sky\.frag:{bad_line}:", p) for p in errors), errors
    app.frames_later()
    assert app.process.poll() is None
    kept = app.screenshot(tmp_path / "broken.png")
    assert magenta_share(kept) > 0.2, "the last good program keeps drawing"

    # 3. Fix it (with green this time): the error clears and the new picture shows.
    sky.write_text(paint_sky(original, "0.0, 1.0, 0.0"))
    app.wait_for(lambda s: set(s["problems"]) == baseline_problems, 20, "the error to clear")
    app.frames_later()
    fixed = app.screenshot(tmp_path / "fixed.png")
    assert green_share(fixed) > 0.2 and magenta_share(fixed) < 0.01

    # Keys reach the command layer: seek, screenshot, quit.
    app.key("Right")
    app.wait_for(lambda s: abs(s["time"] - (start + 1.0)) < 1e-3, 10, "Right to seek +1 s")
    app.key("F12")
    app.wait_for(lambda s: "screenshot" in s["notice"], 10, "F12 screenshot")
    shots = list((root / "screenshots").glob("*.png"))
    assert len(shots) == 1
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
    assert not list((root / "presets").glob("*.recovery.toml"))


GLOW = """#version 330 core
// A fullscreen background drawn after the skydome: covers the sky, not the ships.
uniform vec3 u_colour; // @param {id} = (1.0, 0.0, 1.0) color "Colour"
out vec4 f_color;
void main() {{ f_color = vec4(u_colour, 1.0); }}
"""
BACKGROUND = """
[[objects]]
id = "glow"
type = "shader"
program = "objects/glow"
"""


def test_a_shader_object_added_while_the_window_runs(launch, small_intro, tmp_path):
    """A new shader and its scene entry, saved into the running window: drawn at once, its
    @param in the registry, renamed on the next save; the scene file broken and fixed."""
    root = small_intro
    tempo = load_midi(root / "music" / MUSIC_FILE).tempo_map
    timeline = load_scenes(root / "scenes", tempo.bar_beat_to_seconds)
    deep_space = timeline.scenes[len(timeline.scenes) // 2]
    start = (deep_space.start + deep_space.end) / 2
    scene = Path(deep_space.path)
    app = open_view_without_magenta(launch, root, start, "640x360", tmp_path)

    (root / "shaders" / "objects" / "glow.frag").write_text(GLOW.format(id="glow.colour"))
    scene.write_text(scene.read_text() + BACKGROUND)
    app.wait_for(lambda s: "glow.colour" in s["params"], 30, "the shader object's @param")
    app.frames_later()
    assert magenta_share(app.screenshot(tmp_path / "added.png")) > 0.2, "drawn over the sky"

    (root / "shaders" / "objects" / "glow.frag").write_text(GLOW.format(id="glow.tint"))
    status = app.wait_for(lambda s: "glow.tint" in s["params"], 30, "the renamed @param")
    assert "glow.colour" not in status["params"]

    # A broken scene entry: reported at its line, the last good timeline keeps drawing.
    good = scene.read_text()
    scene.write_text(good.replace('program = "objects/glow"', 'program = "objects/glow"\nmesh = 3'))
    app.wait_for(lambda s: any(scene.name in p and "mesh" in p for p in s["problems"]), 30,
                 "the scene error")  # fmt: skip
    app.frames_later()
    assert magenta_share(app.screenshot(tmp_path / "broken.png")) > 0.2
    scene.write_text(good)
    app.wait_for(lambda s: not any(scene.name in p for p in s["problems"]), 30, "the fix")
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0


PLANET = Path("shaders/objects/planet.frag")
EARTH_AT = 58.0  # the Earth scene: the planet in the middle of the view
HEAVY_LINES = 150  # of dependent math: seconds of llvmpipe compile for a niced worker
# The worker at nice 10 beside a busy loop and llvmpipe's frames gets little of the 2 cores.
BUILD_DEADLINE_S = 300


def heavy_magenta(source: str) -> str:
    """`source` painting magenta after a long chain of math the compiler cannot fold away,
    seeded with a number no earlier run used (no shader cache holds it)."""
    output = re.search(r"^\s*out\s+vec4\s+(\w+)\s*;", source, re.M).group(1)
    end = source.rstrip().rfind("}")
    chain = [f"    float heavy = {time.time_ns() % 999_983}.0 * gl_FragCoord.x;"]
    chain += [f"    heavy = sin(heavy * 1.{i:04d} + {i}.0);" for i in range(HEAVY_LINES)]
    paint = f"    {output} = vec4(1.0, 0.0, 1.0, 1.0) * (1.0 + 1e-6 * heavy);"
    return "\n".join([source[:end], *chain, paint, "}", ""])


@pytest.mark.slow
def test_a_planet_save_builds_beside_a_busy_loop_while_the_view_draws_on(
    launch, small_intro, tmp_path
):
    """A save of planet.frag (a long compile) with a busy loop on the machine: the view keeps
    drawing (with the last good programs) while they are built in the background, then shows
    the new planet, and the console has no line saying the view builds on the frame."""
    root = small_intro
    app = open_view_without_magenta(launch, root, EARTH_AT, "480x270", tmp_path)
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        planet = root / PLANET
        planet.write_text(heavy_magenta(planet.read_text()))
        building = app.wait_for(lambda s: "planet" in s["building"], 30, "the planet's build")
        drawn, deadline = [building["frames"]], time.monotonic() + BUILD_DEADLINE_S
        while (status := app.status()).get("building") and time.monotonic() < deadline:
            if "planet" in status["building"]:
                drawn.append(status["frames"])
            time.sleep(0.05)
        assert not app.status()["building"], f"the builds took over {BUILD_DEADLINE_S} s"
    finally:
        busy.kill()
        busy.wait()
    assert max(drawn) - min(drawn) >= 2, f"frames drawn while the planet was building: {drawn}"
    app.frames_later()
    after = app.screenshot(tmp_path / "after.png")
    assert magenta_share(after) > 0.02, "the new planet program should draw"
    assert not any("planet.frag" in p for p in app.status()["problems"])
    assert "built on the frame" not in app.log.read_text(), app.log.read_text()[-2000:]
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
