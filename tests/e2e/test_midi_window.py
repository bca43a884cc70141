"""MIDI controllers in the real window under Xvfb, through a real MIDI system: a private JACK
server (python-rtmidi's Linux wheel speaks JACK; there is no ALSA sequencer here) and a
controller of the test's own, a JACK client (once plugged in after the window opened).

A right-click on a slider learns a control; the CC moves the slider (the status file) and the
picture (a shader object whose brightness is the learnt parameter, in screenshots); soft
takeover and its mark; learnt again from a 14-bit pair. Mappings written by hand into a
`midi/` folder made while the window runs: a relative encoder steps an int, a pad toggles a
float; a broken file refused at path:line while the last good mappings work; the controller
unplugged and plugged in again; the learn key; a restart with the saved mappings.
"""

from __future__ import annotations

import time
from pathlib import Path

import mido
import numpy as np
import pytest
from midi_server import JACK_BACKEND, jack_server
from test_layout import move, xdotool
from test_live_window import magenta_share

from sandbox.audio.midi import load_midi
from sandbox.core.project import MUSIC_FILE
from sandbox.files.scenes import load_scenes

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

PORT = "testctl:knobs"
GLOW = """#version 330 core
// A fullscreen background drawn after the skydome, as bright as the learnt parameter.
uniform float u_level; // @param glow.level 0..1 = 0.5 "Level"
uniform int u_steps;   // @param glow.steps 0..8 = 4 "Steps"
uniform bool u_flip;   // @param glow.flip = false "Flip"
out vec4 f_color;
void main() {
    float level = u_flip ? 1.0 - u_level : u_level;
    f_color = vec4(vec3(1.0, 0.0, 1.0) * level * float(u_steps + 1) / float(u_steps + 1), 1.0);
}
"""
BACKGROUND = """
[[objects]]
id = "glow"
type = "shader"
program = "objects/glow"
"""
PAD = """
[[mapping]]
param = "glow.level"
port = "testctl:knobs"
channel = 1
control = "note"
number = 36
mode = "toggle"
"""
RELATIVE = """
[[mapping]]   # a relative encoder, written by hand
param = "glow.steps"
port = "testctl:knobs"
channel = 1
control = "cc"
number = 20
mode = "relative-twos"
"""


@pytest.fixture
def jack(tmp_path, monkeypatch):
    try:
        with jack_server(tmp_path / "jackd.log") as env:
            for key, value in env.items():
                monkeypatch.setenv(key, value)  # this process's controller reaches it too
            yield env
    except RuntimeError as exc:
        pytest.fail(str(exc))


class Controller:
    """A MIDI controller: a JACK client `testctl` with the output port `knobs`."""

    def __init__(self) -> None:
        self.port = mido.Backend(JACK_BACKEND).open_output(
            "knobs", virtual=True, client_name="testctl"
        )

    def cc(self, number: int, *values: int) -> None:
        for value in values:
            self.port.send(mido.Message("control_change", control=number, value=value))
            time.sleep(0.01)

    def note(self, note: int) -> None:
        self.port.send(mido.Message("note_on", note=note, velocity=100))
        self.port.send(mido.Message("note_off", note=note))

    def close(self) -> None:
        if not self.port.closed:
            self.port.close()


@pytest.fixture
def controllers(jack):
    """Makes Controllers, and closes each one left open when the test ends, before its JACK
    server goes: a port left to the garbage collector after the server has gone takes the
    whole test run down with it (rtmidi's JACK client faults on close)."""
    made: list[Controller] = []

    def make() -> Controller:
        made.append(Controller())
        return made[-1]

    yield make
    for controller in made:
        controller.close()


