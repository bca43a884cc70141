"""Clock-following playback, with a fake device that plays in whole buffers."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from sandbox.audio import playback
from sandbox.audio.playback import AudioPlayer, SilentBackend

RATE = 44100
FRAME = 1 / 60


class FakeTime:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class FakeDevice:
    """Plays at (1 + rate_error) x real time in whole buffers.

    A seek lands on the nearest buffer boundary; the reported position is the start of the buffer
    being played, so it lags the exact position by up to one buffer, as device positions do.
    """

    name = "fake"

    def __init__(self, now: FakeTime, buffer: int = 1024, rate_error: float = 0.0):
        self.now = now
        self.buffer_s = buffer / RATE
        self.rate_error = rate_error
        self.base = 0.0
        self.since: float | None = None
        self.seeks: list[float] = []
        self.closed = False

    def _exact(self) -> float:
        run = 0.0 if self.since is None else (self.now() - self.since) * (1 + self.rate_error)
        return self.base + run

    def play(self) -> None:
        if self.since is None:
            self.since = self.now()

    def pause(self) -> None:
        self.base = self._exact()
        self.since = None

    def seek(self, seconds: float) -> None:
        self.seeks.append(seconds)
        self.base = np.round(seconds / self.buffer_s) * self.buffer_s
        if self.since is not None:
            self.since = self.now()

    def position(self) -> float:
        return float(np.floor(self._exact() / self.buffer_s) * self.buffer_s)

    def close(self) -> None:
        self.closed = True

    @property
    def playing(self) -> bool:
        return self.since is not None


def make(seconds: float = 60.0, **device_kw) -> tuple[AudioPlayer, FakeDevice, FakeTime]:
    now = FakeTime()
    device = FakeDevice(now, **device_kw)
    pcm = np.zeros((int(seconds * RATE), 2), dtype=np.float32)
    return AudioPlayer(pcm, RATE, device, now=now), device, now


def run(player: AudioPlayer, now: FakeTime, clock: float, seconds: float, speed: float = 1.0):
    """Advance the app's clock and the wall clock together, one frame at a time; yield each."""
    for _ in range(round(seconds / FRAME)):
        now.now += FRAME
        clock += FRAME * speed
        player.update(clock, True, speed)
        yield clock


def test_starts_at_the_clock_position():
    player, device, _ = make()
    player.update(12.5, True, 1.0)
    assert device.playing
    assert abs(device.position() - 12.5) <= device.buffer_s


def test_seek_lands_within_one_buffer_of_the_target():
    player, device, now = make()
    player.update(0.0, True, 1.0)
    for _ in run(player, now, 0.0, 1.0):
        pass
    for target in (30.0, 5.2, 47.77):  # forwards, backwards, off a buffer boundary
        now.now += FRAME
        player.update(target, True, 1.0)
        assert device.seeks[-1] == target
        assert abs(device.position() - target) <= device.buffer_s
        for clock in run(player, now, target, 0.5):
            assert abs(device.position() - clock) <= device.buffer_s + player.tolerance


@pytest.mark.parametrize("buffer", [256, 512, 1024])
def test_steady_playback_does_not_resync(buffer):
    player, device, now = make(buffer=buffer)
    player.update(0.0, True, 1.0)
    for _ in run(player, now, 0.0, 20.0):
        pass
    assert len(device.seeks) == 1  # only the start


def test_drift_is_corrected_past_the_tolerance():
    player, device, now = make(rate_error=0.01)  # the device runs 1 % fast
    player.update(0.0, True, 1.0)
    worst = 0.0
    for clock in run(player, now, 0.0, 10.0):
        worst = max(worst, abs(device.position() - clock))
    # 10 s at 1 % is 100 ms of drift; corrections keep it near 20 ms, never 100.
    assert 3 <= len(device.seeks) - 1 <= 10
    assert worst <= player.tolerance + 2 * device.buffer_s + 0.01


def test_pause_speed_and_end_pause_the_stream():
    player, device, now = make(seconds=10.0)
    player.update(1.0, True, 1.0)
    assert device.playing
    now.now += FRAME
    player.update(1.0 + FRAME, False, 1.0)
    assert not device.playing
    held = device.position()
    now.now += 5.0
    player.update(1.0 + FRAME, False, 1.0)
    assert device.position() == held
    now.now += FRAME
    player.update(4.0, True, 2.0)  # fast-forward: audio is silent
    assert not device.playing
    now.now += FRAME
    player.update(4.0, True, 1.0)  # back to normal: starts at the clock, not where it paused
    assert device.playing and abs(device.position() - 4.0) <= device.buffer_s
    now.now += FRAME
    player.update(10.5, True, 1.0)  # past the end of the song
    assert not device.playing
    player.close()
    assert device.closed


def test_silent_fallback_reports_once_and_keeps_tracking(monkeypatch):
    now = FakeTime()
    monkeypatch.setattr(
        playback, "open_backend", lambda pcm, rate: (SilentBackend(now), "audio: no device")
    )
    player = AudioPlayer(np.zeros((RATE * 5, 2), np.float32), RATE, now=now)
    assert player.silent
    assert player.update(0.0, True, 1.0) == "audio: no device"
    messages = [player.update(clock, True, 1.0) for clock in run(player, now, 0.0, 1.0)]
    assert player.message == "audio: no device"
    assert all(m is None for m in messages)
    assert player.position == pytest.approx(1.0, abs=0.02)
    now.now += FRAME
    player.update(3.0, True, 1.0)
    assert player.position == pytest.approx(3.0)


def test_silent_backend_tracks_time():
    now = FakeTime()
    b = SilentBackend(now)
    b.seek(2.0)
    assert b.position() == 2.0
    b.play()
    now.now += 1.5
    assert b.position() == pytest.approx(3.5)
    b.pause()
    now.now += 1.0
    assert b.position() == pytest.approx(3.5)
    b.seek(1.0)
    b.play()
    now.now += 0.25
    assert b.position() == pytest.approx(1.25)


def test_open_backend_without_a_sound_card_is_silent_and_does_not_crash():
    # A subprocess, because opening pyglet's audio sets pyglet options for the whole process.
    code = (
        "import numpy as np\n"
        "from sandbox.audio.playback import AudioPlayer\n"
        "p = AudioPlayer(np.zeros((4410, 2), np.float32), 44100)\n"
        "print(p.backend.name, '|', p.update(0.0, True, 1.0), '|', p.update(0.02, True, 1.0))\n"
        "p.close()\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    ).stdout.strip()
    name, first, second = (part.strip() for part in out.split("|"))
    if name == "silent":  # the usual case on CI and on these machines
        assert first.startswith("audio:") and "silent" in first
    else:
        assert first == "None"
    assert second == "None"
