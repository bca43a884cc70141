"""The soundtrack heard through a real sound server (a private PulseAudio, see `sound_server`).

What the null sink played is recorded with timestamps and compared with `sandbox audio`'s PCM,
against where the app's clock was (its status file gives clock time and the monotonic time it was
read at). Between two status samples with no jump the clock is a straight line, so every short
window of the recording has an expected PCM position; the window is found in the PCM by
cross-correlation near there, and `heard - expected` is the offset. The numbers measured here
are reported in bench/README.md ("Sound through PulseAudio").
"""

from __future__ import annotations

import contextlib
import itertools
import json
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

from sandbox.audio.midi import load_midi
from sandbox.audio.synth import render_cached
from sandbox.audio.wav import read_wav

if TYPE_CHECKING:
    from collections.abc import Iterator

    from conftest import App, Recorder, Recording

pytestmark = pytest.mark.e2e

WINDOW_S = 0.1  # a window of the recording that is looked up in the PCM
SEARCH_S = 0.15  # how far from the expected position it is looked for
SETTLE_S = 0.06  # after a status sample, what was queued before a jump has played out
LOUD = 0.01  # RMS above which a stretch of the PCM is music (the theme is ~0.1)
QUIET = 1e-3  # RMS below which the recording is silence
BUFFER_S = 0.075  # what PulseAudio holds of the output's stream (PULSE_LATENCY_MS / 2)
GAP_BLOCK_S = 0.01


@dataclass
class Window:
    wall: float  # monotonic time of the window's start
    expected: float | None  # PCM seconds the clock says, None where it says silence (paused)
    heard: float | None  # PCM seconds found there, None when the window is silent or unmatched
    correlation: float
    loud: bool  # the PCM at `expected` is music, so the match means something
    level: float  # RMS of the recording there
    since: float  # monotonic time of the status sample its straight stretch of clock starts at


def reference_pcm(project: Path, tmp_path: Path) -> np.ndarray:
    """`sandbox audio`'s PCM of the project, mono; also warms the app's music cache."""
    wav = tmp_path / "theme.wav"
    subprocess.run(
        [sys.executable, "-m", "sandbox", "audio", str(project), "--out", str(wav)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    render_cached(project / "music" / "theme.mid", project / ".sandbox" / "audio")
    pcm, rate = read_wav(wav)[:2]
    assert rate == 44100
    return pcm.mean(axis=1)


def segments(statuses: list[dict[str, Any]]) -> list[tuple[float, float, float | None]]:
    """(wall start, wall end, clock time at start or None when paused) where the clock is a line.

    Two consecutive samples make a segment when the clock moved exactly as the wall clock did
    (playing) or not at all (paused); a seek, a loop's wrap or a change of state between them
    leaves that stretch out.
    """
    out = []
    for a, b in itertools.pairwise(statuses):
        wall = b["monotonic"] - a["monotonic"]
        moved = b["time"] - a["time"]
        if a["playing"] and b["playing"] and abs(moved - wall) < 0.005:
            out.append((a["monotonic"], b["monotonic"], a["time"]))
        elif not a["playing"] and not b["playing"] and abs(moved) < 1e-9:
            out.append((a["monotonic"], b["monotonic"], None))
    return out


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x, dtype=np.float64)))) if len(x) else 0.0


def locate(segment: np.ndarray, pcm: np.ndarray, around: int, reach: int) -> tuple[int, float]:
    """Where in `pcm` near index `around` the recorded `segment` is: (index, correlation)."""
    low = max(0, around - reach)
    high = min(len(pcm), around + reach + len(segment))
    region = pcm[low:high]
    if len(region) < len(segment):
        return around, 0.0
    size = 1 << int(np.ceil(np.log2(len(region) + len(segment))))
    scores = np.fft.irfft(np.fft.rfft(region, size) * np.conj(np.fft.rfft(segment, size)), size)
    scores = scores[: len(region) - len(segment) + 1]
    energy = np.convolve(np.square(region, dtype=np.float64), np.ones(len(segment)), "valid")
    normalised = scores / np.sqrt(np.maximum(energy, 1e-12) * np.dot(segment, segment))
    best = int(np.argmax(normalised))
    return low + best, float(normalised[best])


