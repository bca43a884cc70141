"""Nothing lost: a killed save, a full disk, a shader folder renamed away and back, a scene file
deleted while loaded — each leaves the person's work intact and the loaders usable.

(The watcher's side of a folder renamed away and back is in test_watch.py.)
"""

from __future__ import annotations

import errno
import os
import random
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from sandbox.audio.midi import load_midi
from sandbox.core.atomic import STALE_TEMP_S, remove_stale_temps, write_atomic
from sandbox.core.errors import SceneError, ShaderSourceError
from sandbox.core.params import ParamSpec, Registry
from sandbox.files.presets import load_preset, save_preset
from sandbox.files.scenes import load_scenes, validate_scenes
from sandbox.files.watch import is_temp_file
from sandbox.gl.source import IncludeError, expand

REPO = Path(__file__).resolve().parents[2]
# The bundled scenes time events in bar:beat: they load with the bundled music's tempo map.
BAR_BEAT = load_midi(REPO / "music" / "theme.mid").tempo_map.bar_beat_to_seconds


def registry(fraction: float) -> Registry:
    reg = Registry()
    reg.declare(ParamSpec("earth.fraction", "float", 0.5, 0.0, 1.0))
    # Enough ids that the file takes more than one write() to land on disk.
    reg.declare_all(ParamSpec(f"g{i}.value", "float", float(i)) for i in range(400))
    reg.set("earth.fraction", fraction)
    return reg


# The child saves OLD/NEW presets alternately, forever; `hook` makes one step of the save sleep,
# after saying so, so that the parent's SIGKILL lands exactly inside that step.
CHILD = textwrap.dedent(
    """
    import os, sys, time
    sys.path.insert(0, {tests!r})
    from pathlib import Path
    from test_nothing_lost import registry
    from sandbox.files.presets import save_preset

    path, hook = Path(sys.argv[1]), sys.argv[2]
    def stall(*args):
        print("inside", flush=True)
        time.sleep(30)

    class HalfWritten:  # os.fdopen's file: half the bytes reach the temp file, then a stall
        def __init__(self, fd, mode):
            self.fd = fd
        def __enter__(self):
            return self
        def __exit__(self, *exc):
            os.close(self.fd)
        def write(self, data):
            os.write(self.fd, data[: len(data) // 2])
            stall()

    if hook == "write":
        os.fdopen = HalfWritten
    elif hook != "none":
        setattr(os, hook, stall)
    registries = [registry(0.25), registry(0.75)]
    print("saving", flush=True)
    i = 0
    while True:
        save_preset(path, registries[i % 2])
        i += 1
    """
)


def start_child(path: Path, hook: str) -> subprocess.Popen[str]:
    script = CHILD.format(tests=str(Path(__file__).parent))
    return subprocess.Popen(
        [sys.executable, "-c", script, str(path), hook],
        stdout=subprocess.PIPE,
        text=True,
        cwd=REPO,
    )


def kill(child: subprocess.Popen[str]) -> None:
    child.send_signal(signal.SIGKILL)
    child.wait(timeout=10)


@pytest.mark.parametrize("hook", ["write", "fsync", "replace", "none"])
def test_killed_save_leaves_old_or_new_file_whole(tmp_path: Path, hook: str) -> None:
    path = tmp_path / "p.toml"
    save_preset(path, registry(0.5))
    texts = {
        0.5: path.read_text(),
        **{f: _text_of(tmp_path, registry(f)) for f in (0.25, 0.75)},
    }
    rng = random.Random(hook)
    for attempt in range(3 if hook != "none" else 6):
        child = start_child(path, hook)
        assert child.stdout is not None
        marker = "inside" if hook != "none" else "saving"
        watchdog = threading.Timer(20.0, child.kill)  # a child that never gets there: fail
        watchdog.start()
        while child.stdout.readline().strip() != marker:
            assert child.poll() is None, "the child died (or stalled) before saving"
        watchdog.cancel()
        if hook == "none":
            time.sleep(rng.uniform(0.0, 0.05))  # anywhere in the save loop
        kill(child)
        content = path.read_text()
        assert content in texts.values(), f"torn file after kill {attempt} ({hook})"
        assert load_preset(path, registry(0.5)).values["earth.fraction"] in texts
    leftovers = [p for p in tmp_path.iterdir() if p.name.startswith(".p.toml.")]
    if hook in ("write", "fsync", "replace"):
        assert leftovers, "a save killed mid-way leaves its temp file (and only that)"
    for temp in leftovers:  # never mistaken for a preset or a change to show
        assert is_temp_file(temp) and temp.suffix == ".tmp"
    assert sorted(p.name for p in tmp_path.glob("*.toml")) == ["p.toml"]
    # A young temp file may be another save in progress: the next save keeps it...
    save_preset(path, registry(0.5))
    assert all(p.exists() for p in leftovers)
    # ...and removes it once it is stale.
    old = time.time() - STALE_TEMP_S - 1
    for temp in leftovers:
        os.utime(temp, (old, old))
    save_preset(path, registry(0.5))
    assert [p.name for p in tmp_path.iterdir() if p.name != "p.toml" and "p.toml" in p.name] == []
    assert path.read_text() == texts[0.5]


