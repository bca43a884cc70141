"""MIDI input ports through mido on python-rtmidi: every input port and a virtual one.

Which MIDI system: `MIDO_BACKEND` when set (e.g. `mido.backends.rtmidi/UNIX_JACK`); else on
Linux the ALSA sequencer, and without one (no /dev/snd/seq) a running JACK server; elsewhere
rtmidi's own choice (CoreMIDI, Windows MM). With none, `start` returns one line to print and
nothing else happens.

Threads: rtmidi calls each port's callback on its own thread; the callback only appends
(port name, message) to a deque, which the window drains once a frame on the GL thread. A
scanner thread lists the ports every `rescan_s` and opens those that appeared (and closes those
that went), so a controller plugged in later is read within a second. Ports are known by name
(`sandbox.midi_map.port_key`: ALSA's client:port numbers are not part of it).
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from collections import deque
from collections.abc import Iterator
from typing import Any

import mido

from sandbox.midi_map import port_key

VIRTUAL_PORT = "intro-sandbox"
RESCAN_S = 0.5
IGNORED = frozenset(("clock", "active_sensing"))  # many a message a second, meaning nothing here
QUEUE_LIMIT = 100_000  # messages kept when the frames stop draining (oldest dropped)
ALSA = "mido.backends.rtmidi/LINUX_ALSA"
JACK = "mido.backends.rtmidi/UNIX_JACK"
NO_MIDI = "MIDI: no MIDI system (no ALSA sequencer, no JACK server running): controllers are off"


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """ALSA's and JACK's C libraries print their failures to fd 2; a failed probe is not news."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _works(backend: mido.Backend) -> bool:
    """Whether the backend reaches its MIDI system (listing the ports opens a client)."""
    try:
        with _quiet_stderr():
            backend.get_input_names()
    except Exception:  # rtmidi raises its own SystemError, ImportError without the library...
        return False
    return True


def choose_backend(environ: dict[str, str] | None = None) -> mido.Backend | None:
    """The MIDI system to read from (see the module's text); None when there is none."""
    env = os.environ if environ is None else environ
    named = env.get("MIDO_BACKEND")
    if named:
        candidates = [named]
    elif sys.platform.startswith("linux"):
        candidates = [ALSA, JACK]
    else:
        candidates = ["mido.backends.rtmidi"]
    for name in candidates:
        try:
            backend = mido.Backend(name, load=True)
        except Exception:  # an unknown or uncompiled API, no python-rtmidi
            continue
        if _works(backend):
            return backend
    return None


def backend_api(backend: mido.Backend) -> str:
    """`UNIX_JACK`, `LINUX_ALSA`, ... (empty when the name does not say)."""
    return backend.api or ""


class MidiInput:
    """The open input ports and the queue their messages go into."""

    def __init__(self, backend: mido.Backend, virtual: str | None = VIRTUAL_PORT,
                 rescan_s: float = RESCAN_S):  # fmt: skip
        self.backend = backend
        self.api = backend_api(backend)
        self.virtual_name = virtual
        self.rescan_s = rescan_s
        self.queue: deque[tuple[str, Any]] = deque(maxlen=QUEUE_LIMIT)
        self.virtual: Any = None
        self.errors: list[str] = []
        self._ports: dict[str, Any] = {}  # system name -> open mido port
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lister = _lister(self.api)

    def start(self) -> None:
        """Open the virtual port and every port there is now; scan for more from now on."""
        if self.virtual_name and self.api != "WINDOWS_MM":  # Windows has no virtual ports
            try:
                self.virtual = self.backend.open_input(
                    self.virtual_name, virtual=True, callback=self._callback(self.virtual_name)
                )
            except Exception as exc:
                self.errors.append(f"MIDI: no virtual port {self.virtual_name}: {exc}")
        self.rescan()
        self._thread = threading.Thread(target=self._scan, name="midi-ports", daemon=True)
        self._thread.start()

    def _callback(self, name: str) -> Any:
        queue = self.queue

        def received(message: Any) -> None:  # on rtmidi's thread: queue, nothing more
            if message.type not in IGNORED:
                queue.append((name, message))

        return received

    def _scan(self) -> None:
        while not self._stop.wait(self.rescan_s):
            self.rescan()

    def rescan(self) -> None:
        """Open the ports that appeared, close those that went (on the scanner's thread)."""
        try:
            names = set(self._lister() if self._lister else self.backend.get_input_names())
        except Exception as exc:
            self.errors.append(f"MIDI: cannot list the ports: {exc}")
            return
        with self._lock:
            gone = [n for n in self._ports if n not in names]
            for name in gone:
                self._close_port(self._ports.pop(name))
            for name in sorted(names - set(self._ports)):
                key = port_key(name, self.api)
                try:
                    port = self.backend.open_input(name, callback=self._callback(key))
                except Exception as exc:
                    self.errors.append(f"MIDI: cannot open {name}: {exc}")
                    continue
                self._ports[name] = port

    def port_names(self) -> list[str]:
        """The ports open now, by the names mappings use (the virtual one first)."""
        with self._lock:
            names = sorted(port_key(n, self.api) for n in self._ports)
        return [self.virtual_name, *names] if self.virtual is not None else names

    def drain(self) -> list[tuple[str, Any]]:
        """Every message queued since the last call, oldest first (the GL thread's side)."""
        out = []
        queue = self.queue
        while queue:
            out.append(queue.popleft())
        return out

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        with self._lock:
            for port in self._ports.values():
                self._close_port(port)
            self._ports.clear()
        if self.virtual is not None:
            self._close_port(self.virtual)
            self.virtual = None

    @staticmethod
    def _close_port(port: Any) -> None:
        with contextlib.suppress(Exception):  # a port whose device went may fail to close
            port.close()


def _lister(api: str) -> Any:
    """One rtmidi client kept for listing ports: mido's `get_input_names` opens (and closes)
    two clients of the MIDI system on each call, which every scan would repeat."""
    try:
        import rtmidi

        client = rtmidi.MidiIn(getattr(rtmidi, f"API_{api}"), name="intro-sandbox-scan")
    except Exception:  # not rtmidi (MIDO_BACKEND may name another library): mido lists them
        return None
    return client.get_ports


def open_input(environ: dict[str, str] | None = None) -> tuple[MidiInput | None, str]:
    """Start reading MIDI: the input (None without a MIDI system) and a line for the console."""
    backend = choose_backend(environ)
    if backend is None:
        return None, NO_MIDI
    midi = MidiInput(backend)
    midi.start()
    where = f" and the virtual port {VIRTUAL_PORT}" if midi.virtual is not None else ""
    ports = len(midi.port_names()) - (midi.virtual is not None)
    return midi, f"MIDI ({midi.api or backend.name}): {ports} input port(s){where}"
