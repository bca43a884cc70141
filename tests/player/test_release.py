"""`sandbox release`: the bundled intro built, stripped, packed and measured; the packed file
runs the same player as the ELF beside it; the two are replaced as a pair (a build stopped
while packing leaves the old pair and no build folder); a broken project is refused with
`sandbox check`'s lines before anything is compiled; over the limit exits 1 with the table; a
missing compiler or header names the Debian package."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sandbox.cli import main
from sandbox.core.errors import SandboxError
from sandbox.core.project import new_project
from sandbox.release import build
from sandbox.release.compile import PLAYER_DIR, compile_player
from sandbox.release.sizes import LIMIT
from sandbox.release.stub import HEADERS, stub_image

pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def release(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """The bundled intro released as the person would: `sandbox release --out DIR`."""
    out = tmp_path_factory.mktemp("release") / "dist"
    result = subprocess.run(
        [sys.executable, "-m", "sandbox", "release", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    return out, result


def table_rows(text: str) -> dict[str, list[int]]:
    """The size table's rows: name -> its numbers."""
    rows = {}
    for line in text.splitlines():
        words = [w.replace(",", "") for w in line[22:].split()]
        numbers = [int(w) for w in words if w.isdigit()]
        if numbers:
            rows[line[:22].strip()] = numbers
    return rows


def test_release_builds_prints_the_table_and_fits_64_kib(release):
    out, result = release
    packed, elf = out / "intro", out / "intro.elf"
    rows = table_rows(result.stdout)
    for part in ("code + ELF", "params", "timeline", "audio", "render", "stub"):
        assert part in rows, result.stdout
    size = packed.stat().st_size
    assert size <= LIMIT
    assert rows["total (intro)"][0] == size and f"of {LIMIT:,}" in result.stdout
    assert rows["payload (one stream)"][0] == elf.stat().st_size
    part_rows = [v[1] for k, v in rows.items() if k in ("code + ELF", "params", "timeline")]
    assert all(p > 0 for p in part_rows)
    # A progress line per step, on stderr.
    for step in ("loading", "writing the data", "compiling", "stripping", "packing"):
        assert step in result.stderr
    # The packed file is our stub (an ELF of its own) and the coded ELF.
    blob = packed.read_bytes()
    image = stub_image()
    assert blob[:4] == b"\x7fELF" and blob[HEADERS : image.size] == image.image
    assert os.access(packed, os.X_OK) and image.size < rows["stub"][0] < image.size + 256
    assert sum(v[1] for k, v in rows.items() if k in ("code + ELF", "params", "timeline",
               "audio", "render")) == rows["payload (one stream)"][1]  # fmt: skip
    assert not list(out.glob(".intro-build-*"))
    sections = subprocess.run(["readelf", "-S", "-W", str(elf)], capture_output=True, text=True)
    assert ".symtab" not in sections.stdout and ".comment" not in sections.stdout


def test_packed_intro_plays_what_the_elf_plays(release, shipped, tmp_path):
    """The packed file, driven from outside as the ELF is (its memfd image gets the capture
    library too), draws the same frames and hands the sound device the same samples."""
    out, _ = release
    times = (5.0, 47.0)
    packed = shipped.frames(out / "intro", times, tmp_path / "packed", wav=tmp_path / "p.wav")
    elf = shipped.frames(out / "intro.elf", times, tmp_path / "elf", wav=tmp_path / "e.wav")
    for t in times:
        assert np.array_equal(packed[t], elf[t]) and packed[t].std() > 5.0, t
    assert (tmp_path / "p.wav").read_bytes() == (tmp_path / "e.wav").read_bytes()
    usage = subprocess.run([str(out / "intro"), "--state", "1"], capture_output=True, text=True)
    assert usage.returncode == 2 and "usage: intro" in usage.stderr, "status passed through"
    assert "--state" not in usage.stderr, "the shipped file has no test faces"


def _release_until(out: Path, step: str, stop: signal.Signals, temp: Path, *sets: str):
    """`sandbox release --out OUT`, stopped with `stop` when its progress reaches `step`;
    the process's status. Its temporary folder is `temp`."""
    command = [sys.executable, "-m", "sandbox", "release", "--out", str(out), *sets]
    env = {**os.environ, "TMPDIR": str(temp)}
    child = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, env=env)
    for line in child.stderr:
        if step in line.decode():
            child.send_signal(stop)
            break
    child.stderr.close()
    return child.wait(timeout=120)