def windows(recording: Recording, statuses: list[dict[str, Any]], pcm: np.ndarray) -> list[Window]:
    """Every WINDOW_S of the recording inside a segment, with what the clock says and is heard."""
    rate = recording.rate
    mono = recording.samples.mean(axis=1)
    length, reach = int(WINDOW_S * rate), int(SEARCH_S * rate)
    out = []
    for start, end, clock in segments(statuses):
        wall = start + SETTLE_S
        while wall + WINDOW_S <= end:
            first = round((wall - recording.start) * rate)
            if first < 0 or first + length > len(mono):
                wall += WINDOW_S / 2
                continue
            heard_part = mono[first : first + length]
            level = rms(heard_part)
            if clock is None:
                out.append(Window(wall, None, None, 0.0, False, level, start))
            else:
                expected = clock + (wall - start)
                around = round(expected * rate)
                loud = rms(pcm[max(0, around) : around + length]) > LOUD
                heard, correlation = None, 0.0
                if level > QUIET:
                    index, correlation = locate(heard_part, pcm, around, reach)
                    heard = index / rate
                out.append(Window(wall, expected, heard, correlation, loud, level, start))
            wall += WINDOW_S / 2
    return out


def matched(found: list[Window], allowed: float = 0.0) -> list[Window]:
    """The windows of music found in the PCM; at most `allowed` of them (a share) may not be."""
    music = [w for w in found if w.expected is not None and w.loud]
    lost = [w for w in music if w.heard is None or w.correlation < 0.9]
    if len(lost) <= allowed * len(music):
        return [w for w in music if w not in lost]
    described = ", ".join(
        f"clock {w.expected:.2f} s: heard {w.heard}, correlation {w.correlation:.2f}"
        for w in lost[:5]
    )
    assert not lost, f"{len(lost)} of {len(music)} windows of music not heard: {described}"
    return music


def offsets_ms(music: list[Window]) -> np.ndarray:
    return np.array([(w.heard - w.expected) * 1000.0 for w in music])  # type: ignore[operator]


def gaps(recording: Recording, music: list[Window], pcm: np.ndarray) -> list[float]:
    """Stretches (s) where the PCM at the heard position is music and the recording is silent.

    The reference is the PCM laid out where it was heard (the median offset), so a dropout, and
    a skip that moves the music away from there, both show.
    """
    rate = recording.rate
    offset = float(np.median([w.heard - w.expected for w in music]))  # type: ignore[operator]
    mono = recording.samples.mean(axis=1)
    block = int(GAP_BLOCK_S * rate)
    runs, run = [], 0
    first_wall, last_wall = music[0].wall, music[-1].wall + WINDOW_S
    w0 = music[0]
    shift = w0.expected + offset - (w0.wall - recording.start)  # type: ignore[operator]
    start = round((first_wall - recording.start) * rate)
    stop = round((last_wall - recording.start) * rate)
    for i in range(start, stop - block, block):
        j = i + round(shift * rate)
        if j < 0 or j + block > len(pcm):
            continue
        silent = rms(mono[i : i + block]) < 0.1 * rms(pcm[j : j + block])
        if rms(pcm[j : j + block]) > LOUD and silent:
            run += 1
        elif run:
            runs.append(run * GAP_BLOCK_S)
            run = 0
    return runs + ([run * GAP_BLOCK_S] if run else [])


def correlation(recording: Recording, music: list[Window], pcm: np.ndarray) -> float:
    """Normalised correlation of the recording with the PCM laid out where it was heard."""
    rate = recording.rate
    w0 = music[0]
    shift = round((w0.heard - (w0.wall - recording.start)) * rate)  # type: ignore[operator]
    start = round((w0.wall - recording.start) * rate)
    stop = round((music[-1].wall + WINDOW_S - recording.start) * rate)
    heard = recording.samples.mean(axis=1)[start:stop].astype(np.float64)
    reference = pcm[start + shift : stop + shift].astype(np.float64)
    n = min(len(heard), len(reference))
    heard, reference = heard[:n], reference[:n]
    return float(
        np.dot(heard, reference) / np.sqrt(np.dot(heard, heard) * np.dot(reference, reference))
    )


def collect(app: App, until: Any, timeout: float) -> list[dict[str, Any]]:
    """Every distinct status the app writes until `until(status)` holds (or the app exits)."""
    statuses: list[dict[str, Any]] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        status = app.status()
        if status.get("monotonic") and (
            not statuses or status["monotonic"] != statuses[-1]["monotonic"]
        ):
            statuses.append(status)
            if until(status):
                return statuses
        if app.process.poll() is not None:
            return statuses
        time.sleep(0.02)
    pytest.fail(f"timed out; last status {statuses[-1] if statuses else None}")


