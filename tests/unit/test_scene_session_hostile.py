"""The window's scene saves (the scene session) against the same awkward files as `sandbox
events` (issue 29): a link inside the project written through (the link stays a link), a
read-only file refused with a message and kept, an outside save just before the replace
turned into a conflict instead of lost."""

from __future__ import annotations

import stat

from sandbox.core import atomic
from sandbox.core.project import Project
from sandbox.files.scene_session import SceneSession


def test_a_linked_scene_file_is_saved_through_the_link(intro: Project):
    link = intro.scenes / "01_sunrise.toml"
    real = intro.scenes / "real.txt"
    link.rename(real)
    link.symlink_to("real.txt")
    session = SceneSession(intro.scenes)
    text = session.text(link)
    session.set_text(link, text.replace("end = 11.0", "end = 12.0"))
    assert session.save(link)
    assert link.is_symlink() and "end = 12.0" in real.read_text()


def test_a_read_only_scene_file_is_not_rewritten(intro: Project):
    path = intro.scenes / "01_sunrise.toml"
    before = path.read_text()
    path.chmod(0o444)
    session = SceneSession(intro.scenes)
    session.set_text(path, before.replace("end = 11.0", "end = 12.0"))
    assert not session.save(path)
    assert "read-only" in session.write_errors[path]
    assert path.read_text() == before and stat.S_IMODE(path.stat().st_mode) == 0o444
    assert session.is_unsaved(path)  # the edit is kept, to save once the file is writable


def test_an_outside_save_just_before_the_replace_is_a_conflict(intro: Project, monkeypatch):
    path = intro.scenes / "01_sunrise.toml"
    session = SceneSession(intro.scenes)
    text = session.text(path)
    session.set_text(path, text.replace("end = 11.0", "end = 12.0"))
    theirs = text.replace("end = 11.0", "end = 13.0")
    real_fsync = atomic.os.fsync

    def editor_saves_meanwhile(fd):  # an editor's save lands while ours is being written
        monkeypatch.setattr(atomic.os, "fsync", real_fsync)
        path.write_text(theirs)
        return real_fsync(fd)

    monkeypatch.setattr(atomic.os, "fsync", editor_saves_meanwhile)
    assert not session.save(path)
    assert path.read_text() == theirs  # the editor's save is not lost
    conflict = session.conflicts[path]  # and ours waits for keep mine / take theirs
    assert conflict.theirs == theirs and "end = 12.0" in conflict.mine
    assert not list(intro.scenes.glob(".*.tmp"))
