"""`sandbox events`: list, change, add and remove scene events from the command line.

The same edit layer as the window's timeline editor (`sandbox.files.scene_edit`): an edit is
validated like `sandbox check` before the file is written (atomically), problems print as
`path:line: message` and nothing is written; comments, key order and number style stay.
No GL is needed, so it runs anywhere.
"""

from __future__ import annotations

import argparse
import difflib
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sandbox.cli.edit_words import (
    add_words_parser,
    read_scene,
    report_refused,
    scene_paths,
    split_words,
    tempo_map,
)
from sandbox.core.errors import SandboxError

if TYPE_CHECKING:  # the edit layer is imported when the command runs: `sandbox -h` stays quick
    from collections.abc import Callable

    from sandbox.files.scene_edit import EventRow, NewEvent, SceneEdit

ACTIONS = ("list", "set", "add", "remove")
DESCRIPTION = """\
List the events of every scene, or change, add or remove one; the scene file is validated as
`sandbox check` does before it is written, and keeps its comments and layout.

  sandbox events [list] [PROJECT] [--json]
  sandbox events set [PROJECT] SCENE:N FIELD=VALUE...
  sandbox events add [PROJECT] SCENE FIELD=VALUE...      (start=, target=, action= at least)
  sandbox events remove [PROJECT] SCENE:N

SCENE is a scene's name or its file's name without .toml; N counts the file's [[events]]
tables from 1 (as `sandbox events` lists them). FIELD is start, end, target, action, params,
easing or an option of the action (kind, curve). Times: seconds from the scene's start
(start=3.5) or absolute music time as bar:beat (start=22:3); end= (empty) makes an instant
event. params=1,2,3. An empty value removes an optional field (easing=: linear).
"""
EPILOG = """\
examples:
  sandbox events myintro
  sandbox events set myintro sunrise:4 start=11 end=17 easing=in_out_sine
  sandbox events set myintro earth:4 start=22:4
  sandbox events add myintro sunrise start=2 end=4 target=camera action=fov_to params=40
  sandbox events remove myintro sunrise:6
"""


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register `events` on the CLI's subcommands."""
    return add_words_parser(
        commands,
        "events",
        help="list, change, add or remove scene events (validated; comments kept)",
        description=DESCRIPTION,
        epilog=EPILOG,
    )


def run(args: argparse.Namespace) -> int:
    """Carry out `sandbox events ...`; the exit status."""
    from sandbox.files.scene_edit import EditError, add_event, edit_event, remove_event

    action, project, words = split_words(args.words, ACTIONS)
    tempo = tempo_map(project)
    if action == "list":
        if words:
            raise SandboxError(f"events: unexpected {' '.join(words)!r} (see sandbox events -h)")
        return _list(project, tempo, args.json)
    if not words:
        raise SandboxError(f"events {action}: name the event (SCENE:N) or scene (see -h)")
    _warn_if_bundled(project)
    target, fields = words[0], words[1:]
    try:
        if action == "remove":
            if fields:
                raise SandboxError(f"events remove: unexpected {' '.join(fields)!r}")
            path, index = _event(project, target)
            return _write(project, path, lambda text: remove_event(text, path, index, tempo))
        changes = _fields(fields)
        if action == "set":
            if not changes:
                raise SandboxError("events set: give FIELD=VALUE, e.g. start=3.5")
            path, index = _event(project, target)
            return _write(project, path, lambda t: edit_event(t, path, index, changes, tempo))
        path = _scene(project, target)
        event = _new_event(changes)
        return _write(project, path, lambda text: add_event(text, path, event, tempo))
    except EditError as exc:
        return report_refused(exc)


def _warn_if_bundled(project: Any) -> None:
    """The bundled intro is the package's own: a reinstall (or a `git checkout` of the source
    tree it came from) replaces what is edited there."""
    from sandbox.core.project import bundled_project_dir

    if project.is_installed_copy:
        where = "inside the installed package (a reinstall replaces it)"
    elif project.root == bundled_project_dir().resolve():
        where = f"in the sandbox's own source tree ({project.root})"
    else:
        return
    print(f"warning: editing the bundled intro {where}; `sandbox new DIR` makes a project "
          "of your own", file=sys.stderr)  # fmt: skip


def _outside(project: Any, path: Path) -> str | None:
    """`check`'s refusal of a scene file that links out of the project (None: inside)."""
    from sandbox.core.project import outside, outside_message

    real = outside(path, project.root)
    return None if real is None else outside_message(real)


def _list(project: Any, tempo: Any, as_json: bool) -> int:
    from sandbox.files.scene_edit import list_events

    rows: list[EventRow] = []
    problems = []
    for path in scene_paths(project):
        refused = _outside(project, path)
        if refused is not None:
            problems.append(f"{path}: {refused}")
            continue
        found, wrong = list_events(read_scene(path), path, tempo)
        rows += found
        problems += wrong
    for problem in problems:
        print(problem, file=sys.stderr)
    if as_json:
        print(json.dumps([_row_json(project, row) for row in rows], indent=2))
        return 1 if problems else 0
    header = ("event", "target", "action", "start", "end", "easing", "file")
    table = [header] + [
        (
            row.ref,
            row.target,
            row.action,
            _time(row.start_text, row.start),
            "-" if row.end_text is None else _time(row.end_text, row.end),
            row.easing,
            f"{project.relative(row.path)}:{row.line}",
        )
        for row in rows
    ]
    widths = [max(len(line[i]) for line in table) for i in range(len(header))]
    for line in table:
        cells = (cell.ljust(width) for cell, width in zip(line, widths, strict=True))
        print("  ".join(cells).rstrip())
    return 1 if problems else 0


