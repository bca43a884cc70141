"""The MIDI input through a real MIDI system (a private JACK server, no window): the virtual
port, a controller plugged in later and by name, clock and active sensing dropped, a port that
goes and comes back; no MIDI system at all; `sandbox midi` and `sandbox midi monitor`."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import mido
import pytest

from sandbox.core.project import new_project
from sandbox.files.midi_map import Mapping, mappings_text
from sandbox.live.midi.controls import decode
from sandbox.live.midi.ports import NO_MIDI, VIRTUAL_PORT, open_input
from tests.e2e.midi_server import JACK_BACKEND, jack_server


@pytest.fixture
def jack(tmp_path, monkeypatch):
    try:
        with jack_server(tmp_path / "jackd.log") as env:
            for key, value in env.items():
                monkeypatch.setenv(key, value)
            try:
                yield env
            finally:
                while OPENED:
                    port = OPENED.pop()
                    if not port.closed:
                        port.close()
    except RuntimeError as exc:
        pytest.fail(str(exc))


def until(condition, seconds: float = 5.0) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return False


# Output ports a test opened: `jack` closes them at the test's end whatever happened, before
# its server goes (a port left to the garbage collector after that faults the whole run).
OPENED: list = []


def output(name: str, **options):
    OPENED.append(mido.Backend(JACK_BACKEND).open_output(name, **options))
    return OPENED[-1]


def controller(name: str = "knobs", client: str = "testctl"):
    return output(name, virtual=True, client_name=client)


def test_ports_virtual_plugged_later_by_name_and_replugged(jack):
    midi, line = open_input()
    assert midi is not None, line
    try:
        assert line == f"MIDI (UNIX_JACK): 0 input port(s) and the virtual port {VIRTUAL_PORT}"
        assert midi.port_names() == [VIRTUAL_PORT]
        # Something playing into the virtual port.
        into = output(f"{VIRTUAL_PORT}:{VIRTUAL_PORT}")
        into.send(mido.Message("control_change", control=1, value=2))
        got: list = []
        assert until(lambda: got.extend(midi.drain()) or got)
        assert got == [(VIRTUAL_PORT, [0xB0, 1, 2])]
        # A controller plugged in later: opened by a rescan within a second.
        plugged = time.monotonic()
        knobs = controller()
        assert until(lambda: "testctl:knobs" in midi.port_names())
        assert midi.opened["testctl:knobs"] - plugged < 1.0
        for message in ("clock", "active_sensing"):
            knobs.send(mido.Message(message))
        knobs.send(mido.Message("note_on", channel=9, note=36, velocity=90))
        got = []
        assert until(lambda: got.extend(midi.drain()) or got)
        time.sleep(0.2)
        got.extend(midi.drain())
        assert [decode(*item) for item in got if item[0] == "testctl:knobs"] == [
            decode("testctl:knobs", [0x99, 36, 90])
        ]  # clock and active sensing never reach the queue
        # Unplugged: closed; plugged in again: opened again, by the same name.
        knobs.close()
        assert until(lambda: "testctl:knobs" not in midi.port_names())
        knobs = controller()
        assert until(lambda: "testctl:knobs" in midi.port_names())
        knobs.send(mido.Message("control_change", control=7, value=5))
        got = []
        assert until(lambda: got.extend(midi.drain()) or got)
        assert got == [("testctl:knobs", [0xB0, 7, 5])]
        knobs.close()
    finally:
        midi.close()


def test_without_a_midi_system_one_line_and_no_input(tmp_path, monkeypatch):
    monkeypatch.setenv("JACK_DEFAULT_SERVER", f"none-{os.getpid()}")
    monkeypatch.setenv("JACK_NO_START_SERVER", "1")
    monkeypatch.setenv("MIDO_BACKEND", JACK_BACKEND)
    midi, line = open_input()
    assert midi is None and line == NO_MIDI
    monkeypatch.setenv("MIDO_BACKEND", "mido.backends.portmidi")
    midi, line = open_input()
    assert midi is None and "rtmidi only" in line
    project = new_project(tmp_path / "intro")
    run = subprocess.run(
        [sys.executable, "-m", "sandbox", "midi", str(project.root)],
        capture_output=True,
        text=True,
        env={**os.environ, "MIDO_BACKEND": JACK_BACKEND},
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == [NO_MIDI, "mappings (midi/mappings.toml): none"]
    assert run.stderr == ""  # JACK's own complaints are kept off the console


def test_sandbox_midi_lists_and_monitors(jack, tmp_path):
    project = new_project(tmp_path / "intro")
    mapping = Mapping("earth.fraction", "testctl:knobs", 0, "cc", 7)
    project.midi.mkdir()
    project.midi_mappings.write_text(mappings_text("", [mapping]))
    knobs = controller()
    command = [sys.executable, "-m", "sandbox", "midi"]
    listed = subprocess.run(
        [*command, str(project.root)], capture_output=True, text=True, timeout=60
    )
    assert listed.returncode == 0, listed.stderr
    assert "  testctl:knobs" in listed.stdout.splitlines()
    assert "earth.fraction" in listed.stdout and "testctl:knobs ch1 CC 7" in listed.stdout
    log = tmp_path / "monitor.txt"
    with log.open("w") as out:
        monitor = subprocess.Popen(
            [*command, "monitor", str(project.root), "--seconds", "20"], stdout=out, text=True
        )
        assert until(lambda: "monitoring" in log.read_text(), 30)  # its ports are open by then
        knobs.send(mido.Message("control_change", control=7, value=64))
        knobs.send(mido.Message("pitchwheel", channel=2, pitch=0))
        assert until(lambda: "pitch bend" in log.read_text(), 10)
        monitor.terminate()
        monitor.wait(timeout=10)
    lines = log.read_text().splitlines()
    assert "testctl:knobs  ch1 CC 7 = 64  -> earth.fraction" in lines
    assert "testctl:knobs  ch3 pitch bend 8192" in lines
    knobs.close()


def test_a_bad_mapping_file_is_refused_at_its_line(tmp_path):
    project = new_project(tmp_path / "intro")
    project.midi.mkdir()
    text = mappings_text("", [Mapping("earth.fraction", "k", 0, "cc", 7)])
    project.midi_mappings.write_text(text.replace("channel = 1", "channel = 17"))
    run = subprocess.run(
        [sys.executable, "-m", "sandbox", "midi", str(project.root)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    line = next(i for i, t in enumerate(text.splitlines(), 1) if t.startswith("channel"))
    assert run.returncode == 2
    assert run.stderr.strip() == (
        f"error: {Path(project.midi_mappings)}:{line}: channel: expected a whole number 1..16, "
        "got 17"
    )