@pytest.fixture
def glow_intro(small_intro: Path) -> tuple[Path, float]:
    root = small_intro
    (root / "shaders" / "objects" / "glow.frag").write_text(GLOW)
    tempo = load_midi(root / "music" / MUSIC_FILE).tempo_map
    scenes = load_scenes(root / "scenes", tempo.bar_beat_to_seconds).scenes
    deep_space = scenes[len(scenes) // 2]
    scene = Path(deep_space.path)
    scene.write_text(scene.read_text() + BACKGROUND)
    return root, (deep_space.start + deep_space.end) / 2


def midi(status: dict) -> dict:
    return status.get("midi") or {}


def value(app, param: str) -> float:
    return midi(app.status())["values"][param]


def wait_value(app, param: str, expected: float, what: str, timeout: float = 20.0) -> dict:
    return app.wait_for(
        lambda s: abs(midi(s).get("values", {}).get(param, -1e9) - expected) < 1e-6, timeout, what
    )


def click(app, key: str, button: str = "1") -> None:
    """Click the middle of a widget the status file says the panel drew: press and release a
    few frames apart, so that ImGui sees the hover, the press and the release in turn."""
    shown = app.wait_for(lambda s: s["key_widgets"].get(key, [0, 0, 0, 0])[2] > 0, 20, key)
    x, y, width, height = shown["key_widgets"][key]
    move(app, x + width / 2, y + height / 2)
    app.frames_later(2)
    xdotool(app, "mousedown", button)
    app.frames_later(2)
    xdotool(app, "mouseup", button)
    app.frames_later(2)


def show_glow(app) -> None:
    """Filter the Parameters panel down to the glow group."""
    click(app, "filter")
    xdotool(app, "type", "glow.")
    app.key("Return")  # the field lets go of the keyboard (and of the mouse's next click)
    app.frames_later(3)  # a key before then would still be typing
    app.wait_for(lambda s: "group:earth" not in s["key_widgets"], 20, "the filter")
    app.wait_for(lambda s: s["key_widgets"].get("glow.level", [0, 0, 0, 0])[2] > 0, 20,
                 "the glow group open (a filter opens what it finds)")  # fmt: skip


def view_pixels(app, path: Path) -> np.ndarray:
    x, y, width, height = app.status()["view"]
    return app.screenshot(path)[y : y + height, x : x + width]


def learn_by_menu(app, param: str) -> None:
    # In the full suite the slider's menu has, now and then, not opened on the first right-click
    # (seen at ~3 frames a second; cause not found): the click is made again, as a person would,
    # at most three times; Learn MIDI from the menu is what is tested.
    for attempt in range(3):
        click(app, param, "3")
        try:
            app.wait_for(lambda s: "menu:learn" in s["key_widgets"], 10, "the slider's menu")
            break
        except pytest.fail.Exception:
            if attempt == 2:
                raise
    click(app, "menu:learn")
    app.wait_for(lambda s: midi(s).get("learning") == param, 10, f"Learn MIDI armed for {param}")


def start(launch, root: Path, at: float, env: dict, tmp_path: Path):
    app = launch(root, env={**env, "SANDBOX_TIME": f"{at:.3f}",
                            "XDG_CONFIG_HOME": str(tmp_path / "config")})  # fmt: skip
    app.wait_for(lambda s: s["frames"] >= 3 and s.get("view"), 120, "the first frames")
    assert midi(app.status())["ports"][0] == "intro-sandbox"
    return app


def test_learn_takeover_14_bits_and_the_picture(launch, glow_intro, jack, controllers, tmp_path):
    root, at = glow_intro
    app = start(launch, root, at, jack, tmp_path)
    controller = controllers()  # plugged in after the window opened: found by the rescans
    # Found by a rescan (each 0.5 s; tests/unit/test_midi_ports.py holds it to a second where
    # no frame is drawn: here the rescan waits for the GIL while llvmpipe draws a slow frame,
    # so a bound in seconds would measure the machine's load).
    app.wait_for(lambda s: PORT in midi(s)["ports"], 10, "the controller's port")
    show_glow(app)
    dim = view_pixels(app, tmp_path / "half.png")
    assert magenta_share(dim) < 0.01  # level 0.5: (128, 0, 128)

    learn_by_menu(app, "glow.level")
    controller.cc(7, 127)  # learnt from its first move
    status = app.wait_for(lambda s: midi(s)["mappings"], 10, "the mapping")
    assert midi(status)["mappings"] == [
        {"target": "glow.level", "control": f"{PORT} ch1 CC 7", "mode": "absolute"}
    ]
    assert 'port = "testctl:knobs"' in (root / "midi" / "mappings.toml").read_text()

    # Soft takeover: at 127 the control is far from 0.5; the slider shows where it is.
    controller.cc(7, 127, 126)
    status = app.wait_for(
        lambda s: midi(s)["positions"]["glow.level"] == pytest.approx(126 / 127), 10, "the mark"
    )
    assert midi(status)["values"]["glow.level"] == 0.5
    controller.cc(7, 80, 60)  # passes 0.5: taken over
    wait_value(app, "glow.level", 60 / 127, "the control taking the value over")
    controller.cc(7, 90, 110, 127)
    wait_value(app, "glow.level", 1.0, "the control at the top")
    app.frames_later(3)
    bright = view_pixels(app, tmp_path / "full.png")
    assert magenta_share(bright) > 0.2, "the picture follows the control"

    # Learn again, from a 14-bit fader: MSB on CC 1, LSB on CC 33.
    learn_by_menu(app, "glow.level")
    controller.cc(1, 127)
    controller.cc(33, 127)
    status = app.wait_for(lambda s: "CC14 1" in str(midi(s)["mappings"]), 10, "a 14-bit pair")
    assert len(midi(status)["mappings"]) == 1
    for msb, lsb in ((127, 100), (100, 77)):
        controller.cc(1, msb)
        controller.cc(33, lsb)
    wait_value(app, "glow.level", (100 * 128 + 77) / 16383, "a 14-bit value")
    controller.cc(1, 0)
    controller.cc(33, 0)
    wait_value(app, "glow.level", 0.0, "the fader at the bottom")
    app.frames_later(3)
    dark = view_pixels(app, tmp_path / "dark.png")
    assert magenta_share(dark) < 0.01 and dark.mean() < dim.mean()
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
    controller.close()


def test_mapping_file_encoders_notes_replug_and_restart(
    launch, glow_intro, jack, controllers, tmp_path
):
    root, at = glow_intro
    mappings = root / "midi" / "mappings.toml"
    controller = controllers()
    app = start(launch, root, at, jack, tmp_path)
    app.wait_for(lambda s: PORT in midi(s)["ports"], 10, "the controller's port")

    # A hand-written relative encoder and pad, saved into the file: reloaded by the watcher.
    mappings.parent.mkdir()
    mappings.write_text("schema = 1\n" + RELATIVE + PAD)
    app.wait_for(lambda s: "CC 20" in str(midi(s)["mappings"]), 20, "the file reloaded")
    controller.cc(20, 1, 1, 1, 127)  # two's complement: +1 +1 +1 -1
    wait_value(app, "glow.steps", 6, "the encoder's steps")
    controller.note(36)  # a pad on a float: each press toggles it between its ends
    wait_value(app, "glow.level", 0.0, "the pad toggling the float down")
    controller.note(36)
    wait_value(app, "glow.level", 1.0, "the pad toggling the float up")

    # A broken file: refused at its line, the last good mappings go on working.
    good = mappings.read_text()
    mappings.write_text(good.replace('mode = "relative-twos"', 'mode = "sideways"'))
    line = next(i for i, t in enumerate(good.splitlines(), 1) if "relative-twos" in t)
    status = app.wait_for(lambda s: midi(s)["problem"], 20, "the file's problem")
    assert midi(status)["problem"].startswith(f"{mappings}:{line}: mode 'sideways'")
    controller.cc(20, 127)
    wait_value(app, "glow.steps", 5, "the last good mapping at work")
    mappings.write_text(good)
    app.wait_for(lambda s: midi(s)["problem"] is None, 20, "the fixed file")

    # Unplugged and plugged in again: closed, then opened again by its name.
    controller.close()
    app.wait_for(lambda s: PORT not in midi(s)["ports"], 10, "the port to go")
    controller = controllers()
    app.wait_for(lambda s: PORT in midi(s)["ports"], 10, "the port to come back")
    controller.cc(20, 127)
    wait_value(app, "glow.steps", 4, "the encoder after the replug")
    # The learn key (M) turns learn mode on and off.
    app.key("m")
    app.wait_for(lambda s: midi(s)["learn_mode"], 10, "learn mode")
    app.key("m")
    app.wait_for(lambda s: not midi(s)["learn_mode"], 10, "learn mode off")
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0

    # A restart: the mappings come from the file.
    app = start(launch, root, at, jack, tmp_path)
    app.wait_for(lambda s: PORT in midi(s)["ports"], 10, "the port after a restart")
    targets = sorted(m["target"] for m in midi(app.status())["mappings"])
    assert targets == ["glow.level", "glow.steps"]
    controller.cc(20, 1, 1)
    wait_value(app, "glow.steps", 6, "the encoder after a restart (from 4: nothing was saved)")
    controller.note(36)
    wait_value(app, "glow.level", 0.0, "the pad after a restart")
    app.key("Escape")
    assert app.process.wait(timeout=20) == 0
    controller.close()
