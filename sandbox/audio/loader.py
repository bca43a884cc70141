"""The window's soundtrack, made ready in the background: the project's MIDI synthesised in a
child process (`render_cached_in_child`) on a thread, its progress and outcome readable from the
frame loop at any time.

`sandbox play` runs its clock over the song's silent lead-in at once and waits for the music
only where it is due (`silent_until_s`); `sandbox live` starts at once and says when the music
is ready.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

from sandbox.audio.midi import load_midi
from sandbox.audio.synth import Rendered, render_cached_in_child
from sandbox.core.errors import SandboxError

OFF, NONE, SYNTHESISING, READY, FAILED = "off", "none", "synthesising", "ready", "failed"


class MusicLoader:
    """`state`: off (sound disabled), none (the project has no music), synthesising, ready or
    failed (`message` says why); `progress`: the fraction done of the synthesis under way."""

    def __init__(self, midi: Path, cache: Path, enabled: bool = True):
        self.midi = midi
        self.cache = cache
        self.enabled = enabled
        self.state = OFF if not enabled else NONE
        self.progress = 0.0
        self.message = ""
        self.seconds = 0.0  # how long the last synthesis took (0 from the cache, about)
        # Until when the song is silence (its first note): every render is zeros before it, so
        # a player may run its clock there before the render is ready.
        self.silent_until_s = 0.0
        self._rendered: Rendered | None = None
        self._runs = 0  # a newer start makes an older thread's result stale

    def start(self) -> None:
        """(Re)synthesise the music on a thread; nothing when disabled or without a file."""
        if not self.enabled:
            return
        if not self.midi.exists():
            self.state = NONE
            return
        self._runs += 1
        self.state, self.progress, self.message = SYNTHESISING, 0.0, ""
        try:  # parsing takes milliseconds; the child reports a broken file
            self.silent_until_s = load_midi(self.midi).first_note_s
        except SandboxError:
            self.silent_until_s = 0.0
        threading.Thread(target=self._run, args=(self._runs,), daemon=True).start()

    @property
    def pending(self) -> bool:
        """Is the music on its way (so a player waiting for it should keep waiting)?"""
        return self.state == SYNTHESISING or self._rendered is not None

    def take(self) -> Rendered | None:
        """The newly finished render, once; None when there is none new."""
        rendered, self._rendered = self._rendered, None
        return rendered

    def _run(self, run: int) -> None:
        started = time.monotonic()

        def told(fraction: float) -> None:
            if run == self._runs:
                self.progress = fraction

        try:
            rendered = render_cached_in_child(self.midi, self.cache, told)
        except SandboxError as exc:
            if run == self._runs:
                self.state, self.message = FAILED, str(exc)
            return
        if run == self._runs:
            self.seconds = time.monotonic() - started
            self.progress = 1.0
            self._rendered = rendered
            self.state = READY
