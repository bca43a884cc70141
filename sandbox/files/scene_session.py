"""The scene files as the engine loads them and the live window edits them: texts in memory,
each parsed once, atomic saves, conflicts.

For each scene file it has read, the session keeps two texts: what the disk held when it last
read or wrote the file, and the current one (different while an edit is unsaved). `load`
makes the timeline of the current texts; each text is parsed once (an edit hands over the
Scene it validated), so a drag step parses only its own file and reads no other. A save
writes atomically and first tells the file watcher the content it is about to write, so our
own save is not taken for an outside change. A file that changed on disk under unsaved edits
(reported by the watcher, or found at save time) becomes a `Conflict`: nothing is written
until the person picks a side, and the side not taken is kept beside the file as
`<name>.conflict.toml` (which the scene loader skips). Pure file logic: no GL, no ImGui.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from sandbox.core.atomic import FileChanged, write_atomic
from sandbox.core.errors import Problem, SceneError
from sandbox.files.scenes import (
    CONFLICT_SUFFIX,
    BarBeat,
    ParsedScene,
    assemble_scenes,
    parsed_scene,
    scene_files,
    timeline_of,
)
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.model import Scene

ExpectWrite = Callable[[Path, bytes], None]


@dataclass(frozen=True)
class Conflict:
    """A scene file changed on disk (`theirs`; None: deleted) under unsaved edits (`mine`)."""

    path: Path
    mine: str
    theirs: str | None


def read_text(path: Path) -> str | None:
    """A file's text exactly as stored (no newline translation); None when it is missing."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise SceneError(f"cannot read: {exc.strerror}", path) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise SceneError("not UTF-8 text", path, line) from None


def _read_or_none(path: Path) -> str | None:
    try:
        return read_text(path)
    except SceneError:
        return None


def conflict_path(path: Path) -> Path:
    """A free name for the other version of `path`: `x.conflict.toml`, `x.2.conflict.toml`…"""
    candidate = path.with_name(f"{path.stem}{CONFLICT_SUFFIX}")
    number = 2
    while candidate.exists():
        candidate = path.with_name(f"{path.stem}.{number}{CONFLICT_SUFFIX}")
        number += 1
    return candidate


