"""Keys in the final intro: the player's timeline/keys.c computes the golden vectors that
tests/unit/test_keys.py checks in Python, and an animated project (keys on a float, a colour
and an int, in three scenes, across a scene change) gives the checked player (ASan + UBSan)
exactly the sandbox's frames at key times and between them."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sandbox.release.c_literal import c_double
from sandbox.release.compile import PLAYER_DIR, WARNINGS
from sandbox.release.data_timeline import enum
from sandbox.release.devbuild import build_unpacked
from sandbox.timeline.keys import curve_of
from tests.keys_support import without_keys
from tests.player.test_player_frames import (
    MIN_PSNR,
    compare,
    player_frame,
    project_copy,
    sandbox_frames,
)

VECTORS = json.loads((Path(__file__).parents[1] / "data" / "key_vectors.json").read_text())

HARNESS = """\
#include <stdio.h>
#include "data/data.h"
#include "timeline/keys.h"
%s
int main(void) {
    for (int i = 0; i < sample_count; ++i) {
        keys_apply(samples[i]);
        for (int c = 0; c < 4; ++c) printf("%%.17g ", intro_params[0].v[c]);
        printf("\\n");
    }
    return 0;
}
"""


def harness_data(track: dict) -> str:
    """One parameter's keys as the release writes them (data_timeline.py's rows)."""
    rows, values = [], []
    for t, value, interpolation in track["keys"]:
        curve = curve_of(interpolation)
        easing = "KEY_STEP" if curve is None else enum("EASING", curve.__name__)
        rows.append(f"{{{c_double(t)}, 0, {easing}, {len(values)}, {len(value)}}}")
        values.extend(value)
    times = ",".join(c_double(t) for t, _ in track["samples"])
    return (
        "ParamValue intro_params[1];\n"
        f"const TimelineKey timeline_keys[] = {{{','.join(rows)}}};\n"
        f"const int timeline_key_count = {len(rows)};\n"
        f"const double timeline_params[] = {{{','.join(c_double(v) for v in values)}}};\n"
        f"static const double samples[] = {{{times}}};\n"
        f"static const int sample_count = {len(track['samples'])};\n"
    )


@pytest.mark.parametrize("track", VECTORS["tracks"], ids=lambda t: t["name"])
def test_c_keys_compute_the_golden_vectors(track, tmp_path):
    source = tmp_path / "harness.c"
    source.write_text(HARNESS % harness_data(track))
    exe = tmp_path / "harness"
    sources = [source, PLAYER_DIR / "timeline" / "keys.c", PLAYER_DIR / "timeline" / "easing.c"]
    subprocess.run(
        ["gcc", *WARNINGS, "-fsanitize=address,undefined", "-I", str(PLAYER_DIR),
         *map(str, sources), "-lm", "-o", str(exe)],
        check=True,
    )  # fmt: skip
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    for line, (t, expected) in zip(out.splitlines(), track["samples"], strict=True):
        got = [float(w) for w in line.split()][: len(expected)]
        assert got == pytest.approx(expected, abs=1e-12), t


KEYS = {
    "01_sunrise.toml": """
[[events]]
start = 0.0
target = "param:grade.exposure"
action = "key"
params = [0.6]
easing = "smooth"

[[events]]
start = 15.0
target = "param:grade.exposure"
action = "key"
params = [1.6]

[[events]]
start = 12.0
target = "param:bloom.tint"
action = "key"
params = [1.0, 0.6, 0.3]
easing = "ramp"
""",
    "02_departure.toml": """
[[events]]
start = 0.0
target = "param:grade.exposure"
action = "key"
params = [1.0]
easing = "step"

[[events]]
start = 3.0
target = "param:bloom.tint"
action = "key"
params = [0.5, 0.7, 1.0]

[[events]]
start = 5.0
target = "param:grade.exposure"
action = "key"
params = [1.3]
""",
    "03_deep_space.toml": """
[[events]]
start = 0.0
target = "param:nebula.steps"
action = "key"
params = [6]
easing = "step"

[[events]]
start = 5.0
target = "param:nebula.steps"
action = "key"
params = [40]
easing = "step"
""",
}
# Between keys, at a key, either side of the scene change at 20 s (the step key at 20 s),
# the colour mid-ramp, and the int on both sides of its step.
TIMES = (7.5, 15.0, 19.9, 20.1, 21.5, 24.0, 42.0, 47.0)


@pytest.mark.slow
@pytest.mark.gl
def test_animated_project_player_frames_equal_the_sandbox(tmp_path):
    root = project_copy(tmp_path)
    without_keys(root, "grade.exposure", "nebula.density", "bloom.intensity")
    for name, keys in KEYS.items():
        scene = root / "scenes" / name
        scene.write_text(scene.read_text() + keys)
    player = build_unpacked(tmp_path / "build" / "intro", project=str(root), checked=True)
    expected = sandbox_frames(root, TIMES)
    plain_root = project_copy(tmp_path / "plain")
    without_keys(plain_root, "grade.exposure", "nebula.density", "bloom.intensity")
    plain = sandbox_frames(plain_root, (7.5, 24.0, 42.0))
    for t in TIMES:
        frame = player_frame(player, t, tmp_path)
        assert compare(frame, expected[t], f"keys t={t}", tmp_path) >= MIN_PSNR, tmp_path
    for t, frame in plain.items():  # and the keys did change the picture
        assert not np.array_equal(frame, expected[t]), t