def keep(tmp_path: Path, recording: Recording, statuses: list[dict[str, Any]]) -> None:
    """What was recorded and what the app said, beside the test's other files, to look at."""
    np.save(tmp_path / "recording.npy", recording.samples)
    (tmp_path / "statuses.json").write_text(
        json.dumps({"recording_start": recording.start, "statuses": statuses})
    )


def test_play_is_heard_in_sync_without_drift_or_gaps(launch, small_intro, sound_server, tmp_path):
    """`sandbox play` of the whole intro; the frame loop is stalled for 1 s at 30 s on purpose."""
    pcm = reference_pcm(small_intro, tmp_path)
    recorder = sound_server.record()
    app = launch(
        small_intro, "--size", "320x180", command="play",
        env={**sound_server.env, "SANDBOX_AUDIO": "1", "SANDBOX_TEST_STALL": "30:1.0"},
    )  # fmt: skip
    statuses = collect(app, lambda s: s.get("closing") is True, timeout=240)
    assert app.process.wait(timeout=30) == 0
    time.sleep(0.3)
    recording = recorder.stop()
    statuses = [s for s in statuses if not s.get("closing")]
    keep(tmp_path, recording, statuses)
    assert {s.get("audio") for s in statuses[-20:]} == {"miniaudio"}, app.log.read_text()[-2000:]
    found = windows(recording, statuses, pcm)
    music = matched(found, allowed=0.01)  # a window across a dropout does not match
    lost = len([w for w in found if w.expected is not None and w.loud]) - len(music)
    offsets = offsets_ms(music)
    first = offsets[[w.expected < 9.0 for w in music]]  # the music starts at 8 s
    assert len(first) >= 5 and len(music) >= 500
    drift = np.median(offsets[-40:]) - np.median(offsets[:40])
    holes = gaps(recording, music, pcm)
    # The first frame to start past 30 s of clock held the GIL for a second (frames are slow
    # anyway on a busy machine: the stall is the longest gap between statuses around 30 s).
    near = [(a, b) for a, b in itertools.pairwise(statuses) if a["time"] < 31.5 and b["time"] >= 30]
    before, after = max(near, key=lambda pair: pair[1]["monotonic"] - pair[0]["monotonic"])
    stalled = after["monotonic"] - before["monotonic"]
    at_stall = [w for w in music if before["monotonic"] - 0.5 <= w.wall <= after["monotonic"] + 0.5]
    whole = correlation(recording, music, pcm)
    report = (
        f"start offset {np.median(first):+.1f} ms, offset median {np.median(offsets):+.1f} ms "
        f"(min {offsets.min():+.1f}, max {offsets.max():+.1f}) over {len(music)} windows "
        f"({lost} not matched), drift {drift:+.1f} ms over "
        f"{music[-1].expected - music[0].expected:.0f} s, correlation {whole:.4f}, "
        f"gaps {holes} s, frame loop stalled {stalled:.2f} s at 30 s ({len(at_stall)} windows)"
    )
    print(report)
    assert np.all(np.abs(first) <= 30.0), report
    assert abs(drift) < 10.0 and offsets.max() - offsets.min() < 20.0, report
    assert whole >= 0.95, report
    assert not holes, report
    assert stalled >= 1.0, "the test hook must have held the frame loop for a second"
    assert len(at_stall) >= 20 and np.ptp(offsets_ms(at_stall)) < 1.0, "the stall moved the sound"


class StatusLog:
    """Every distinct status the app writes, collected on a thread while the test drives it."""

    def __init__(self, app: App):
        self.app = app
        self.statuses: list[dict[str, Any]] = []
        self._running = True
        self._thread = threading.Thread(target=self._poll, daemon=True)
        self._thread.start()

    def _poll(self) -> None:
        while self._running:
            status = self.app.status()
            last = self.statuses[-1]["monotonic"] if self.statuses else None
            if status.get("monotonic") and status["monotonic"] != last:
                self.statuses.append(status)
            time.sleep(0.01)

    def latest(self) -> dict[str, Any]:
        return self.statuses[-1] if self.statuses else {}

    def stop(self) -> list[dict[str, Any]]:
        self._running = False
        self._thread.join(timeout=5)
        return [s for s in self.statuses if not s.get("closing")]


