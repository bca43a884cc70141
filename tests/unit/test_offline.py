"""Offline writer: frame count, size, audio duration, determinism, ranges that join, PNGs."""

import io

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from sandbox.core.errors import SandboxError
from sandbox.core.progress import Progress, format_duration
from sandbox.engine.offline import (
    audio_segment,
    frame_numbers,
    frame_path,
    join_videos,
    probe,
    render_video,
    write_png_sequence,
)

W, H, FPS, RATE = 64, 48, 12, 8000


class Pattern:
    """A deterministic frame source: a gradient that moves with t, and the times asked for."""

    size = (W, H)

    def __init__(self):
        self.times: list[float] = []

    def render(self, t: float) -> np.ndarray:
        self.times.append(t)
        y, x = np.mgrid[0:H, 0:W]
        frame = np.stack([(x * 4 + t * 97) % 256, y * 5, np.full_like(x, int(t * 60) % 256)], -1)
        return frame.astype(np.uint8)


def tone(seconds: float) -> np.ndarray:
    t = np.arange(int(seconds * RATE)) / RATE
    return (0.3 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)


def decoded(path) -> list[bytes]:
    reader = imageio_ffmpeg.read_frames(str(path))
    next(reader)  # metadata
    return list(reader)


def test_frame_grid():
    assert frame_numbers(60, 0.0, 1.0) == range(60)
    assert frame_numbers(60, 0.5, 1.0) == range(30, 60)
    assert len(frame_numbers(24, 1.0, 76.0)) == (75 * 24)
    for bad in ((0, 0, 1), (60, -1.0, 1.0), (60, 1.0, 1.0)):
        with pytest.raises(SandboxError):
            frame_numbers(*bad)


def test_video_frames_size_audio_and_fixed_step(tmp_path):
    source = Pattern()
    out = tmp_path / "intro.mp4"
    count = render_video(source, out, FPS, 0.5, 1.5, tone(3.0), RATE, progress=False)
    assert count == 12
    assert source.times == [(6 + i) / FPS for i in range(12)]
    info = probe(out)
    assert (info.width, info.height, info.frames, info.fps) == (W, H, 12, FPS)
    assert info.audio_rate == RATE
    assert info.audio_seconds == pytest.approx(1.0, abs=0.5 / FPS)
    assert not list(tmp_path.glob(".*partial*"))


def test_audio_segment_pads_with_silence():
    segment = audio_segment(np.ones(10, np.float32), 10, 0.5, 1.5)
    assert segment.shape == (10, 1)
    assert segment[:5].tolist() == [[1.0]] * 5 and not segment[5:].any()


def test_two_renders_are_identical(tmp_path):
    for name in ("a.mp4", "b.mp4"):
        render_video(Pattern(), tmp_path / name, FPS, 0.0, 1.0, tone(1.0), RATE, progress=False)
    assert decoded(tmp_path / "a.mp4") == decoded(tmp_path / "b.mp4")
    assert (tmp_path / "a.mp4").read_bytes() == (tmp_path / "b.mp4").read_bytes()


def test_half_ranges_join_to_the_whole(tmp_path):
    audio = tone(2.0)
    render_video(Pattern(), tmp_path / "whole.mp4", FPS, 0.0, 2.0, audio, RATE, progress=False)
    render_video(Pattern(), tmp_path / "h1.mp4", FPS, 0.0, 1.0, audio, RATE, progress=False)
    render_video(Pattern(), tmp_path / "h2.mp4", FPS, 1.0, 2.0, audio, RATE, progress=False)
    join_videos([tmp_path / "h1.mp4", tmp_path / "h2.mp4"], tmp_path / "joined.mp4")
    whole, joined = probe(tmp_path / "whole.mp4"), probe(tmp_path / "joined.mp4")
    assert joined.frames == whole.frames == 24
    assert joined.audio_seconds == pytest.approx(whole.audio_seconds, abs=0.5 / FPS)
    # The video streams are copied, not re-encoded: each half decodes to its part's frames.
    parts = decoded(tmp_path / "h1.mp4") + decoded(tmp_path / "h2.mp4")
    assert decoded(tmp_path / "joined.mp4") == parts


def test_video_without_audio_and_odd_size(tmp_path):
    render_video(Pattern(), tmp_path / "mute.mp4", FPS, 0.0, 0.5, None, RATE, progress=False)
    assert probe(tmp_path / "mute.mp4").audio_seconds is None

    class Odd(Pattern):
        size = (63, 48)

    with pytest.raises(SandboxError, match="even"):
        render_video(Odd(), tmp_path / "odd.mp4", FPS, 0.0, 0.5, None, RATE, progress=False)


def test_png_sequence_named_by_absolute_frame(tmp_path):
    paths = write_png_sequence(Pattern(), tmp_path / "frames", FPS, 1.0, 1.5, progress=False)
    assert paths == [frame_path(tmp_path / "frames", n) for n in range(12, 18)]
    assert paths[0].name == "frame_000012.png"
    assert np.array_equal(np.asarray(Image.open(paths[1])), Pattern().render(13 / FPS))


def test_progress_bar_text_and_log_mode():
    now = [0.0]
    stream = io.StringIO()  # not a TTY: full lines, at most every log_interval seconds
    bar = Progress(100, "render", "frames", stream=stream, log_interval=5.0, clock=lambda: now[0])
    for _ in range(50):
        now[0] += 0.2
        bar.advance()
    assert bar.rate == pytest.approx(5.0) and bar.remaining == pytest.approx(10.0)
    assert "50/100" in bar.text() and "5.0 frames/s" in bar.text() and "left 0:10" in bar.text()
    bar.close()
    bar.close()
    lines = stream.getvalue().splitlines()
    assert 2 <= len(lines) <= 4 and "\r" not in stream.getvalue()
    assert format_duration(3725) == "1:02:05" and format_duration(75.4) == "1:15"
