"""ChangeWatcher on real files: every editor save pattern gives one report of the final content."""

from __future__ import annotations

import os
import shutil
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from sandbox.files.watch import SETTLE_S, ChangeWatcher, is_temp_file

QUIET_S = SETTLE_S + 0.15  # no report within this long after the last one: the save is over


def read(path: Path) -> str | None:
    try:
        return path.read_text()
    except FileNotFoundError:
        return None


def collect(
    watcher: ChangeWatcher, save: Callable[[], None] | None = None, first_timeout: float = 1.5
) -> list[dict[Path, str | None]]:
    """Run `save` on another thread while this one waits on the watcher like the app's frame
    loop does; every report until the watcher stays quiet, with the content seen when reported."""
    thread = threading.Thread(target=save) if save else None
    if thread:
        thread.start()
    reports = []
    changed = watcher.wait(first_timeout)
    while True:
        if changed:
            reports.append({path: read(path) for path in changed})
        # Over only after a whole quiet wait that began once the save had ended (a save's
        # last report comes up to a debounce after its last write).
        saving = thread is not None and thread.is_alive()
        changed = watcher.wait(QUIET_S)
        if not changed and not saving:
            break
    if thread:
        thread.join()
    return reports


@pytest.fixture
def root(tmp_path: Path) -> Path:
    shaders = tmp_path / "shaders"
    (shaders / "lib").mkdir(parents=True)
    (shaders / "lib/noise.glsl").write_text("float noise;\n")
    (shaders / "planet.frag").write_text("#version 330\nvoid main() {}\n")
    return shaders


@pytest.fixture
def watcher(root: Path) -> Iterator[ChangeWatcher]:
    with ChangeWatcher([root]) as w:
        yield w