def test_live_window_seeks_pauses_and_loops_in_step(launch, small_intro, sound_server, tmp_path):
    """Space, →, L (and the loop's wrap), L, Home, shift+→, space twice: heard where the clock
    is, silent while paused."""
    pcm = reference_pcm(small_intro, tmp_path)
    recorder = sound_server.record()
    app = launch(
        small_intro, "--size", "640x360",
        env={**sound_server.env, "SANDBOX_AUDIO": "1", "SANDBOX_TIME": "31.0"},
    )  # fmt: skip
    app.wait_for(lambda s: s.get("audio") == "miniaudio" and s["frames"] >= 3, 120, "the audio")
    log = StatusLog(app)
    presses: dict[str, float] = {}  # when the first status showing each action was written

    def next_status(after: float, extra_frames: int = 0) -> dict[str, Any]:
        """The first status written after monotonic `after` and `extra_frames` more frames."""
        deadline = time.monotonic() + 90
        first = None
        while time.monotonic() < deadline:
            if first is None:
                first = next((s for s in log.statuses if s["monotonic"] > after), None)
            if first is not None:
                later = [s for s in log.statuses if s["frames"] >= first["frames"] + extra_frames]
                if later:
                    return later[0]
            time.sleep(0.02)
        pytest.fail(f"the app stopped writing its status; last {log.latest()}")

    def settle(name: str, shown: dict[str, Any]) -> None:
        """From `shown` (the first status with the action done) on, a stretch of clock to check."""
        presses[name] = shown["monotonic"]
        next_status(shown["monotonic"] + 1.0, extra_frames=1)

    def press(name: str, *keys: str) -> None:
        # A key goes in at the start of a frame: the frame after the first status written after
        # it has certainly taken it (the window draws a few frames per second on llvmpipe).
        sent = time.monotonic()
        app.key(*keys)
        settle(name, next_status(sent, extra_frames=1))

    settle("paused", next_status(time.monotonic()))  # at 31 s
    press("play", "space")
    press("seek +1 s", "Right")
    press("loop the scene", "l")  # scene 2 spans 20-40 s: the wrap comes within seconds
    looped = len(log.statuses)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        wrap = next(
            (b for a, b in itertools.pairwise(log.statuses[looped - 1 :]) if b["time"] < a["time"]),
            None,
        )
        if wrap is not None:
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"the loop did not wrap; last status {log.latest()}")
    settle("wrapped", wrap)
    press("unloop", "l")
    press("home", "Home")  # 0-8 s: the music has not started, silence is right
    press("seek +10 s", "shift+Right")
    press("pause", "space")
    press("resume", "space")
    presses["end"] = time.monotonic()
    statuses = log.stop()
    recording = recorder.stop()
    keep(tmp_path, recording, statuses)
    assert any(b["time"] < a["time"] - 5 for a, b in itertools.pairwise(statuses)), "no wrap"
    found = windows(recording, statuses, pcm)
    # On a busy machine (llvmpipe drawing the panel) the sound server can miss its deadline: a
    # dropout, and a second of settling after it. A few windows; more fail the test.
    music = matched(found, allowed=0.05)
    lost = len([w for w in found if w.expected is not None and w.loud]) - len(music)
    offsets = offsets_ms(music)
    report = [
        f"{len(music)} windows of music ({lost} not matched), "
        f"offset {offsets.min():+.1f}..{offsets.max():+.1f} ms"
    ]
    # The window runs at a few frames per second on llvmpipe, so a key takes effect up to a
    # frame after it was sent: what follows a key is what the statuses after it describe.
    spans = list(itertools.pairwise(presses.items()))
    for (name, start), (_, end) in spans:
        span = [w for w in found if start <= w.since < end]
        quiet = [w for w in span if w.expected is None or rms_at(pcm, w.expected) < 1e-4]
        if name in ("paused", "home", "pause"):  # paused, or 0-8 s before the music: silence
            assert len(quiet) >= 3 and max(w.level for w in quiet) < QUIET, f"{name}: not silent"
            report.append(f"{name}: silent ({len(quiet)} windows)")
            continue
        heard = [w for w in span if w in music]
        assert len(heard) >= 3, f"{name}: only {len(heard)} windows of music to check after it"
        worst = max(abs(o) for o in offsets_ms(heard))
        report.append(f"{name}: {len(heard)} windows, worst offset {worst:.1f} ms")
    print("; ".join(report))
    assert np.all(np.abs(offsets) <= BUFFER_S * 1000), "; ".join(report)
    # Before the music starts (after Home) the PCM is silence, and so must the recording be.
    silent = [w for w in found if w.expected is None or rms_at(pcm, w.expected) < 1e-4]
    assert silent and max(w.level for w in silent) < QUIET


