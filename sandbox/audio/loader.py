"""The window's soundtrack, synthesised in the background while it plays: the project's MIDI
rendered block by block by a child process (`sandbox.audio.stream`) into a file that the sound
output plays as it fills, from the playhead on; its progress, the blocks ready and the outcome
readable from the frame loop at any time.

`sandbox play` runs its clock at once and holds it only where the music due next is not there
yet (`ready_until`); `sandbox live` never holds and says when the music is all there. A seek asks
the child for the block under the new playhead first (`want`).
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

from sandbox.audio.midi import Song, load_midi
from sandbox.audio.playback import PcmFile, empty_pcm_file
from sandbox.audio.synth import SynthSettings, block_frames, render_length
from sandbox.core.errors import SandboxError

OFF, NONE, SYNTHESISING, READY, FAILED = "off", "none", "synthesising", "ready", "failed"


class MusicLoader:
    """`state`: off (sound disabled), none (the project has no music), synthesising, ready (all
    of it is in the file) or failed (`message` says why); `progress`: the fraction done."""

    def __init__(self, midi: Path, cache: Path, enabled: bool = True):
        self.midi = midi
        self.cache = cache
        self.enabled = enabled
        self.state = OFF if not enabled else NONE
        self.progress = 0.0
        self.message = ""
        self.seconds = 0.0  # how long the last synthesis took (0 from the cache, about)
        self.settings = SynthSettings()
        # Until when the song is silence (its first note): every render is zeros before it, so
        # a player may run its clock there before any block is ready.
        self.silent_until_s = 0.0
        self.pcm: PcmFile | None = None  # the file the music is being written to
        self._fresh: PcmFile | None = None  # a new file for the player, not yet taken
        self._finished = False  # a synthesis finished, not yet told
        self._opened = False  # the child holds the file open
        self._ready = np.zeros(0, dtype=bool)  # per block
        self.arrived: list[int] = []  # the blocks in the order they came
        self._block = block_frames(self.settings)
        self._asked = -1  # the block last asked for first
        self._child: subprocess.Popen[str] | None = None
        self._runs = 0  # a newer start makes an older thread's news stale

    def start(self, from_s: float = 0.0) -> None:
        """(Re)synthesise the music from `from_s` on; nothing when disabled or without a file."""
        if not self.enabled:
            return
        self.close()
        if not self.midi.exists():
            self.state = NONE
            return
        self._runs += 1
        self.state, self.progress, self.message = SYNTHESISING, 0.0, ""
        try:  # parsing takes milliseconds; the child reports a broken file
            song: Song | None = load_midi(self.midi)
        except SandboxError:
            song = None
        self.silent_until_s = song.first_note_s if song is not None else 0.0
        frames = render_length(song, self.settings) if song is not None else 0
        self.pcm = self._fresh = empty_pcm_file(frames)
        self._ready = np.zeros(-(-frames // self._block), dtype=bool)
        self.arrived = []
        self._opened = False
        start = self._frame(from_s)
        self._asked = start // self._block
        paths = (self.midi, self.cache, self.pcm.path)
        self._child = subprocess.Popen(
            [sys.executable, "-m", "sandbox.audio.stream", *map(str, paths), str(start)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,  # its stderr is ours: a failure shows its traceback on the terminal
        )
        threading.Thread(target=self._follow, args=(self._runs, self._child), daemon=True).start()

    @property
    def block_s(self) -> float:
        """Seconds of one block of the synthesis."""
        return self._block / self.settings.rate

    @property
    def pending(self) -> bool:
        """Is the music on its way (so a player waiting for it should keep waiting)?"""
        return self.state == SYNTHESISING

    def take(self) -> PcmFile | None:
        """The file of a newly started synthesis, once, as soon as the child holds it open
        (play it: it fills as it plays; the player may remove its name, see `forget_name`)."""
        if not self._opened:
            return None
        fresh, self._fresh = self._fresh, None
        return fresh

    def forget_name(self) -> None:
        """Remove the file's name, where no player will map it: the child writes on into it,
        and nothing is left behind if the app is killed."""
        if self.pcm is not None and self._opened:
            with contextlib.suppress(OSError):  # Windows keeps an open file's name
                self.pcm.path.unlink(missing_ok=True)

    def take_finished(self) -> bool:
        """True once after a synthesis has put the whole song in the file."""
        finished, self._finished = self._finished, False
        return finished

    def ready_until(self, seconds: float) -> float:
        """Up to where (seconds) the music from `seconds` on is in the file (the silence before
        the first note always is): `seconds` itself when what is due there is not; infinity
        when all the rest of the song is, or when nothing is being synthesised."""
        if self.state != SYNTHESISING:
            return float("inf")
        frame = max(self._frame(seconds), self._frame(self.silent_until_s))
        first = block = frame // self._block
        while block < len(self._ready) and self._ready[block]:
            block += 1
        if block >= len(self._ready):
            return float("inf")
        return max(seconds, (block * self._block if block > first else frame) / self.settings.rate)

    def want(self, seconds: float) -> None:
        """The playhead is at `seconds`: where that block is not ready, ask for it first."""
        if self.state != SYNTHESISING or self._child is None or self.pcm is None:
            return
        frame = max(self._frame(seconds), self._frame(self.silent_until_s))
        block = frame // self._block
        if block >= len(self._ready) or self._ready[block] or block == self._asked:
            return
        self._asked = block
        with contextlib.suppress(OSError, ValueError):  # it has finished or gone: nothing to ask
            self._child.stdin.write(f"from {frame}\n")  # type: ignore[union-attr]
            self._child.stdin.flush()  # type: ignore[union-attr]

    def close(self) -> None:
        """Stop a synthesis under way and remove its file (the player reading it closes first)."""
        self._runs += 1
        if self._child is not None:
            with contextlib.suppress(OSError):
                self._child.kill()
            self._child.wait()
            with contextlib.suppress(OSError):
                self._child.stdin.close()  # type: ignore[union-attr]
            self._child = None
        if self.pcm is not None:
            self.pcm.path.unlink(missing_ok=True)
            self.pcm = self._fresh = None
        if self.state == SYNTHESISING:
            self.state = NONE

    def _frame(self, seconds: float) -> int:
        return max(0, round(seconds * self.settings.rate))

    def _follow(self, run: int, child: subprocess.Popen[str]) -> None:
        """The child's lines, as they come; its end."""
        started = time.monotonic()
        error = ""
        assert child.stdout is not None
        for line in child.stdout:
            word, _, value = line.strip().partition(" ")
            if run != self._runs:
                continue
            if word == "opened":
                self._opened = True
            elif word == "ready" and value.isdigit() and int(value) < len(self._ready):
                self._ready[int(value)] = True
                self.arrived.append(int(value))
            elif word == "progress":
                with contextlib.suppress(ValueError):
                    self.progress = float(value)
            elif word == "error":
                error = value
        status = child.wait()
        if run != self._runs:
            return
        if error or status != 0 or not self._ready.all():
            self.state = FAILED
            self.message = error or f"the synthesis stopped (status {status})"
            return
        self.seconds = time.monotonic() - started
        self.progress = 1.0
        self.state = READY
        self._finished = True
