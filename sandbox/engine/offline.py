"""Offline rendering: a fixed-step, deterministic video or PNG sequence of the intro.

Frames are numbered on the absolute grid of the frame rate: frame `n` shows `t = n / fps`, so a
range rendered on its own gives bit-identical frames to the same frames of a full render, and
ranges from several machines join without a seam (`join_videos`, or PNG names `frame_000123.png`).
A range [start, end) covers frames round(start·fps) .. round(end·fps) − 1; when `start` is on the
grid (as `--from` values normally are) that is round((end − start)·fps) frames from t = start.

Video goes through imageio-ffmpeg's bundled ffmpeg: H.264 (libx264, yuv420p, CRF 18) with the
soundtrack's matching segment muxed in as AAC, bit-exact flags set so two renders of one range
produce the same bytes. No wall clock is read except for the progress display.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import imageio_ffmpeg
import numpy as np
from PIL import Image

from sandbox.audio.wav import write_wav
from sandbox.core.errors import SandboxError
from sandbox.core.progress import Progress
from sandbox.gl.offscreen import Offscreen

CRF = 18
AUDIO_BITRATE = "192k"
PNG_COMPRESS_LEVEL = 1  # PNG is lossless at any level; 1 is several times faster than 6
BITEXACT = ["-fflags", "+bitexact", "-flags:v", "+bitexact", "-flags:a", "+bitexact"]
_VIDEO_STREAM = re.compile(r"Stream #\d+:\d+.*?: Video: .*?, (\d+)x(\d+)[, ].*?([\d.]+) fps")
_AUDIO_STREAM = re.compile(r"Stream #\d+:\d+.*?: Audio: .*?, (\d+) Hz")


class FrameSource(Protocol):
    """What the writer renders from: a fixed size and a pure function of time."""

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels."""
        ...

    def render(self, t: float) -> np.ndarray:
        """The frame at `t` seconds: (height, width, 3) uint8, top row first."""
        ...


@dataclass(frozen=True)
class MediaInfo:
    """What `probe` found in a video file."""

    width: int
    height: int
    fps: float
    frames: int
    audio_rate: int | None
    audio_seconds: float | None


def frame_numbers(fps: int, start: float, end: float) -> range:
    """Absolute frame numbers of the range [start, end) at `fps`; SandboxError if it is empty."""
    if fps <= 0:
        raise SandboxError(f"--fps must be positive, got {fps}")
    if start < 0:
        raise SandboxError(f"--from must not be negative, got {start}")
    frames = range(round(start * fps), round(end * fps))
    if not frames:
        raise SandboxError(f"the range {start}..{end} s holds no frame at {fps} fps")
    return frames


def _frame(source: FrameSource, t: float) -> np.ndarray:
    image = source.render(t)
    width, height = source.size
    if image.shape != (height, width, 3) or image.dtype != np.uint8:
        raise ValueError(
            f"frame at t={t} is {image.shape} {image.dtype}, not ({height}, {width}, 3) uint8"
        )
    return image


def audio_segment(audio: np.ndarray, sample_rate: int, start: float, end: float) -> np.ndarray:
    """Samples [round(start·rate), round(end·rate)) of `audio` ((n,) or (n, channels)), padded
    with silence past its end, as (samples, channels) float32."""
    pcm = audio.reshape(len(audio), -1).astype(np.float32, copy=False)
    first, last = round(start * sample_rate), round(end * sample_rate)
    out = np.zeros((last - first, pcm.shape[1]), np.float32)
    piece = pcm[first:last]
    out[: len(piece)] = piece
    return out


def _partial_path(out: Path) -> Path:
    """Where to write before renaming onto `out` (same folder and extension for ffmpeg)."""
    return out.with_name(f".{out.stem}.partial{out.suffix}")


def render_video(
    frames: FrameSource,
    out: Path,
    fps: int,
    start: float,
    end: float,
    audio: np.ndarray | None = None,
    sample_rate: int = 48_000,
    progress: bool = True,
) -> int:
    """Render [start, end) to an H.264 video at `out` with the audio segment muxed in (AAC);
    returns the number of frames. The file appears only when complete."""
    numbers = frame_numbers(fps, start, end)
    width, height = frames.size
    if width % 2 or height % 2:
        raise SandboxError(f"--size {width}x{height}: H.264 (yuv420p) needs even dimensions")
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = _partial_path(out)
    with tempfile.TemporaryDirectory(prefix="sandbox-render-") as temp:
        audio_path = None
        if audio is not None:
            audio_path = Path(temp) / "audio.wav"
            segment = audio_segment(audio, sample_rate, numbers.start / fps, numbers.stop / fps)
            write_wav(audio_path, segment, sample_rate)
        writer = imageio_ffmpeg.write_frames(
            str(partial),
            (width, height),
            fps=fps,
            codec="libx264",
            quality=None,
            macro_block_size=2,
            output_params=["-crf", str(CRF), "-preset", "medium", *BITEXACT, "-map_metadata", "-1"]
            + (["-b:a", AUDIO_BITRATE] if audio_path else []),
            audio_path=str(audio_path) if audio_path else None,
            audio_codec="aac" if audio_path else None,
            ffmpeg_log_level="error",
        )
        bar = Progress(len(numbers), f"render {out.name}", "frames") if progress else None
        try:
            writer.send(None)
            for number in numbers:
                writer.send(_frame(frames, number / fps).tobytes())
                if bar:
                    bar.advance()
            writer.close()
        except BaseException:
            writer.close()
            with contextlib.suppress(OSError):
                partial.unlink()
            raise
        finally:
            if bar:
                bar.close()
    os.replace(partial, out)
    return len(numbers)


