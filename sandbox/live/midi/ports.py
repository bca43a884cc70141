"""MIDI input ports through mido's rtmidi backend: every input port and a virtual one.

Which MIDI system: `MIDO_BACKEND` when set (`mido.backends.rtmidi/UNIX_JACK`, say); else on
Linux the ALSA sequencer, and without one (no /dev/snd/seq) a running JACK server; elsewhere
rtmidi's own choice (CoreMIDI, Windows MM). mido resolves the name and its API; with no MIDI
system, `open_input` returns one line to print and nothing else happens.

Threads: each port is a python-rtmidi `MidiIn` with no Python callback, so rtmidi's own thread
(JACK's process thread, ALSA's reader) only puts the bytes in rtmidi's C++ queue and never
waits for the GIL — a Python callback would, for as long as a frame holds it in GL, and under
JACK a process thread that misses its cycle loses that cycle's events. The window drains the
queues once a frame on the GL thread (`drain`). rtmidi drops clock and active sensing before
they are queued. A scanner thread lists the ports every `rescan_s` and opens those that
appeared (and closes those that went), so a controller plugged in later is read within a
second. Ports are known by name (`sandbox.files.midi_map.port_key`: no ALSA client:port numbers).
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from typing import Any

import mido
import rtmidi

from sandbox.core.quiet import quiet_stderr
from sandbox.files.midi_map import port_key

VIRTUAL_PORT = "intro-sandbox"
CLIENT_NAME = "intro-sandbox"
RESCAN_S = 0.5
QUEUE_LIMIT = 1 << 16  # messages rtmidi keeps per port between two frames (a flood at 1 fps)
ALSA = "mido.backends.rtmidi/LINUX_ALSA"
JACK = "mido.backends.rtmidi/UNIX_JACK"
NO_MIDI = "MIDI: no MIDI system (no ALSA sequencer, no JACK server running): controllers are off"


def _rtapi(backend: mido.Backend) -> int:
    """python-rtmidi's API number for a mido rtmidi backend (`.../UNIX_JACK` → API_UNIX_JACK)."""
    if backend.api is None:
        return rtmidi.API_UNSPECIFIED
    return int(getattr(rtmidi, f"API_{backend.api}"))


def _client(api: int, name: str = CLIENT_NAME) -> Any:
    return rtmidi.MidiIn(api, name, QUEUE_LIMIT)


def choose_backend(environ: dict[str, str] | None = None) -> mido.Backend | None:
    """The MIDI system to read from (see the module's text); None when there is none.
    A `MIDO_BACKEND` that is not mido's rtmidi backend is refused (ValueError)."""
    env = os.environ if environ is None else environ
    named = env.get("MIDO_BACKEND")
    if named:
        if not named.startswith("mido.backends.rtmidi"):
            raise ValueError(f"MIDO_BACKEND={named}: the sandbox reads MIDI through rtmidi only")
        candidates = [named]
    elif sys.platform.startswith("linux"):
        candidates = [ALSA, JACK]
    else:
        candidates = ["mido.backends.rtmidi"]
    for name in candidates:
        try:
            backend = mido.Backend(name, load=True)
            with quiet_stderr():  # listing the ports opens a client of the MIDI system
                probe = _client(_rtapi(backend), f"{CLIENT_NAME}-probe")
                probe.get_ports()
                probe.delete()
        except Exception:  # rtmidi's SystemError (no sequencer, no server), an unknown API
            continue
        return backend
    return None


class MidiInput:
    """The open input ports; `drain` takes what arrived on each since the last call."""

    def __init__(self, backend: mido.Backend, virtual: str | None = VIRTUAL_PORT,
                 rescan_s: float = RESCAN_S):  # fmt: skip
        self.backend = backend
        self.api = backend.api or ""
        self._rtapi = _rtapi(backend)
        self.virtual_name = virtual
        self.rescan_s = rescan_s
        self.virtual: Any = None
        self.errors: list[str] = []
        self.opened: dict[str, float] = {}  # mapping name -> monotonic time it was last opened
        self._ports: dict[str, tuple[str, Any]] = {}  # system name -> (mapping name, MidiIn)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lister: Any = None  # one client kept for listing, not one per scan

    def start(self) -> None:
        """Open the virtual port and every port there is now; scan for more from now on."""
        if self.virtual_name and self.api != "WINDOWS_MM":  # Windows has no virtual ports
            try:
                port = self._new()
                port.open_virtual_port(self.virtual_name)
                self.virtual = port
            except Exception as exc:
                self.errors.append(f"MIDI: no virtual port {self.virtual_name}: {exc}")
        self._lister = _client(self._rtapi, f"{CLIENT_NAME}-scan")  # after: JACK names are unique
        self.rescan()
        self._thread = threading.Thread(target=self._scan, name="midi-ports", daemon=True)
        self._thread.start()

    def _new(self) -> Any:
        port = _client(self._rtapi)
        port.ignore_types(sysex=True, timing=True, active_sense=True)
        return port

    def _scan(self) -> None:
        while not self._stop.wait(self.rescan_s):
            self.rescan()

    def rescan(self) -> None:
        """Open the ports that appeared, close those that went (on the scanner's thread)."""
        try:
            names = self._lister.get_ports()
        except Exception as exc:
            self.errors.append(f"MIDI: cannot list the ports: {exc}")
            return
        with self._lock:
            for name in [n for n in self._ports if n not in names]:
                _close(self._ports.pop(name)[1])
            for index, name in enumerate(names):
                if name in self._ports:
                    continue
                key = port_key(name, self.api)
                try:
                    port = self._new()
                    port.open_port(index, f"{CLIENT_NAME} in")
                except Exception as exc:
                    self.errors.append(f"MIDI: cannot open {name}: {exc}")
                    continue
                self._ports[name] = (key, port)
                self.opened[key] = time.monotonic()

    def port_names(self) -> list[str]:
        """The ports open now, by the names mappings use (the virtual one first)."""
        with self._lock:
            names = sorted(key for key, _ in self._ports.values())
        return [self.virtual_name, *names] if self.virtual is not None else names

    def drain(self) -> list[tuple[str, list[int]]]:
        """(port name, message bytes) of everything queued since the last call, port by port,
        oldest first in each (the GL thread's side)."""
        with self._lock:
            ports = list(self._ports.values())
        if self.virtual is not None:
            ports.insert(0, (self.virtual_name, self.virtual))
        out = []
        for key, port in ports:
            while (event := port.get_message()) is not None:
                out.append((key, event[0]))
        return out

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        with self._lock:
            for _, port in self._ports.values():
                _close(port)
            self._ports.clear()
        if self.virtual is not None:
            _close(self.virtual)
            self.virtual = None
        if self._lister is not None:
            _close(self._lister)


def _close(port: Any) -> None:
    with contextlib.suppress(Exception):  # a port whose device went may fail to close
        port.close_port()
        port.delete()


def open_input(environ: dict[str, str] | None = None) -> tuple[MidiInput | None, str]:
    """Start reading MIDI: the input (None without a MIDI system) and a line for the console."""
    try:
        backend = choose_backend(environ)
    except ValueError as exc:
        return None, f"MIDI: {exc}"
    if backend is None:
        return None, NO_MIDI
    midi = MidiInput(backend)
    midi.start()
    where = f" and the virtual port {VIRTUAL_PORT}" if midi.virtual is not None else ""
    ports = len(midi.port_names()) - (midi.virtual is not None)
    return midi, f"MIDI ({midi.api or backend.name}): {ports} input port(s){where}"