def test_write_in_place(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"

    def save() -> None:
        with target.open("w") as f:  # several writes for one save
            f.write("#version 330\n")
            f.flush()
            time.sleep(0.01)
            f.write("void main() { /* new */ }\n")

    assert collect(watcher, save) == [
        {target.resolve(): "#version 330\nvoid main() { /* new */ }\n"}
    ]


def test_unchanged_save_reports_nothing(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"

    def save() -> None:
        target.write_text(target.read_text())
        os.utime(target)

    assert collect(watcher, save, first_timeout=QUIET_S) == []


def test_vim_backup_rename_and_write(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "lib/noise.glsl"
    probe = root / "lib/4913"  # vim checks that it may create files in the folder
    backup = root / "lib/noise.glsl~"

    def save() -> None:
        probe.write_text("")
        probe.unlink()
        target.rename(backup)
        target.write_text("float noise = 2.0;\n")
        backup.unlink()

    assert collect(watcher, save) == [{target.resolve(): "float noise = 2.0;\n"}]


def test_temp_file_renamed_over_target(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"
    temp = root / "planet.frag.tmp"

    def save() -> None:
        temp.write_text("#version 330\n// atomic\n")
        os.replace(temp, target)

    assert collect(watcher, save) == [{target.resolve(): "#version 330\n// atomic\n"}]


def test_jetbrains_safe_write(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"
    temp = root / "planet.frag___jb_tmp___"
    old = root / "planet.frag___jb_old___"

    def save() -> None:
        temp.write_text("#version 330\n// jb\n")
        target.rename(old)
        temp.rename(target)
        old.unlink()

    assert collect(watcher, save) == [{target.resolve(): "#version 330\n// jb\n"}]


def test_delete_then_create(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"

    def save() -> None:
        target.unlink()
        time.sleep(0.08)  # past the debounce window: the absence must be seen as transient
        target.write_text("#version 330\n// recreated\n")

    assert collect(watcher, save) == [{target.resolve(): "#version 330\n// recreated\n"}]


def test_truncate_then_write(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"

    def save() -> None:
        with target.open("r+") as f:
            f.truncate(0)
            f.flush()
            time.sleep(0.08)  # past the debounce window while empty
            f.write("#version 330\n// rewritten\n")

    assert collect(watcher, save) == [{target.resolve(): "#version 330\n// rewritten\n"}]


def test_burst_of_writes_ends_on_final_content(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"

    def save() -> None:
        for i in range(50):
            target.write_text(f"#version 330\n// {i}\n")
            time.sleep(0.004)

    reports = collect(watcher, save)
    assert 1 <= len(reports) <= 3
    assert reports[-1] == {target.resolve(): "#version 330\n// 49\n"}


def test_transient_empty_file_is_not_reported_empty(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"

    def save() -> None:
        target.write_text("")
        time.sleep(0.09)
        target.write_text("#version 330\n// good\n")

    reports = collect(watcher, save)
    assert reports == [{target.resolve(): "#version 330\n// good\n"}]


def test_file_that_stays_empty_is_reported(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "planet.frag"
    assert collect(watcher, lambda: target.write_text("")) == [{target.resolve(): ""}]


def test_deleted_file_is_reported(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "lib/noise.glsl"
    assert collect(watcher, target.unlink) == [{target.resolve(): None}]


def test_temp_files_never_reported(root: Path, watcher: ChangeWatcher) -> None:
    names = [".planet.frag.swp", "planet.frag~", "4913", ".#planet.frag", "x___jb_tmp___"]

    def save() -> None:
        for name in names:
            (root / name).write_text("junk")
        (root / "lib/a.glsl___jb_old___").write_text("junk")

    assert collect(watcher, save, first_timeout=QUIET_S) == []
    assert all(is_temp_file(Path(n)) for n in names)
    assert not is_temp_file(Path("noise.glsl"))


def test_new_file_in_new_folder(root: Path, watcher: ChangeWatcher) -> None:
    target = root / "textures/sun.frag"

    def save() -> None:
        target.parent.mkdir()
        target.write_text("#version 330\n")

    assert collect(watcher, save) == [{target.resolve(): "#version 330\n"}]


def test_folder_renamed_away_and_back(root: Path, watcher: ChangeWatcher, tmp_path: Path) -> None:
    lib = root / "lib"
    target = lib / "noise.glsl"
    for away in (root / "lib.old", tmp_path / "outside"):  # inside the watched tree, then out
        lib.rename(away)
        away.rename(lib)
        collect(watcher, first_timeout=QUIET_S)  # whatever the round trip reported, it is over
        content = f"float noise = {away.name!r};\n"
        assert collect(watcher, lambda c=content: target.write_text(c)) == [
            {target.resolve(): content}
        ]


def test_root_deleted_and_recreated(root: Path, watcher: ChangeWatcher) -> None:
    gone = collect(watcher, lambda: shutil.rmtree(root))
    assert set().union(*gone) == {
        (root / "planet.frag").resolve(),
        (root / "lib/noise.glsl").resolve(),
    }
    target = root / "planet.frag"

    def save() -> None:
        root.mkdir()
        target.write_text("#version 330\n// back\n")

    assert collect(watcher, save) == [{target.resolve(): "#version 330\n// back\n"}]


def test_ignore_callable(root: Path) -> None:
    target = root / "planet.frag"

    def save() -> None:
        (root / "shot.png").write_bytes(b"png")
        target.write_text("#version 330\n// seen\n")

    with ChangeWatcher([root], ignore=lambda p: p.suffix == ".png") as w:
        assert collect(w, save) == [{target.resolve(): "#version 330\n// seen\n"}]


# Longer than any test waits: a report that comes at all came from a close or a rename. The
# tests poll for what must come (a loaded machine delivers events late) and never time a report.
HOUR_S = 3600.0
ARRIVES_S = 30.0  # how long a report that must come is waited for


def test_close_after_write_is_reported_at_once(root: Path) -> None:
    target = root / "planet.frag"
    with ChangeWatcher([root], debounce_s=HOUR_S) as w:
        target.write_text("#version 330\n// closed\n")
        assert w.wait(ARRIVES_S) == {target.resolve()}
        assert w.wait(QUIET_S) == set()  # and only once


def test_rename_into_place_is_reported_at_once(root: Path) -> None:
    target = root / "planet.frag"
    temp = root / "planet.frag.tmp"
    with ChangeWatcher([root], debounce_s=HOUR_S) as w:
        temp.write_text("#version 330\n// renamed\n")
        os.replace(temp, target)
        assert w.wait(ARRIVES_S) == {target.resolve()}
        assert target.read_text() == "#version 330\n// renamed\n"
        assert w.wait(QUIET_S) == set()


def test_write_without_close_waits_for_the_debounce(root: Path) -> None:
    """An editor that keeps the file open: reported once quiet, not again when it closes."""
    target = root / "planet.frag"
    with ChangeWatcher([root], debounce_s=HOUR_S) as w, target.open("w") as f:
        f.write("#version 330\n// open\n")
        f.flush()
        assert w.wait(QUIET_S) == set()  # no close: only the (hour-long) debounce could report
    with ChangeWatcher([root], debounce_s=0.2) as w, target.open("w") as f:
        f.write("#version 330\n// open again\n")
        f.flush()
        assert w.wait(ARRIVES_S) == {target.resolve()}  # the debounce did, once quiet
        assert target.read_text() == "#version 330\n// open again\n"
        f.close()
        assert collect(w, first_timeout=QUIET_S) == []  # closing changed nothing


def test_quick_saves_after_a_close_are_coalesced(root: Path) -> None:
    """The first save is reported at once (by its close); saves that follow it within the
    debounce are one burst, reported once it is over: one more report, of the last content."""
    target = root / "planet.frag"
    burst_debounce = 4.0  # far longer than a loaded machine takes to report the first save
    with ChangeWatcher([root], debounce_s=burst_debounce) as w:
        target.write_text("#version 330\n// 0\n")
        reports = [w.wait(ARRIVES_S)]
        for index in range(1, 5):
            target.write_text(f"#version 330\n// {index}\n")
        while changed := w.wait(burst_debounce + QUIET_S):
            reports.append(changed)
    assert reports == [{target.resolve()}, {target.resolve()}]
    assert target.read_text() == "#version 330\n// 4\n"