def frame_path(folder: Path, number: int) -> Path:
    """The PNG of absolute frame `number` in `folder`: `frame_000123.png`."""
    return folder / f"frame_{number:06d}.png"


def write_png_sequence(
    frames: FrameSource, folder: Path, fps: int, start: float, end: float, progress: bool = True
) -> list[Path]:
    """Render [start, end) as PNGs named by absolute frame number; returns their paths."""
    numbers = frame_numbers(fps, start, end)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    bar = Progress(len(numbers), f"render {folder.name}/", "frames") if progress else None
    try:
        for number in numbers:
            path = frame_path(folder, number)
            Image.fromarray(_frame(frames, number / fps)).save(
                path, compress_level=PNG_COMPRESS_LEVEL
            )
            written.append(path)
            if bar:
                bar.advance()
    finally:
        if bar:
            bar.close()
    return written


def _ffmpeg(args: Sequence[str], what: str) -> subprocess.CompletedProcess[bytes]:
    """Run the bundled ffmpeg; a failure becomes SandboxError with the end of its log."""
    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin", *args]
    result = subprocess.run(command, capture_output=True, check=False)
    if result.returncode != 0:
        log = result.stderr.decode(errors="replace").strip().splitlines()[-5:]
        raise SandboxError(f"{what} failed: " + " | ".join(log))
    return result


def _decoded_audio(path: Path, rate: int, channels: int) -> bytes:
    """The audio of a video decoded to s16le (encoder delay trimmed by the file's edit list)."""
    args = ["-i", str(path), "-map", "0:a:0", "-f", "s16le", "-ac", str(channels), "-ar", str(rate)]
    return _ffmpeg([*args, "-"], "decoding audio").stdout


def join_videos(parts: Sequence[Path], out: Path) -> None:
    """Join videos rendered from consecutive ranges into `out`. The video streams are copied
    (ffmpeg's concat demuxer); the audio of each part is decoded, joined and encoded once more,
    because each part's AAC stream carries its own encoder delay, which concatenation would keep.
    """
    if not parts:
        raise SandboxError("nothing to join")
    infos = [probe(part) for part in parts]
    rate = infos[0].audio_rate
    if any(info.audio_rate != rate for info in infos):
        raise SandboxError("the parts do not all have audio at the same sample rate")
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = _partial_path(out)
    with tempfile.TemporaryDirectory(prefix="sandbox-join-") as temp:
        listing = Path(temp) / "parts.txt"
        quoted = (str(p.resolve()).replace("'", "'\\''") for p in parts)
        listing.write_text("".join(f"file '{q}'\n" for q in quoted), encoding="utf-8")
        # Each part's timestamps start after its B-frame delay; without make_zero the joined
        # stream would start that many frames late.
        video = Path(temp) / f"video{out.suffix}"
        _ffmpeg(
            ["-y", "-f", "concat", "-safe", "0", "-i", str(listing), "-map", "0:v:0", "-c", "copy",
             "-avoid_negative_ts", "make_zero", *BITEXACT, "-map_metadata", "-1", str(video)],
            "joining videos",
        )  # fmt: skip
        if rate is None:
            shutil.move(video, partial)  # the temp folder may be on another file system
        else:
            wav = Path(temp) / "audio.wav"
            pcm = b"".join(_decoded_audio(p, rate, 2) for p in parts)
            write_wav(wav, np.frombuffer(pcm, "<i2").reshape(-1, 2) / 32767.0, rate)
            _ffmpeg(
                ["-y", "-i", str(video), "-i", str(wav), "-map", "0:v:0", "-map", "1:a:0",
                 "-c:v", "copy", "-c:a", "aac", "-b:a", AUDIO_BITRATE, *BITEXACT,
                 "-map_metadata", "-1", str(partial)],
                "muxing the joined audio",
            )  # fmt: skip
    os.replace(partial, out)


def probe(path: Path) -> MediaInfo:
    """Size, frame rate, decoded frame count and decoded audio length of a video file."""
    if not path.is_file():
        raise SandboxError("video not found", path)
    header = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin", "-i", str(path)],
        capture_output=True,
        check=False,
    ).stderr.decode(errors="replace")
    video = _VIDEO_STREAM.search(header)
    if video is None:
        raise SandboxError("no video stream found", path)
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    audio_rate = audio_seconds = None
    if found := _AUDIO_STREAM.search(header):
        audio_rate = int(found.group(1))
        audio_seconds = len(_decoded_audio(path, audio_rate, 1)) / 2 / audio_rate
    return MediaInfo(
        int(video.group(1)), int(video.group(2)), float(video.group(3)), frames, audio_rate,
        audio_seconds,
    )  # fmt: skip


class EngineFrames:
    """A FrameSource over an engine (`sandbox.engine.engine.Engine` or anything with `.ctx` and
    `.render(t, size)` drawing into the bound framebuffer): draws into an `Offscreen`, the
    target `sandbox still` draws into (multisampled alike), and reads it back top row first,
    so a video's frame is the still of its time."""

    def __init__(self, engine: Any, size: tuple[int, int]):
        self.engine = engine
        self.size = size
        self._target = Offscreen(engine.ctx, size)

    def render(self, t: float) -> np.ndarray:
        self._target.use()
        self.engine.render(t, self.size)
        return self._target.read()

    def release(self) -> None:
        self._target.release()
