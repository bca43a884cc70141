"""16-bit PCM WAV files through the standard library's `wave` module."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np

from sandbox.core.errors import SandboxError


def write_wav(path: str | Path, pcm: np.ndarray, rate: int) -> None:
    """Write float PCM (frames,) or (frames, channels) in [-1, 1] as 16-bit little-endian WAV."""
    data = np.asarray(pcm, dtype=np.float64)
    if data.ndim == 1:
        data = data[:, None]
    ints = np.round(np.clip(np.nan_to_num(data), -1.0, 1.0) * 32767.0).astype("<i2")
    try:  # open the file first: `wave.open` on a bad path also fails in its destructor
        with open(path, "wb") as file, wave.open(file, "wb") as out:
            out.setnchannels(data.shape[1])
            out.setsampwidth(2)
            out.setframerate(int(rate))
            out.writeframes(ints.tobytes())
    except OSError as exc:
        raise SandboxError(f"cannot write the WAV file: {exc.strerror or exc}", path) from None


def read_wav(path: str | Path) -> tuple[np.ndarray, int]:
    """Read a 16-bit WAV back as float32 (frames, channels) in [-1, 1] and its rate."""
    with wave.open(str(path), "rb") as src:
        if src.getsampwidth() != 2:
            raise SandboxError("only 16-bit WAV is supported", path)
        frames = src.readframes(src.getnframes())
        channels = src.getnchannels()
        rate = src.getframerate()
    ints = np.frombuffer(frames, dtype="<i2").reshape(-1, channels)
    return ints.astype(np.float32) / 32767.0, rate
