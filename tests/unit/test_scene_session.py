"""The scene session: unsaved texts, atomic saves the watcher does not report, conflicts with
outside saves (keep mine / take theirs, the other version kept beside the file), failed writes
kept and retried, and the scene loader skipping the kept versions."""

from __future__ import annotations

import errno
import time
from pathlib import Path

import pytest

from sandbox.audio.midi import load_midi
from sandbox.core.project import Project
from sandbox.files import scene_session
from sandbox.files import scenes as scenes_module
from sandbox.files.scene_session import SceneSession, conflict_path
from sandbox.files.scenes import load_scenes
from sandbox.files.watch import ChangeWatcher
from sandbox.live.timeline_editor import EventKey


def sunrise(intro: Project) -> Path:
    return intro.scenes / "01_sunrise.toml"


def test_edits_stay_in_memory_until_saved(intro: Project):
    path = sunrise(intro)
    disk = path.read_bytes()
    session = SceneSession(intro.scenes)
    text = session.text(path)
    assert text.encode() == disk and not session.unsaved()
    session.set_text(path, text.replace("end = 11.0", "end = 12.0"))
    assert session.is_unsaved(path) and path.read_bytes() == disk
    assert session.save(path) and not session.unsaved()
    assert path.read_bytes() == text.replace("end = 11.0", "end = 12.0").encode()


def test_our_own_save_is_not_reported_by_the_watcher_but_an_outside_one_is(intro: Project):
    path = sunrise(intro)
    with ChangeWatcher([intro.scenes]) as watcher:
        session = SceneSession(intro.scenes, watcher.expect)
        text = session.text(path)
        session.set_text(path, text.replace("end = 11.0", "end = 12.5"))
        assert session.save(path)
        assert watcher.wait(1.0) == set(), "our own save came back as a change"
        path.write_text(text.replace("end = 11.0", "end = 13.0"))  # someone else's save
        assert watcher.wait(5.0) == {path}


def test_an_outside_save_without_unsaved_edits_is_taken(intro: Project):
    path = sunrise(intro)
    session = SceneSession(intro.scenes)
    text = session.text(path)
    theirs = text.replace("end = 11.0", "end = 14.0")
    path.write_text(theirs)
    revision = session.revision
    assert session.disk_changed(path) == "reloaded"
    assert session.text(path) == theirs and session.revision > revision
    assert session.disk_changed(path) == "same"


@pytest.mark.parametrize("keep_mine", [True, False])
def test_an_outside_save_under_unsaved_edits_is_a_conflict_and_nothing_is_lost(
    intro: Project, keep_mine: bool
):
    path = sunrise(intro)
    session = SceneSession(intro.scenes)
    text = session.text(path)
    mine = text.replace("end = 11.0", "end = 12.0")
    theirs = text.replace("end = 11.0", "end = 17.0")
    session.set_text(path, mine)
    path.write_text(theirs)
    assert session.disk_changed(path) == "conflict"
    assert session.conflicts[path].mine == mine and session.conflicts[path].theirs == theirs
    assert not session.save(path) and path.read_text() == theirs, "nothing written meanwhile"
    kept = session.resolve(path, keep_mine)
    assert kept == path.with_name("01_sunrise.conflict.toml")
    assert path.read_text() == (mine if keep_mine else theirs)
    assert kept.read_text() == (theirs if keep_mine else mine)
    assert session.text(path) == path.read_text() and not session.unsaved()
    assert not session.conflicts
    # The kept version beside the scenes is not a scene: the intro still loads.
    tempo = load_midi(intro.music_file).tempo_map
    assert len(load_scenes(intro.scenes, tempo.bar_beat_to_seconds).scenes) == 4


def test_an_outside_save_found_at_save_time_is_a_conflict(intro: Project):
    """The watcher reports a save some tens of ms late: a save in between must not
    overwrite it."""
    path = sunrise(intro)
    session = SceneSession(intro.scenes)
    text = session.text(path)
    session.set_text(path, text.replace("end = 11.0", "end = 12.0"))
    path.write_text(text.replace("end = 11.0", "end = 18.0"))
    assert not session.save(path)
    assert path in session.conflicts and "end = 18.0" in path.read_text()