def _text_of(folder: Path, reg: Registry) -> str:
    probe = folder / "probe" / "p.toml"
    save_preset(probe, reg)
    text = probe.read_text()
    shutil.rmtree(probe.parent)
    return text


def test_stale_temp_cleanup_touches_only_temps_of_that_file(tmp_path: Path) -> None:
    target = tmp_path / "a.toml"
    names = [".a.toml.abcd1234.tmp", ".a.toml.x.abcd1234.tmp", ".b.toml.abcd1234.tmp", "a.toml.tmp"]
    old = time.time() - STALE_TEMP_S - 1
    for name in names:
        (tmp_path / name).write_text("x")
        os.utime(tmp_path / name, (old, old))
    assert remove_stale_temps(target) == [tmp_path / names[0]]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names[1:])


class FullDisk:
    """A file object for os.fdopen that writes `room` bytes, then fails as a full disk does."""

    def __init__(self, fd: int, room: int):
        self.fd, self.room = fd, room

    def write(self, data: bytes) -> int:
        os.write(self.fd, data[: self.room])
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __enter__(self) -> FullDisk:
        return self

    def __exit__(self, *exc: object) -> None:
        os.close(self.fd)


@pytest.mark.parametrize("room", [0, 1, 4096])
def test_full_disk_keeps_the_old_preset_and_the_values(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, room: int
) -> None:
    path = tmp_path / "p.toml"
    save_preset(path, registry(0.5))
    before = path.read_bytes()
    work = registry(0.9)
    with monkeypatch.context() as patch:
        patch.setattr(os, "fdopen", lambda fd, mode: FullDisk(fd, room))
        with pytest.raises(OSError) as info:
            save_preset(path, work)
    assert info.value.errno == errno.ENOSPC  # the panel shows it; the save can be retried
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["p.toml"]  # the partial temp is gone
    assert work.get("earth.fraction") == 0.9  # the unsaved work is still in memory
    save_preset(path, work)  # space again: the retry saves it
    assert load_preset(path, registry(0.5)).values["earth.fraction"] == 0.9


def test_full_disk_on_a_first_save_leaves_no_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "new" / "p.toml"
    monkeypatch.setattr(os, "fdopen", lambda fd, mode: FullDisk(fd, 10))
    with pytest.raises(OSError):
        write_atomic(path, "schema = 1\n")
    assert list(path.parent.iterdir()) == []


# -- a shader folder renamed away and back --------------------------------------------------------


def test_shader_folder_renamed_away_and_back(tmp_path: Path) -> None:
    project = tmp_path / "project"
    shutil.copytree(REPO / "shaders", project / "shaders")
    root = project / "shaders/objects/planet.vert"
    before = expand(root, project)
    lib = project / "shaders/lib"
    for away in (project / "shaders/lib.old", tmp_path / "elsewhere"):
        lib.rename(away)
        with pytest.raises(ShaderSourceError, match="not found") as info:
            expand(root, project)
        assert info.value.path == str(root.resolve())  # the directive that needs the folder
        assert isinstance(info.value, IncludeError)
        assert (lib / "noise.glsl").resolve() in info.value.paths  # so its return is noticed
        away.rename(lib)
        assert expand(root, project) == before


# -- a scene file deleted while loaded ------------------------------------------------------------


@pytest.fixture
def scenes(tmp_path: Path) -> Path:
    folder = tmp_path / "scenes"
    shutil.copytree(REPO / "scenes", folder)
    return folder


def test_scene_file_deleted_between_loads(scenes: Path) -> None:
    good = load_scenes(scenes, BAR_BEAT)
    files = sorted(scenes.glob("*.toml"))
    assert len(files) >= 2
    at = (good.start + good.end) / 2
    expected = good.evaluate(at)
    files[-1].unlink()
    shorter = load_scenes(scenes, BAR_BEAT)  # the others still make a timeline
    assert [s.path for s in shorter.scenes] == [str(p) for p in files[:-1]]
    assert validate_scenes(scenes) == []
    for path in files[:-1]:
        path.unlink()
    with pytest.raises(SceneError, match="no scene files"):
        load_scenes(scenes, BAR_BEAT)
    assert good.evaluate(at) == expected  # the caller's last good timeline is untouched


def test_scene_file_deleted_while_being_read(scenes: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    good = load_scenes(scenes, BAR_BEAT)
    expected = good.evaluate(good.end / 2)
    victim = sorted(scenes.glob("*.toml"))[1]
    real_read = Path.read_bytes

    def deleted_first(self: Path) -> bytes:  # listed by glob, gone by the time it is read
        if self == victim and victim.exists():
            victim.unlink()
        return real_read(self)

    monkeypatch.setattr(Path, "read_bytes", deleted_first)
    with pytest.raises(SceneError, match="file not found") as info:
        load_scenes(scenes, BAR_BEAT)
    assert info.value.path == str(victim)
    assert [p.path for p in info.value.problems] == [str(victim)]
    assert good.evaluate(good.end / 2) == expected