def _time(text: str, seconds: float) -> str:
    """As written, with the absolute time: `10.0 (10.00 s)`, `22:3 (56.75 s)`."""
    return f"{text} ({seconds:.2f} s)"


def _row_json(project: Any, row: EventRow) -> dict[str, Any]:
    return {
        "event": row.ref,
        "scene": row.scene,
        "index": row.index + 1,
        "target": row.target,
        "action": row.action,
        "start": row.start,
        "end": row.end,
        "start_written": row.start_text,
        "end_written": row.end_text,
        "easing": row.easing,
        "params": list(row.params),
        "options": dict(row.options),
        "file": project.relative(row.path),
        "line": row.line,
    }


def _scene(project: Any, name: str) -> Path:
    """A scene file by its scene name or file name (without .toml)."""
    from sandbox.core.tomlfile import parse_toml

    paths = scene_paths(project)
    for path in paths:
        if path.stem == name:
            return _inside(project, path)
    names = []
    unread = []
    for path in paths:
        refused = _outside(project, path)
        if refused is not None:  # refused unread, as `check` does
            unread.append(f"; {path.relative_to(project.root)} was not read: {refused}")
            continue
        try:
            data, _ = parse_toml(read_scene(path), path)
        except SandboxError:
            continue
        header = data.get("scene")
        scene_name = header.get("name") if isinstance(header, dict) else None
        if scene_name == name:
            return _inside(project, path)
        names.append(str(scene_name or path.stem))
    raise SandboxError(
        f"no scene '{name}' (scenes: {', '.join(names)}){''.join(unread)}", project.scenes
    )


def _inside(project: Any, path: Path) -> Path:
    refused = _outside(project, path)
    if refused is not None:
        raise SandboxError(f"{refused} (nothing written)", path)
    return path


def _event(project: Any, ref: str) -> tuple[Path, int]:
    scene, sep, number = ref.rpartition(":")
    if not sep or not number.isdigit() or int(number) < 1:
        raise SandboxError(f"expected SCENE:N like sunrise:2, got {ref!r}")
    return _scene(project, scene), int(number) - 1


def _fields(words: list[str]) -> dict[str, Any]:
    from sandbox.files.scene_edit import parse_params, parse_time

    changes: dict[str, Any] = {}
    for word in words:
        key, sep, value = word.partition("=")
        key = key.strip()
        if not sep or not key:
            raise SandboxError(f"expected FIELD=VALUE, got {word!r}")
        if key in ("start", "end"):
            changes[key] = parse_time(value)
        elif key == "params":
            changes[key] = parse_params(value)
        else:
            changes[key] = value.strip() or None
    return changes


def _new_event(fields: dict[str, Any]) -> NewEvent:
    from sandbox.files.scene_edit import NewEvent

    missing = [k for k in ("start", "target", "action") if fields.get(k) is None]
    if missing:
        raise SandboxError(f"events add: give {', '.join(f'{k}=' for k in missing)}")
    rest = {k: v for k, v in fields.items() if k not in ("start", "end", "target", "action")}
    params = rest.pop("params", ())
    easing = rest.pop("easing", None)
    options = {k: v for k, v in rest.items() if v is not None}
    return NewEvent(
        fields["target"], fields["action"], fields["start"], fields.get("end"), params, easing,
        options,
    )  # fmt: skip


def _write(project: Any, path: Path, edit: Callable[[str], SceneEdit]) -> int:
    """Apply `edit` to the scene file `path` and write it atomically: to the file a link
    inside the project leads to (the link stays), never to a read-only file, and only if the
    file is still what the edit was made from when it is replaced (an editor's save in
    between is read and the edit made again on it)."""
    from sandbox.core.atomic import FileChanged, write_atomic

    real = path.resolve()
    if not real.stat().st_mode & 0o222:
        raise SandboxError("the file is read-only: make it writable to edit it; nothing written",
                           real)  # fmt: skip
    name = project.relative(real)
    through = f" (through the link {path.relative_to(project.root)})" if path.is_symlink() else ""
    for _attempt in range(EDIT_ATTEMPTS):
        stat_before, data = _snapshot(real)
        before = read_scene(real)
        after = edit(before).text
        if after == before:
            print(f"{name}: nothing to change")
            return 0
        try:
            write_atomic(real, after, lambda s=stat_before, d=data: _snapshot(real) == (s, d))
        except FileChanged:
            print(f"{name} changed on disk while it was being edited (an editor's save?): "
                  "editing the new version", file=sys.stderr)  # fmt: skip
            continue
        print(f"wrote {name}{through}")
        diff = difflib.unified_diff(before.splitlines(), after.splitlines(), lineterm="", n=0)
        for line in list(diff)[2:]:
            print(f"  {line}")
        return 0
    raise SandboxError("the file keeps changing while it is being edited; nothing written", real)


EDIT_ATTEMPTS = 3


def _snapshot(path: Path) -> tuple[tuple[int, int, int], bytes]:
    """What tells one version of a file from another: inode, size, mtime, and its bytes."""
    info = path.stat()
    return (info.st_ino, info.st_size, info.st_mtime_ns), path.read_bytes()