def test_a_deleted_file_under_unsaved_edits_can_be_written_back(intro: Project):
    path = sunrise(intro)
    session = SceneSession(intro.scenes)
    mine = session.text(path).replace("end = 11.0", "end = 12.0")
    session.set_text(path, mine)
    path.unlink()
    assert session.disk_changed(path) == "conflict"
    assert session.conflicts[path].theirs is None
    assert session.resolve(path, keep_mine=True) is None  # nothing else to keep
    assert path.read_text() == mine


def test_conflict_files_get_free_names(tmp_path: Path):
    path = tmp_path / "01_a.toml"
    first = conflict_path(path)
    first.write_text("x")
    assert first.name == "01_a.conflict.toml"
    assert conflict_path(path).name == "01_a.2.conflict.toml"


def test_a_failed_write_keeps_the_edit_and_is_retried(intro: Project, monkeypatch):
    path = sunrise(intro)
    disk = path.read_text()
    session = SceneSession(intro.scenes)
    session.set_text(path, disk.replace("end = 11.0", "end = 12.0"))

    def full_disk(target: Path, data: object, *_check: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(scene_session, "write_atomic", full_disk)
    assert not session.save(path)
    assert "No space left" in session.write_errors[path] and session.is_unsaved(path)
    assert path.read_text() == disk
    monkeypatch.undo()
    rescued = session.rescue(intro.cache / "unsaved-scenes")
    assert [p.read_text() for p in rescued] == [session.text(path)]
    assert session.save_all() and not session.write_errors
    assert "end = 12.0" in path.read_text()


def test_the_text_is_read_byte_for_byte(intro: Project):
    path = sunrise(intro)
    path.write_bytes(path.read_bytes().replace(b"\n", b"\r\n"))
    session = SceneSession(intro.scenes)
    assert session.text(path).count("\r\n") == path.read_bytes().count(b"\r\n") > 100
    session.set_text(path, session.text(path) + "# one more\r\n")
    before = time.time()
    assert session.save(path)
    assert path.read_bytes().endswith(b"\r\n# one more\r\n") and path.stat().st_mtime >= before - 1


def test_the_timeline_comes_from_the_session_s_texts_each_parsed_once(intro: Project, monkeypatch):
    tempo = load_midi(intro.music_file).tempo_map
    session = SceneSession(intro.scenes)
    parsed: list[str] = []
    check = scenes_module._check_scene
    monkeypatch.setattr(
        scenes_module, "_check_scene", lambda path, *a: parsed.append(path.name) or check(path, *a)
    )
    first = session.load(tempo.bar_beat_to_seconds)
    assert len(parsed) == len(first.scenes) == 4
    again = session.load(tempo.bar_beat_to_seconds)  # nothing changed: nothing parsed
    assert len(parsed) == 4 and [s.name for s in again.scenes] == [s.name for s in first.scenes]
    path = sunrise(intro)
    session.set_text(path, session.text(path).replace('name = "sunrise"', 'name = "dawn"'))
    assert session.load(tempo.bar_beat_to_seconds).scenes[0].name == "dawn"
    assert parsed[4:] == ["01_sunrise.toml"]  # only the edited file


def test_a_drag_step_validates_its_edit_once_and_reads_no_file(scene_wb, monkeypatch):
    """The edit hands the Scene it validated to the session: the engine's timeline and the
    editor's rows take it, and the other scene files are neither read nor parsed again."""
    wb = scene_wb
    path = wb.engine.project.scenes / "04_earth.toml"
    key = EventKey(path, 3)
    row = wb.events.row(key)
    wb.events.begin_drag(key, "move", row.start)
    parsed: list[str] = []
    reads: list[str] = []
    check, read = scenes_module._check_scene, scene_session.read_text
    monkeypatch.setattr(
        scenes_module, "_check_scene", lambda p, *a: parsed.append(p.name) or check(p, *a)
    )
    monkeypatch.setattr(scene_session, "read_text", lambda p: reads.append(p.name) or read(p))
    loads = wb.engine.loads
    assert wb.events.drag_to(row.start + 1.0, 12.0, free=True)
    assert wb.events.row(key).start == pytest.approx(row.start + 1.0)  # the rows see it
    assert wb.engine.loads == loads + 1  # and the engine's timeline was rebuilt
    assert wb.engine.timeline.scenes[3].events != ()
    assert parsed == ["04_earth.toml"] and reads == []
    wb.events.end_drag()
