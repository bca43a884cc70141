"""The player's command line is strict: a number that is not one, is out of range or has
anything after it is a message naming the option and what it expects, the usage, status 2, and
no output file; the test faces (the checked build's only) still work with good arguments, and
the shipped build has none of them."""

from __future__ import annotations

import subprocess

import pytest

from tests.player.conftest import SANITIZER_ENV, run_player

pytestmark = pytest.mark.gl

OBJ = "expected a whole number 0..2147483647"
TIME = "expected seconds, a finite number"
SIZE = "expected WxH, 16..8192 each"
STILL = ["--size", "160x90", "--out", "{out}.ppm"]
# (arguments, what the message after `intro: OPTION VALUE: ` says; None: only the usage)
BAD = [
    (["--obj", "abc", "{out}.obj"], OBJ),
    (["--obj", "99999999999999", "{out}.obj"], OBJ),
    (["--obj", "2147483648", "{out}.obj"], OBJ),
    (["--obj", "-5", "{out}.obj"], OBJ),
    (["--obj", " 7", "{out}.obj"], OBJ),
    (["--obj", "12abc", "{out}.obj"], OBJ),
    (["--obj", "", "{out}.obj"], OBJ),
    (["--state", "abc"], TIME),
    (["--state", "nan"], TIME),
    (["--state", "inf"], TIME),
    (["--state", "1e999"], TIME),
    (["--state", " 1"], TIME),
    (["--state", "3s"], TIME),
    (["--still", "nan", *STILL], TIME),
    (["--still", "", *STILL], TIME),
    *(
        (["--still", "1", "--size", size, "--out", "{out}.ppm"], SIZE)
        for size in ("160x90junk", "160x", "x90", "+160x90", "160x 90", "8x8", "99999x90")
    ),
    (["--still", "1", "--size", "160x90", "--out"], None),
    (["--window", "640x360x2"], SIZE),
    (["--window", "0x0"], SIZE),
    (["--bogus"], None),
]
# What the shipped build refuses: its own option's bad values, and every test face.
SHIPPED_BAD = [
    (["--window", "640x360x2"], SIZE),
    (["--window", "8x8"], SIZE),
    (["--window"], None),
    (["--bogus"], None),
    (["--state", "1"], None),
    (["--obj", "1", "{out}.obj"], None),
    (["--wav", "{out}.wav"], None),
    (["--still", "1", *STILL], None),
]


def refused(player, tmp_path, args, expected):
    """`player ARGS` prints the usage (and `expected` after the option) with status 2, and
    writes nothing."""
    argv = [a.format(out=tmp_path / "out") for a in args]
    result = subprocess.run(
        [str(player), *argv],
        capture_output=True,
        text=True,
        timeout=60,
        env={**SANITIZER_ENV, "PATH": "/usr/bin:/bin"},
    )
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert "usage: intro" in result.stderr
    if expected is not None:
        option = argv.index("--size") if expected == SIZE and "--size" in argv else 0
        assert f"intro: {argv[option]} {argv[option + 1]}: {expected}" in result.stderr
    assert not any(tmp_path.iterdir()), "nothing is written"
    assert result.stdout == ""
    return result


@pytest.mark.parametrize(("args", "expected"), BAD, ids=lambda a: " ".join(a) if a else "")
def test_a_bad_argument_is_usage_and_status_2(checked_player, tmp_path, args, expected):
    refused(checked_player, tmp_path, args, expected)


@pytest.mark.parametrize(("args", "expected"), SHIPPED_BAD, ids=lambda a: " ".join(a) if a else "")
def test_the_shipped_build_has_only_its_window_option(size_player, tmp_path, args, expected):
    result = refused(size_player, tmp_path, args, expected)
    assert "--state" not in result.stderr and "--still" not in result.stderr


def test_good_arguments_still_work(checked_player, tmp_path):
    state = run_player(checked_player, "--state", "12.5").stdout
    assert state.startswith("time 12.5\n")
    assert run_player(checked_player, "--state", ".5").stdout.startswith("time 0.5\n")
    assert run_player(checked_player, "--state", "-1").stdout.startswith("time -1\n")
    obj = tmp_path / "ship.obj"
    run_player(checked_player, "--obj", "2147483647", str(obj))
    assert obj.read_text().count("\nv ") > 10
    frame = tmp_path / "f.ppm"
    run_player(checked_player, "--still", "5", "--size", "16x16", "--out", str(frame))
    assert frame.read_bytes().startswith(b"P6\n16 16\n")
