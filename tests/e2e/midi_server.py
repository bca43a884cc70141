"""A private JACK server for MIDI tests and benchmarks, and a controller that plays into it.

python-rtmidi's Linux wheel speaks JACK, and Debian's jackd2 runs a dummy server with no sound
card (these machines have no ALSA sequencer). Each run gets a server name of its own, so runs
in parallel never hear each other; clients find it through JACK_DEFAULT_SERVER.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

JACK_BACKEND = "mido.backends.rtmidi/UNIX_JACK"


@contextlib.contextmanager
def jack_server(log: Path) -> Iterator[dict[str, str]]:
    """Start `jackd --no-realtime -d dummy` under a new name; yields the environment a client
    needs (JACK_DEFAULT_SERVER, MIDO_BACKEND). Raises RuntimeError when it cannot start."""
    if shutil.which("jackd") is None or shutil.which("jack_lsp") is None:
        raise RuntimeError("MIDI tests need jackd and jack_lsp (apt: jackd2)")
    name = f"sandbox-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    env = {"JACK_DEFAULT_SERVER": name, "MIDO_BACKEND": JACK_BACKEND, "JACK_NO_START_SERVER": "1"}
    full = {**os.environ, **env, "JACK_NO_AUDIO_RESERVATION": "1"}
    with log.open("wb") as out:
        server = subprocess.Popen(
            ["jackd", "-n", name, "--no-realtime", "-d", "dummy", "-r", "48000"],
            env=full,
            stdout=out,
            stderr=subprocess.STDOUT,
        )
    try:
        deadline = time.monotonic() + 20.0
        while subprocess.run(["jack_lsp"], env=full, capture_output=True).returncode != 0:
            if server.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"jackd did not start:\n{log.read_text()[-2000:]}")
            time.sleep(0.1)
        yield env
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