@pytest.mark.slow
@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGKILL])
def test_a_release_stopped_while_packing_leaves_the_old_pair(release, tmp_path, stop):
    old, _ = release
    out = tmp_path / "dist"
    out.mkdir()
    for name in ("intro", "intro.elf"):
        shutil.copy2(old / name, out / name)
    before = {name: (out / name).read_bytes() for name in ("intro", "intro.elf")}
    temp = tmp_path / "tmp"
    temp.mkdir()
    status = _release_until(out, "packing", stop, temp, "--set", "earth.fraction=0.4")
    assert status == (128 + stop if stop == signal.SIGTERM else -stop)
    assert {name: (out / name).read_bytes() for name in before} == before
    assert list(temp.iterdir()) == []  # nothing in the temporary folder
    left = list(out.glob(".intro-build-*"))
    assert left == [] if stop == signal.SIGTERM else len(left) == 1  # SIGKILL: no cleanup...
    if left:  # ...but the next build removes it
        rerun = [sys.executable, "-m", "sandbox", "release", "--out", str(out)]
        subprocess.run([*rerun, "--set", "earth.fraction=0.4"], check=True, timeout=600)
        assert not list(out.glob(".intro-build-*"))
        assert (out / "intro").read_bytes() != before["intro"]


def _break_shader(root: Path) -> None:
    sun = root / "shaders" / "objects" / "sun.frag"
    sun.write_text(sun.read_text().replace("void main() {", "void main() {\n    nonsense;", 1))


def _break_scene(root: Path) -> None:
    scene = root / "scenes" / "02_departure.toml"
    scene.write_text(scene.read_text() + "\n[[objects]\n")


def _break_preset(root: Path) -> None:
    preset = root / "presets" / "default.toml"
    preset.write_text(preset.read_text().replace("fraction = 0.3", 'fraction = "lots"', 1))


@pytest.mark.parametrize("breaks", [_break_shader, _break_scene, _break_preset])
def test_a_broken_project_is_refused_with_checks_lines_before_compiling(
    breaks, tmp_path, capsys, monkeypatch
):
    root = new_project(tmp_path / "intro").root
    breaks(root)
    assert main(["check", str(root), "--quiet"]) == 1
    check_lines = capsys.readouterr().err.splitlines()
    assert check_lines and all(": " in line for line in check_lines[:1])

    def no_compiling(*args, **kwargs):
        raise AssertionError("compiled a refused project")

    monkeypatch.setattr(build, "compile_player", no_compiling)
    out = tmp_path / "dist"
    assert main(["release", str(root), "--out", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1].startswith("error: ") and "nothing was compiled" in err[-1]
    refused = [line for line in err if not line.startswith(("[", "error: "))]
    assert refused == check_lines
    assert not (out / "intro").exists() and not (out / "intro.elf").exists()


def test_over_the_limit_exits_1_with_the_table(tmp_path):
    out = tmp_path / "dist"
    command = [sys.executable, "-m", "sandbox", "release", "--out", str(out), "--limit", "4096"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert result.returncode == 1, result.stderr
    assert "OVER THE LIMIT by" in result.stdout and "of 4,096" in result.stdout
    rows = table_rows(result.stdout)
    assert rows["total (intro)"][0] == (out / "intro").stat().st_size > 4096
    assert "render" in rows and "code + ELF" in rows


def test_missing_compiler_names_the_package(tmp_path, capsys, monkeypatch):
    bare = tmp_path / "bin"  # a PATH with the shell tools but no gcc
    bare.mkdir()
    for tool in ("sh", "strip"):
        (bare / tool).symlink_to(shutil.which(tool))
    monkeypatch.setenv("PATH", str(bare))
    assert main(["release", "--out", str(tmp_path / "dist")]) == 2
    err = capsys.readouterr().err
    assert "gcc not found: install the Debian package gcc" in err and "Traceback" not in err


def test_missing_header_names_the_package(tmp_path):
    player = tmp_path / "player"
    player.mkdir()
    for header in PLAYER_DIR.rglob("*.h"):
        (player / header.relative_to(PLAYER_DIR)).parent.mkdir(exist_ok=True)
        shutil.copy(header, player / header.relative_to(PLAYER_DIR))
    source = (PLAYER_DIR / "platform/linux.c").read_text()
    # As on a machine without libasound2-dev: its header is not there.
    missing = source.replace("<alsa/asoundlib.h>", "<alsa/asoundlib_not_installed.h>")
    assert missing != source
    (player / "platform/linux.c").write_text(missing)
    data = tmp_path / "intro_data.c"
    data.write_text('#include "data/data.h"\n')
    with pytest.raises(SandboxError) as caught:
        compile_player(data, tmp_path / "intro", player_dir=player)
    message = str(caught.value)
    assert message.startswith("alsa/asoundlib_not_installed.h is missing: install the Debian "
                              "package libasound2-dev")  # fmt: skip
