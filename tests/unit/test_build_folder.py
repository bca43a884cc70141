"""The release's build folder (`sandbox/release/build.py`): a build removes only the folders it
can prove were made by a build of ours that is gone (a marker inside naming host, boot and pid,
and nothing inside but what the marker says we write); a person's folder that merely starts with
`.intro-build-`, a build in progress on another machine sharing the folder, or a folder of ours
that something else was put into is left, with a message naming it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from sandbox.release import build
from sandbox.release.build_folder import MARKER


def _dead_pid() -> int:
    """The id of a process that has ended (and been reaped)."""
    child = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                           capture_output=True, text=True, check=True)  # fmt: skip
    return int(child.stdout)


def _killed_build(out: Path, **marker_changes: object) -> Path:
    """A build folder as a build that was SIGKILLed leaves it, with `marker_changes` applied."""
    notes: list[str] = []
    with build.build_folder(out, notes.append) as work:
        (work / "data_params.c").write_text("int x;\n")
        folder = work.parent
        marker = json.loads((folder / MARKER).read_text())
        copy = out / (folder.name + "-copy")
        os.rename(folder, copy)  # what a SIGKILL leaves: the cleanup below never sees it
        folder.mkdir()
    marker.update({"pid": _dead_pid(), **marker_changes})
    (copy / MARKER).write_text(json.dumps(marker))
    return copy


def test_a_persons_folder_named_like_a_build_folder_is_left_with_a_message(tmp_path):
    out = tmp_path / "o"
    notes_dir = out / ".intro-build-notes"
    notes_dir.mkdir(parents=True)
    (notes_dir / "todo.txt").write_text("precious\n")
    (out / ".intro-build-123456789").mkdir()  # a suffix that is no live pid, still not ours
    messages: list[str] = []
    with build.build_folder(out, messages.append) as work:
        assert work.is_dir()
    assert (notes_dir / "todo.txt").read_text() == "precious\n"
    assert (out / ".intro-build-123456789").is_dir()
    assert any(".intro-build-notes" in m and "left" in m for m in messages), messages
    assert sorted(p.name for p in out.iterdir()) == [".intro-build-123456789", ".intro-build-notes"]


def test_a_folder_of_a_killed_build_of_ours_is_removed(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    stale = _killed_build(out)
    messages: list[str] = []
    with build.build_folder(out, messages.append):
        pass
    assert not stale.exists()
    assert list(out.iterdir()) == []


def test_a_build_on_another_machine_is_left(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    other = _killed_build(out, host="some-other-host")
    messages: list[str] = []
    with build.build_folder(out, messages.append):
        pass
    assert (other / "work" / "data_params.c").exists()
    assert any(other.name in m and "some-other-host" in m for m in messages), messages


def test_a_killed_build_of_an_earlier_boot_is_removed(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    stale = _killed_build(out, boot_id="00000000-0000-0000-0000-000000000000", pid=os.getpid())
    with build.build_folder(out, lambda _m: None):
        pass
    assert not stale.exists()


def test_a_folder_of_ours_with_something_else_in_it_is_left(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    stale = _killed_build(out)
    (stale / "mine.txt").write_text("keep me\n")
    messages: list[str] = []
    with build.build_folder(out, messages.append):
        pass
    assert (stale / "mine.txt").read_text() == "keep me\n"
    assert any("mine.txt" in m for m in messages), messages


def test_a_finished_build_leaves_no_folder_and_what_a_person_put_in_it(tmp_path):
    out = tmp_path / "o"
    messages: list[str] = []
    out.mkdir()
    with build.build_folder(out, messages.append) as work:
        (work / "intro").write_bytes(b"x")
        (work.parent / "dropped-in.txt").write_text("not the build's\n")
        folder = work.parent
    assert (folder / "dropped-in.txt").exists()
    assert not (folder / "work").exists()
    assert any("dropped-in.txt" in m for m in messages), messages
