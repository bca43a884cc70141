"""`sandbox events` against scene files a person's set-up makes awkward (issue 29): links out of
the project refused as `check` does, a link inside the project edited through (the real file
written and named, the link kept), a read-only file refused, an editor's save between reading
and replacing kept, and the repository's own scenes edited only with a warning."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from sandbox import cli
from sandbox.core.project import Project, bundled_project_dir
from sandbox.files import scene_edit


def run(capsys, *words: str) -> tuple[int, str, str]:
    status = cli.main(["events", *words])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_a_scene_linked_out_of_the_project_is_refused_unread(intro: Project, capsys, tmp_path):
    scene = intro.scenes / "01_sunrise.toml"
    elsewhere = tmp_path / "elsewhere.toml"
    elsewhere.write_text(scene.read_text())
    scene.unlink()
    scene.symlink_to(elsewhere)
    before = elsewhere.read_text()
    status, out, err = run(capsys, str(intro.root))
    assert status != 0 and "outside the project" in err and "sunrise:1" not in out
    status, out, err = run(capsys, "set", str(intro.root), "sunrise:1", "start=2")
    assert status != 0 and "outside the project" in err
    assert scene.is_symlink() and elsewhere.read_text() == before


def test_a_link_inside_the_project_writes_the_real_file(intro: Project, capsys):
    scene = intro.scenes / "01_sunrise.toml"
    real = intro.scenes / "real.txt"
    scene.rename(real)
    scene.symlink_to("real.txt")
    before = real.read_text()
    status, out, err = run(capsys, "set", str(intro.root), "sunrise:1", "start=0.5")
    assert status == 0, err
    assert scene.is_symlink() and os.readlink(scene) == "real.txt"
    assert real.read_text() != before and "start = 0.5" in real.read_text()
    assert "wrote scenes/real.txt" in out


def test_a_read_only_scene_file_is_refused(intro: Project, capsys):
    scene = intro.scenes / "01_sunrise.toml"
    before = scene.read_text()
    scene.chmod(0o444)
    status, _, err = run(capsys, "set", str(intro.root), "sunrise:1", "start=0.5")
    assert status != 0 and "read-only" in err and "nothing written" in err
    assert scene.read_text() == before
    assert stat.S_IMODE(scene.stat().st_mode) == 0o444


def test_an_editors_save_between_read_and_replace_is_kept(intro: Project, capsys, monkeypatch):
    scene = intro.scenes / "01_sunrise.toml"
    original = scene_edit.edit_event
    saves = []

    def edit_while_an_editor_saves(text: str, path: Path, *args, **kwargs) -> str:
        new = original(text, path, *args, **kwargs)
        if not saves:  # the person's editor saves while our edit is being made
            saves.append(1)
            path.write_text(text.replace("# The post chain", "# The editor's comment", 1))
        return new

    monkeypatch.setattr(scene_edit, "edit_event", edit_while_an_editor_saves)
    status, out, err = run(capsys, "set", str(intro.root), "sunrise:1", "start=0.5")
    text = scene.read_text()
    assert "# The editor's comment" in text  # the editor's save is not lost
    assert status == 0 and "start = 0.5" in text  # and the edit made again on it
    assert "changed on disk while it was being edited" in err and "wrote" in out
    assert len(saves) == 1


def test_no_project_in_a_source_checkout_warns_before_editing_its_scenes(capsys, monkeypatch):
    monkeypatch.chdir(Path("/"))
    root = bundled_project_dir()
    scene = root / "scenes" / "01_sunrise.toml"
    before = scene.read_bytes()
    status, _, err = run(capsys, "set", "sunrise:1", "start=9999")  # refused: nothing written
    assert status != 0
    assert "warning" in err and "sandbox new DIR" in err
    assert scene.read_bytes() == before