class SceneSession:
    """Texts of the scene files of `folder`, edited in memory and saved on request."""

    def __init__(self, folder: Path, expect_write: ExpectWrite | None = None):
        self.folder = folder
        self.expect_write = expect_write  # the watcher's `expect`, in the live window
        # Each file's last parse: (its text, the music's bar:beat reader, the result).
        self._parsed: dict[Path, tuple[str, BarBeat | None, ParsedScene]] = {}
        self.conflicts: dict[Path, Conflict] = {}
        self.write_errors: dict[Path, str] = {}
        self.revision = 0  # bumps whenever a current text changes
        self._disk: dict[Path, str | None] = {}
        self._text: dict[Path, str] = {}

    def paths(self) -> list[Path]:
        """The folder's scene files, in play order."""
        return scene_files(self.folder) if self.folder.is_dir() else []

    def text(self, path: Path) -> str:
        """The current text of a scene file (read from disk the first time)."""
        if path not in self._text:
            disk = read_text(path)
            if disk is None:
                raise SceneError("file not found", path)
            self._disk[path] = disk
            self._text[path] = disk
        return self._text[path]

    def set_text(
        self,
        path: Path,
        text: str,
        parsed: ParsedScene | None = None,
        bar_beat: BarBeat | None = None,
    ) -> None:
        """Make `text` the current (unsaved) text of `path`; `parsed` is that text validated
        with the music's `bar_beat` (what an edit of sandbox/files/scene_edit.py returns), so
        that it is not parsed again."""
        self.text(path)
        if parsed is not None:
            self._parsed[path] = (text, bar_beat, parsed)
        if self._text[path] != text:
            self._text[path] = text
            self.revision += 1

    def load(self, bar_beat: BarBeat | None) -> Timeline:
        """The timeline of the current texts (unsaved edits included), with the music's
        `bar_beat` reader; SceneError carrying every problem. A file is read from disk the
        first time and when the watcher reports it (`disk_changed`), and parsed again only
        when its text or the music changed."""
        return timeline_of(*assemble_scenes(self.folder, lambda path: self._scene(path, bar_beat)))

    def parse(self, path: Path, bar_beat: BarBeat | None) -> ParsedScene:
        """The current text of `path` parsed and validated (kept until the text or the music
        changes); raises SceneError when the file cannot be read."""
        text = self.text(path)
        known = self._parsed.get(path)
        if known is not None and known[0] == text and known[1] == bar_beat:
            return known[2]
        parsed = parsed_scene(text, path, bar_beat)
        self._parsed[path] = (text, bar_beat, parsed)
        return parsed

    def _scene(self, path: Path, bar_beat: BarBeat | None) -> tuple[Scene | None, list[Problem]]:
        try:
            parsed = self.parse(path, bar_beat)
        except SceneError as exc:
            return None, [exc.problem]
        return parsed.scene, parsed.problems

    def is_unsaved(self, path: Path) -> bool:
        return path in self._text and self._text[path] != self._disk.get(path)

    def unsaved(self) -> dict[Path, str]:
        """Every text that differs from the disk, by path."""
        return {p: t for p, t in self._text.items() if t != self._disk.get(p)}

    def save(self, path: Path) -> bool:
        """Write the current text of `path` if unsaved. False when it was not written: a
        conflict (see `conflicts`) or a failed write (see `write_errors`)."""
        if path in self.conflicts:
            return False
        if not self.is_unsaved(path):
            return True
        try:
            disk = read_text(path)
        except SceneError as exc:
            self.write_errors[path] = exc.message
            return False
        if disk != self._disk.get(path):  # an outside save the watcher has not reported yet
            self.conflicts[path] = Conflict(path, self._text[path], disk)
            return False
        return self._write(path, self._text[path])

    def save_all(self) -> bool:
        """`save` every unsaved file; True when all were written."""
        return all([self.save(path) for path in list(self.unsaved())])

    def disk_changed(self, path: Path) -> str:
        """The watcher reported `path`: "same" (nothing new), "reloaded" (no unsaved edits:
        the new text is taken), "conflict" (unsaved edits: see `conflicts`) or "untracked"."""
        if path not in self._text:
            return "untracked"
        try:
            disk = read_text(path)
        except SceneError:
            return "same"  # unreadable for now: the engine reports the file
        if disk == self._disk.get(path):
            return "same"
        if self.is_unsaved(path) or path in self.conflicts:
            self.conflicts[path] = Conflict(path, self._text[path], disk)
            return "conflict"
        self._take(path, disk)
        return "reloaded"

    def files_changed(self, changed: set[Path] | None = None) -> dict[Path, str]:
        """`disk_changed` for each scene file among the resolved paths `changed` (the
        watcher's), or for every file read so far when None (F5: read them all again);
        returns each one's answer."""
        tracked = dict.fromkeys([*self._text, *self.paths()])
        return {
            path: self.disk_changed(path)
            for path in tracked
            if changed is None or path.resolve() in changed or path in changed
        }

    def resolve(self, path: Path, keep_mine: bool) -> Path | None:
        """End the conflict of `path`: keep mine (written to the file) or take theirs (made
        current); the other version goes to a `.conflict.toml` beside it, whose path is
        returned (None when the other version is a deleted file). Raises OSError when a
        write fails; the conflict then stays."""
        conflict = self.conflicts[path]
        other = conflict.theirs if keep_mine else conflict.mine
        kept = None
        if other is not None:
            kept = conflict_path(path)
            write_atomic(kept, other)
        if keep_mine:
            del self.conflicts[path]
            self._disk[path] = conflict.theirs
            if not self._write(path, conflict.mine):
                self.conflicts[path] = conflict
                raise OSError(self.write_errors[path])
        else:
            del self.conflicts[path]
            self._take(path, conflict.theirs)
        return kept

    def rescue(self, folder: Path) -> list[Path]:
        """Copy every unsaved text into `folder` (at exit: work that could not be saved)."""
        written = []
        for path, text in self.unsaved().items():
            target = folder / path.name
            write_atomic(target, text)
            written.append(target)
        return written

    def _write(self, path: Path, text: str) -> bool:
        """Write `text` to the file behind `path` (a link inside the project stays a link),
        unless the file is read-only, or changed on disk since it was read (a conflict)."""
        data = text.encode("utf-8")
        real = path.resolve()
        if real.exists() and not real.stat().st_mode & 0o222:
            self.write_errors[path] = f"{path.name} is read-only: make it writable to save it"
            return False
        if self.expect_write is not None:
            self.expect_write(path, data)
        disk = self._disk.get(path)
        try:
            write_atomic(real, data, lambda: _read_or_none(path) == disk)
        except FileChanged:  # an editor saved it meanwhile: theirs stays, ours waits
            self.conflicts[path] = Conflict(path, text, read_text(path))
            return False
        except OSError as exc:
            self.write_errors[path] = f"cannot write {path.name}: {exc.strerror or exc}"
            previous = self._disk.get(path)
            if self.expect_write is not None and previous is not None:
                self.expect_write(path, previous.encode("utf-8"))  # the disk still holds it
            return False
        self.write_errors.pop(path, None)
        self._disk[path] = text
        return True

    def _take(self, path: Path, disk: str | None) -> None:
        """The disk's version becomes the current one (a deleted file is forgotten)."""
        if disk is None:
            self._disk.pop(path, None)
            self._text.pop(path, None)
            self._parsed.pop(path, None)
        else:
            self._disk[path] = disk
            self._text[path] = disk
        self.revision += 1