def rms_at(pcm: np.ndarray, seconds: float) -> float:
    start = max(0, round(seconds * 44100))
    return rms(pcm[start : start + round(WINDOW_S * 44100)])


@contextlib.contextmanager
def busy_loops(count: int) -> Iterator[None]:
    """`count` processes that spin a core each for the block (the machine a person plays the
    intro on is busy)."""
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]
    try:
        yield
    finally:
        for process in busy:
            process.kill()
            process.wait()


def stop_recording(app: App, recorder: Recorder) -> Recording:
    """End the app, then the recording (a moment later, for the last of its sound)."""
    app.process.terminate()
    app.process.wait(timeout=30)
    time.sleep(0.3)
    return recorder.stop()


@pytest.mark.slow
def test_play_on_a_fresh_project_under_load_is_heard_from_its_first_note(
    launch, small_intro, sound_server, tmp_path
):
    """Nothing cached, three busy loops beside it on two cores: the song takes seconds to
    synthesise. `play` runs the intro from its first frame while the music is synthesised block
    by block ahead of it, and holds its clock (a progress bar) MUSIC_LEAD_S before music not
    there yet only if it comes to that, so the first note is heard at its time, in step."""
    first_note = load_midi(small_intro / "music" / "theme.mid").first_note_s
    assert not (small_intro / ".sandbox").exists(), "the project must start with no cache"
    with busy_loops(3):
        recorder = sound_server.record()
        app = launch(
            small_intro, "--size", "320x180", command="play",
            env={**sound_server.env, "SANDBOX_AUDIO": "1"},
        )  # fmt: skip
        statuses = collect(app, lambda s: s.get("time", 0.0) >= first_note + 6.0, timeout=480)
        recording = stop_recording(app, recorder)
    keep(tmp_path, recording, statuses)
    log = app.log.read_text()
    drawn = [s for s in statuses if s.get("frames", 0) > 0]
    assert drawn[0]["playing"] and not drawn[0]["waiting_for_music"], log[-2000:]  # at once
    waiting = [s for s in statuses if s.get("waiting_for_music")]
    assert all(not s["playing"] for s in waiting), waiting
    for a, b in itertools.pairwise(statuses):  # a hold keeps its place until the music is there
        if a.get("waiting_for_music") and b.get("waiting_for_music"):
            assert a["time"] == b["time"], (a, b)
    if waiting:
        assert "synthesising the music [" in log  # the progress line on the terminal
    waited = waiting[-1]["monotonic"] - waiting[0]["monotonic"] if waiting else 0.0
    pcm = reference_pcm(small_intro, tmp_path)  # after the run: it fills the cache
    music = [w for w in windows(recording, statuses, pcm) if w.expected is not None and w.loud]
    opening = [w for w in music if w.expected < first_note + 3.0]
    heard = [w for w in opening if w.heard is not None and w.correlation >= 0.9]
    offsets = offsets_ms(heard)
    report = (
        f"waited {waited:.1f} s for the music; first note at {first_note:.2f} s: "
        f"{len(heard)} of {len(opening)} windows of its first 3 s heard, offsets "
        f"{np.median(offsets) if len(offsets) else float('nan'):+.1f} ms median"
    )
    print(report)
    assert len(opening) >= 20, report
    assert len(heard) >= 0.9 * len(opening), report
    assert min(w.expected for w in heard) < first_note + 0.3, report
    # In step from the first note; later, with five processes on two cores, the sound server
    # may miss a deadline, and the player catches up within the buffer it holds.
    start = offsets_ms([w for w in heard if w.expected < first_note + 1.0])
    assert len(start) >= 5 and np.all(np.abs(start) <= 30.0), report
    assert np.all(np.abs(offsets) <= 1000.0 * BUFFER_S), report


