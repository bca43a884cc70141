"""Clock-following playback, with a fake device that plays in whole buffers; the output
process's stream logic (where a buffer is read from) and its failure reports, without a device."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

from sandbox.audio import output_process, playback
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
        self.loops: list[tuple[float, float] | None] = []
        self.fails: str | None = None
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

    def set_loop(self, region: tuple[float, float] | None) -> None:
        self.loops.append(region)

    def failure(self) -> str | None:
        failure, self.fails = self.fails, None
        return failure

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


def test_the_loop_region_is_passed_on_once_per_change():
    player, device, now = make()
    player.update(1.0, True, 1.0)
    for region in [(0.0, 4.0), (0.0, 4.0), None, None, (2.0, 3.0)]:
        now.now += FRAME
        player.update(1.0, True, 1.0, region)
    assert device.loops == [(0.0, 4.0), None, (2.0, 3.0)]


def test_an_output_that_fails_later_falls_back_to_silence_once():
    player, device, now = make()
    player.update(2.0, True, 1.0)
    device.fails = "audio: no sound device found, playing silently"
    now.now += FRAME
    assert player.update(2.0 + FRAME, True, 1.0) == device.fails or player.message
    assert player.silent and device.closed
    assert player.position == pytest.approx(2.0 + FRAME)  # restarted at the clock
    messages = [player.update(clock, True, 1.0) for clock in run(player, now, 2.0 + FRAME, 1.0)]
    assert all(m is None for m in messages)
    assert player.position == pytest.approx(3.0 + FRAME, abs=0.02)


def _no_device_env() -> dict[str, str]:
    """No sound server to be found, whatever runs on this machine (no card on CI anyway)."""
    return {
        **os.environ,
        "PULSE_SERVER": "unix:/nonexistent/pulse",
        "XDG_RUNTIME_DIR": "/nonexistent",
    }


def test_no_sound_device_is_reported_once_and_plays_silently():
    # A subprocess: the environment that hides any sound server is the process's own.
    code = (
        "import time, numpy as np\n"
        "from sandbox.audio.playback import AudioPlayer\n"
        "p = AudioPlayer(np.zeros((4410, 2), np.float32), 44100)\n"
        "print(p.backend.name)\n"
        "messages, end = [], time.monotonic() + 20\n"
        "while not p.silent and time.monotonic() < end:\n"
        "    messages.append(p.update(0.01, True, 1.0)); time.sleep(0.02)\n"
        "messages += [p.update(0.05, True, 1.0) for _ in range(3)]\n"
        "print(p.backend.name, [m for m in messages if m])\n"
        "p.close()\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
        env=_no_device_env(),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    first, last = result.stdout.strip().splitlines()
    assert first == "miniaudio"  # the output process was started, and found no device
    assert last.startswith("silent ['audio: no sound device found (miniaudio: ")
    assert "libpulse0" in last and last.endswith("playing silently']")
    assert "ALSA lib" not in result.stderr  # ALSA's screenful is summed up in that one line


def test_without_the_miniaudio_package_the_message_says_what_to_install(monkeypatch):
    monkeypatch.setattr(playback.importlib.util, "find_spec", lambda name: None)
    backend, message = playback.open_backend(np.zeros((10, 2), np.float32), RATE)
    assert isinstance(backend, SilentBackend)
    assert (
        message
        == "audio: the miniaudio package is missing (`pip install miniaudio`), playing silently"
    )


@pytest.mark.parametrize(
    ("script", "expected"),
    [
        ("print('error missing: No module named miniaudio')", "`pip install miniaudio`"),
        ("import sys; sys.exit(3)", "the sound output stopped (status 3)"),
    ],
)
def test_the_output_process_failures_become_one_line(monkeypatch, tmp_path, script, expected):
    fake = tmp_path / "output_process.py"
    fake.write_text(script + "\n")
    monkeypatch.setattr(playback, "OUTPUT_PROCESS", fake)
    backend = playback.ProcessBackend(np.zeros((100, 2), np.float32), RATE)
    backend.play()
    deadline = time.monotonic() + 20
    failure = None
    while failure is None and time.monotonic() < deadline:
        failure = backend.failure()
        time.sleep(0.01)
    assert failure is not None and expected in failure and failure.endswith("playing silently")
    assert backend.failure() is None  # once
    backend.close()
    assert not list(tmp_path.glob("sandbox-pcm-*"))


def test_the_output_process_plays_its_file_as_it_fills(monkeypatch, tmp_path):
    """The synthesis writes blocks into the file while it plays: each buffer reads what is there
    when it is played (silence where nothing is yet)."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    pcm = playback.empty_pcm_file(RATE, 2)
    assert pcm.path.parent == tmp_path and pcm.path.stat().st_size == RATE * 4
    mapped = output_process.map_pcm(str(pcm.path), 2)
    assert mapped.shape == (RATE, 2) and not mapped.any()
    stream = output_process.Stream(mapped, RATE, output_process.HeardClock(RATE))
    stream.command("play 0.0 100.0")
    stream.render(441, 99.99)  # the pre-fill
    assert not stream.render(441, 100.0).any()
    block = np.full((RATE // 2, 2), 0.5, np.float32)
    with open(pcm.path, "r+b") as out:  # as sandbox.audio.stream writes a block
        out.seek(RATE // 4 * 4)
        out.write(playback.to_int16(block).tobytes())
    assert not stream.render(441, 100.01).any()  # frames 441.. of the file: before the block
    stream.command("play 0.3 100.02")  # a seek into the block
    assert (stream.render(441, 100.02) == 16383).all()
    assert not output_process.map_pcm(str(playback.empty_pcm_file(0).path), 2).size


# -- the output process's stream: what each device buffer is read from --------------------------


class Requests:
    """A device asking for `frames` every frames/RATE seconds, some requests late."""

    def __init__(self, stream: output_process.Stream, frames: int = 441, start: float = 50.0):
        self.stream, self.frames, self.now = stream, frames, start

    def next(self, late: float = 0.0) -> np.ndarray:
        out = self.stream.render(self.frames, self.now + late)
        self.now += self.frames / RATE
        return out


def ramp_stream(seconds: float = 10.0) -> output_process.Stream:
    """PCM whose left sample is its frame index (mod 2**15): a buffer says where it is from."""
    frames = int(seconds * RATE)
    left = (np.arange(frames) % 32768).astype("<i2")
    pcm = np.stack([left, -left], axis=1)
    return output_process.Stream(pcm, RATE, output_process.HeardClock(RATE))


def frame_of(buffer: np.ndarray) -> int:
    return int(buffer[0, 0])


def test_stream_is_silent_until_told_to_play_and_after_pause():
    stream = ramp_stream()
    device = Requests(stream)
    device.next()  # the pre-fill
    assert not device.next().any()
    stream.command(f"play 2.0 {device.now!r}")
    assert frame_of(device.next()) == 2 * RATE % 32768
    stream.command("pause")
    assert not device.next().any()


def test_stream_plays_continuously_through_late_requests():
    stream = ramp_stream()
    device = Requests(stream)
    device.next()
    stream.command(f"play 1.0 {device.now!r}")
    buffers = [device.next(late=0.004 * (i % 3)) for i in range(200)]
    starts = [frame_of(b) for b in buffers]
    assert starts[0] == RATE % 32768
    assert np.all(np.diff(starts) % 32768 == 441)  # every buffer follows the last: no jump


def test_stream_seeks_at_the_next_buffer_and_ignores_a_resend_of_where_it_is():
    stream = ramp_stream()
    device = Requests(stream)
    device.next()
    stream.command(f"play 0.5 {device.now!r}")
    device.next()
    stream.command(f"play 4.0 {device.now!r}")  # a seek
    assert frame_of(device.next()) == 4 * RATE % 32768
    expected = 4 * RATE + 441
    stream.command(
        f"play {4.0 + 441 / RATE + 0.001!r} {device.now!r}"
    )  # 1 ms off: the app's resync
    assert frame_of(device.next()) == expected % 32768


def test_stream_wraps_inside_a_buffer_at_the_loop_end():
    stream = ramp_stream()
    device = Requests(stream)
    device.next()
    stream.command("loop 1.0 1.05")  # 2205 frames, not a whole number of buffers
    stream.command(f"play 1.0 {device.now!r}")
    left = np.concatenate([device.next()[:, 0] for _ in range(12)]).astype(np.int64)
    expected = RATE + np.arange(len(left)) % 2205
    assert np.array_equal(left, expected % 32768)
    stream.command("loop -")
    assert frame_of(device.next()) == (RATE + len(left) % 2205) % 32768


def test_stream_is_silent_outside_the_pcm():
    stream = ramp_stream(seconds=1.0)
    device = Requests(stream)
    device.next()
    stream.command(f"play {1.0 - 200 / RATE!r} {device.now!r}")
    buffer = device.next()
    assert buffer[:200, 0].tolist() == [(RATE - 200 + i) % 32768 for i in range(200)]
    assert not buffer[200:].any()


def test_heard_clock_follows_a_device_that_was_held_up():
    clock = output_process.HeardClock(RATE)
    now, frames = 10.0, 441
    assert clock.request(now, frames) is None  # the pre-fill says nothing about time
    heard = []
    for i in range(300):
        now += frames / RATE + (0.2 if i == 100 else 0.0)  # an underrun: 200 ms later from then on
        heard.append(clock.request(now + 0.003 * (i % 2), frames) - now)
    assert max(abs(h) for h in heard[:100]) < 1e-9  # the earliest request of each window
    assert heard[-1] == pytest.approx(0.0, abs=1e-9)  # caught up within the window


def test_stream_stays_continuous_through_estimate_jitter_and_catches_up_after_a_hold_up():
    stream = ramp_stream()
    device = Requests(stream)
    device.next()
    stream.command(f"play 1.0 {device.now!r}")
    starts = [frame_of(device.next(late=0.012 * (i % 2))) for i in range(150)]  # 12 ms jitter
    assert np.all(np.diff(starts) % 32768 == 441)
    device.now += 0.1  # the device was held up for 100 ms: everything after is heard later
    late = [frame_of(device.next()) for _ in range(150)]
    jumps = [(b - a) % 32768 - 441 for a, b in itertools.pairwise(late) if (b - a) % 32768 != 441]
    assert len(jumps) == 1 and abs(jumps[0] - round(0.1 * RATE)) <= 1  # once, by the hold-up
