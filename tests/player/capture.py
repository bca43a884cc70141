"""Drive the shipped intro from outside: tests/player/capture.c preloaded into it (LD_PRELOAD,
which also reaches the image the packed intro executes from its memfd) hands it the clock a
test asks for, reads the frame back at each swap and records the samples it gives ALSA, in a
window on a private Xvfb display. The shipped file carries no test faces
(sandbox/player/app/main.c)."""

from __future__ import annotations

import hashlib
import os
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from sandbox.gl.offscreen import DEFAULT_SAMPLES
from sandbox.release.compile import find_gcc

SOURCE = Path(__file__).with_name("capture.c")


def capture_library(folder: Path) -> Path:
    """capture.c compiled into `folder` (once per source text)."""
    key = hashlib.sha256(SOURCE.read_bytes()).hexdigest()[:16]
    library = folder / f"capture-{key}.so"
    if not library.exists():
        folder.mkdir(parents=True, exist_ok=True)
        part = library.with_suffix(".part")
        flags = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-shared", "-fPIC"]
        subprocess.run(
            [find_gcc(), *flags, str(SOURCE), "-o", str(part), "-ldl", "-lm"],
            check=True,
            capture_output=True,
        )
        part.replace(library)
    return library


def capture(
    intro: Path,
    library: Path,
    display: str,
    folder: Path,
    times: Sequence[float] = (),
    size: tuple[int, int] = (480, 270),
    wav: Path | None = None,
    timeout: float = 600,
) -> dict[float, np.ndarray]:
    """Run the shipped `intro --window WxH` once under the capture library: the frames at
    `times` (ascending) as RGB arrays, and with `wav` its soundtrack written there as the
    samples it handed to ALSA. Fails with the intro's stderr when a frame or the WAV is
    missing or it exits non-zero."""
    assert list(times) == sorted(times), "the intro's clock only runs forward"
    folder.mkdir(parents=True, exist_ok=True)
    env = {
        **os.environ,
        "DISPLAY": display,
        "LD_PRELOAD": str(library),
        "INTRO_CAPTURE_DIR": str(folder),
        "INTRO_CAPTURE_TIMES": ",".join(repr(float(t)) for t in times),
        "INTRO_CAPTURE_SAMPLES": str(DEFAULT_SAMPLES),
    }
    if wav is not None:
        env["INTRO_CAPTURE_WAV"] = str(wav)
    command = [str(intro), "--window", f"{size[0]}x{size[1]}"]
    started = time.monotonic()
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)
    print(f"{intro.name}: captured in {time.monotonic() - started:.1f} s")
    assert result.returncode == 0, (
        f"{intro} under capture: status {result.returncode}: {result.stderr}"
    )
    frames = {}
    for k, t in enumerate(times):
        path = folder / f"frame_{k}.ppm"
        assert path.exists(), f"no frame at t={t}: {result.stderr}"
        with Image.open(path) as image:
            assert image.format == "PPM" and image.size == size
            frames[t] = np.asarray(image.convert("RGB"))
    assert wav is None or wav.exists(), f"no soundtrack: {result.stderr}"
    return frames