@pytest.mark.slow
def test_play_from_the_middle_of_a_fresh_project_is_heard_from_there(
    launch, small_intro, sound_server, tmp_path
):
    """Nothing cached, `play` started at 40 s: the synthesis begins with the block under the
    playhead (the one before it worked out for its ringing), so the music there is heard from
    the first frame on, in step, with the whole render's samples."""
    assert not (small_intro / ".sandbox").exists(), "the project must start with no cache"
    recorder = sound_server.record()
    app = launch(
        small_intro, "--size", "320x180", command="play",
        env={**sound_server.env, "SANDBOX_AUDIO": "1", "SANDBOX_TIME": "40.0"},
    )  # fmt: skip
    statuses = collect(app, lambda s: s.get("time", 0.0) >= 44.0, timeout=240)
    recording = stop_recording(app, recorder)
    keep(tmp_path, recording, statuses)
    drawn = [s for s in statuses if s.get("frames", 0) > 0]
    assert drawn[0]["playing"] and drawn[0]["time"] >= 40.0, drawn[0]
    waiting = [s for s in statuses if s.get("waiting_for_music")]
    pcm = reference_pcm(small_intro, tmp_path)
    music = [w for w in windows(recording, statuses, pcm) if w.expected is not None and w.loud]
    heard = [w for w in music if w.heard is not None and w.correlation >= 0.9]
    offsets = offsets_ms(heard)
    report = (
        f"held in {len(waiting)} statuses; {len(heard)} of {len(music)} windows from 40 s heard, "
        f"from {min((w.expected for w in heard), default=float('nan')):.2f} s, offsets "
        f"{np.median(offsets) if len(offsets) else float('nan'):+.1f} ms median"
    )
    print(report)
    assert len(music) >= 20 and len(heard) >= 0.9 * len(music), report
    # From the first status on (the clock may have run a little before the first frame).
    assert min(w.expected for w in heard) < drawn[0]["time"] + 1.0, report
    assert np.all(np.abs(offsets) <= 1000.0 * BUFFER_S), report


@pytest.mark.slow
def test_a_seek_in_live_on_a_fresh_project_is_heard_from_there(
    launch, small_intro, sound_server, tmp_path
):
    """Nothing cached, three busy loops beside it, `live` playing from its first frame: four
    Shift+Right (40 s ahead) while the music is being synthesised, and the music there is heard,
    in step, from a second after the clock got there. (Here the synthesis outruns the window's
    few frames a second, so this holds even without asking for the playhead's block first:
    that order is tested in tests/unit/test_music_loader.py.)"""
    assert not (small_intro / ".sandbox").exists(), "the project must start with no cache"
    with busy_loops(3):
        recorder = sound_server.record()
        app = launch(small_intro, env={**sound_server.env, "SANDBOX_AUDIO": "1"})
        early = app.wait_for(lambda s: s.get("frames", 0) > 0, 240, "the first frame")
        app.key(*["shift+Right"] * 4)
        seeked = app.wait_for(lambda s: s.get("time", 0.0) >= 40.0, 60, "the seek")
        until = seeked["time"] + 5.0
        statuses = collect(app, lambda s: s.get("time", 0.0) >= until, timeout=240)
        recording = stop_recording(app, recorder)
    keep(tmp_path, recording, statuses)
    pcm = reference_pcm(small_intro, tmp_path)
    music = [w for w in windows(recording, statuses, pcm) if w.expected is not None and w.loud]
    after = [w for w in music if w.expected >= seeked["time"] + 1.0]
    heard = [w for w in after if w.heard is not None and w.correlation >= 0.9]
    report = (
        f"music {early['music']} at the first frame, seek to {seeked['time']:.1f} s: "
        f"{len(heard)} of {len(after)} windows from a second after it heard"
    )
    print(report)
    assert len(after) >= 20 and len(heard) >= 0.9 * len(after), report
    assert np.all(np.abs(offsets_ms(heard)) <= 1000.0 * BUFFER_S), report


@pytest.mark.slow
def test_live_starts_at_once_and_says_when_the_music_is_ready(launch, small_intro, sound_server):
    app = launch(small_intro, env={**sound_server.env, "SANDBOX_AUDIO": "1"})
    early = app.wait_for(lambda s: s.get("frames", 0) > 0, 120, "the first frame")
    assert early["music"] == "synthesising" and early["notice"].startswith("synthesising the music")
    assert early["playing"] and not early["waiting_for_music"]  # live does not wait
    said = app.wait_for(lambda s: s.get("notice", "").startswith("music ready"), 240, "the music")
    assert said["music"] == "ready" and said["notice"].startswith("music ready (synthesised in ")
    assert said["time"] > early["time"] and said["audio"] == "miniaudio"
