"""Silencing what C libraries print to file descriptor 2 (ALSA, JACK, miniaudio's backends
report every failed probe there; the caller says what matters in one line of its own)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator


@contextlib.contextmanager
def quiet_stderr() -> Iterator[None]:
    """Descriptor 2 goes to /dev/null for the block (left as it is where it cannot be saved)."""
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
