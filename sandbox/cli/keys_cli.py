"""`sandbox keys`: list, add, change and remove the keys of animated parameters (docs/keys.md).

The same edit layer as the window (`sandbox.files.key_edit` over `sandbox.files.scene_edit`):
the file is validated as `sandbox check` validates it, against the shaders' declarations too
(so a key on a bake parameter or of the wrong size is refused), before it is written
atomically; problems print as `path:line: message` and nothing is written; comments and
layout stay.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from sandbox.cli.edit_words import (
    add_words_parser,
    read_scene,
    report_refused,
    scene_paths,
    split_words,
    tempo_map,
)
from sandbox.core.errors import SandboxError

ACTIONS = ("list", "add", "set", "remove", "import", "export")
DESCRIPTION = """\
List the keys of every animated parameter, or add, change or remove one. TIME is the intro's
absolute time: seconds (12.5) or bar:beat of the music (9:1); a key goes into the scene
playing then. VALUE is the parameter's whole value: 1.4, or 1,0.5,0.2 for a colour.

  sandbox keys [list] [PROJECT] [PARAM] [--json]
  sandbox keys add [PROJECT] PARAM TIME VALUE [easing=E]
  sandbox keys set [PROJECT] PARAM TIME [value=V] [easing=E] [time=T]
  sandbox keys remove [PROJECT] PARAM [TIME]          (no TIME: the whole animation)
  sandbox keys import [PROJECT] FILE.rocket [--rows-per-beat N]
  sandbox keys export [PROJECT] FILE.rocket [--rows-per-beat N]

easing (how the value goes on to the next key): step, linear, smooth, ramp (GNU Rocket's
four) or any easing of the events; int and bool parameters take step.
"""
EPILOG = """\
examples:
  sandbox keys myintro
  sandbox keys add myintro grade.exposure 0 0.6 easing=smooth
  sandbox keys add myintro grade.exposure 9:1 1.4
  sandbox keys set myintro grade.exposure 9:1 value=1.6 time=9:3
  sandbox keys remove myintro grade.exposure
"""


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register `keys` on the CLI's subcommands."""
    parser = add_words_parser(
        commands,
        "keys",
        help="list, add, change or remove the keys of animated parameters",
        description=DESCRIPTION,
        epilog=EPILOG,
    )
    parser.add_argument("--rows-per-beat", type=int, default=4, help="Rocket rows (default 4)")
    return parser


def run(args: argparse.Namespace) -> int:
    """Carry out `sandbox keys ...`; the exit status."""
    from sandbox.files.scene_edit import EditError

    action, project, words = split_words(args.words, ACTIONS)
    files = _Files(project)
    try:
        if action == "list":
            if len(words) > 1:
                raise SandboxError(f"keys: unexpected {' '.join(words[1:])!r} (see -h)")
            return _list(files, words[0] if words else None, args.json)
        if action in ("import", "export"):
            from sandbox.cli.rocket_cli import run_rocket

            return run_rocket(files, action, words, args.rows_per_beat)
        if not words:
            raise SandboxError(f"keys {action}: name the parameter (see sandbox keys -h)")
        param_id, rest = words[0], words[1:]
        if action == "add":
            return _add(files, param_id, rest)
        if action == "set":
            return _set(files, param_id, rest)
        return _remove(files, param_id, rest)
    except EditError as exc:
        return report_refused(exc)


class _Files:
    """The project's scene files as the command reads and writes them."""

    def __init__(self, project: Any):
        self.project = project
        self.tempo = tempo_map(project)
        self.paths = scene_paths(project)
        self.texts = {p: read_scene(p) for p in self.paths}

    def scenes(self) -> list[tuple[Path, Any, list[Any]]]:
        """(path, scene, rows) of every valid file; problems of the others raise."""
        from sandbox.files.scene_edit import EditError, read_events

        out = []
        for path in self.paths:
            scene, rows, problems = read_events(self.texts[path], path, self.tempo)
            if scene is None:
                error = EditError(problems[0].message, problems[0].path, problems[0].line)
                error.problems = problems
                raise error
            out.append((path, scene, rows))
        return out

    def time(self, text: str) -> float:
        """An absolute time typed by a person: seconds or bar:beat."""
        from sandbox.files.scene_edit import parse_time

        value = parse_time(text)
        if isinstance(value, float):
            return value
        bar, sep, beat = (value or "").partition(":")
        if not sep or not bar.strip().isdigit():
            raise SandboxError(f"expected a time like 12.5 or 9:1, got {text!r}")
        if self.tempo is None:
            raise SandboxError(f"{text!r} is bar:beat but the project has no music")
        try:
            return float(self.tempo.bar_beat_to_seconds(int(bar), float(beat)))
        except ValueError:
            raise SandboxError(f"expected a time like 12.5 or 9:1, got {text!r}") from None

    def scene_at(self, t: float) -> Path:
        """The file of the scene playing at t (at a boundary, the one starting there)."""
        playing = [path for path, scene, _ in self.scenes() if scene.start <= t <= scene.end]
        if not playing:
            raise SandboxError(f"no scene plays at {t:g} s")
        return playing[-1]

    def write(self, changes: dict[Path, str]) -> int:
        """Check the new texts as `sandbox check` does (declarations too), then write them."""
        from sandbox.core.atomic import write_atomic

        changes = {p: t for p, t in changes.items() if t != self.texts[p]}
        if not changes:
            print("nothing to change")
            return 0
        problems = _declared_problems(self.project, changes)
        if problems:
            for problem in problems:
                print(problem, file=sys.stderr)
            print("nothing written", file=sys.stderr)
            return 2
        for path, text in changes.items():
            write_atomic(path, text)
            self.texts[path] = text
            print(f"wrote {self.project.relative(path)}")
        return 0


def _declared_problems(project: Any, texts: dict[Path, str]) -> list[Any]:
    """The keys' problems against the parameters' declarations, with `texts` in place of
    those files (an engine on a headless context reads the shaders)."""
    from sandbox.engine.engine import Engine
    from sandbox.gl.context import headless_context

    ctx = headless_context()
    engine = Engine(ctx, project)
    for path, text in texts.items():
        engine.scene_session.set_text(path, text)  # unsaved: nothing is written here
    try:
        engine.load()
        return [*engine.scene_problems, *engine.key_problems]
    finally:
        engine.release()
        ctx.release()


def _value(text: str) -> tuple[float, ...]:
    from sandbox.files.scene_edit import parse_params

    values = parse_params(text)
    if not values:
        raise SandboxError("give the key's value: 1.4, or 1,0.5,0.2 for a colour")
    return values


def _fields(words: Sequence[str], allowed: Sequence[str]) -> dict[str, str]:
    fields = {}
    for word in words:
        key, sep, value = word.partition("=")
        if not sep or key not in allowed:
            raise SandboxError(f"expected {'=, '.join(allowed)}=, got {word!r}")
        fields[key] = value.strip()
    return fields


def _key_at(files: _Files, param_id: str, t: float) -> tuple[Path, Any]:
    from sandbox.files.key_edit import SAME_TIME_S, key_rows

    for path, _, rows in files.scenes():
        for row in key_rows(rows, param_id):
            if abs(row.start - t) < SAME_TIME_S:
                return path, row
    raise SandboxError(f"{param_id} has no key at {t:g} s (sandbox keys {param_id} lists them)")


def _edit(files: _Files, path: Path, change: Callable[[str], Any]) -> int:
    return files.write({path: change(files.texts[path]).text})


def _add(files: _Files, param_id: str, words: list[str]) -> int:
    from sandbox.files.key_edit import NewKey, set_key

    if len(words) < 2:
        raise SandboxError("keys add: give PARAM TIME VALUE (see -h)")
    t, value = files.time(words[0]), _value(words[1])
    easing = _fields(words[2:], ("easing",)).get("easing") or None
    try:
        _key_at(files, param_id, t)
    except SandboxError:
        path = files.scene_at(t)
        written = words[0].strip() if ":" in words[0] else None  # bar:beat stays bar:beat
        key = NewKey(t, value, easing, written)
        return _edit(files, path, lambda text: set_key(text, path, param_id, key, files.tempo))
    raise SandboxError(f"{param_id} has a key at {t:g} s already: change it with keys set")


def _set(files: _Files, param_id: str, words: list[str]) -> int:
    from sandbox.files.scene_edit import At, edit_event

    if not words:
        raise SandboxError("keys set: give PARAM TIME and value=, easing= or time=")
    path, row = _key_at(files, param_id, files.time(words[0]))
    fields = _fields(words[1:], ("value", "easing", "time"))
    if not fields:
        raise SandboxError("keys set: give value=, easing= or time=")
    changes: dict[str, Any] = {}
    if "value" in fields:
        changes["params"] = _value(fields["value"])
    if "easing" in fields:
        changes["easing"] = fields["easing"] or None
    if "time" in fields:
        changes["start"] = At(files.time(fields["time"]))
    index = row.index
    return _edit(files, path, lambda text: edit_event(text, path, index, changes, files.tempo))


def _remove(files: _Files, param_id: str, words: list[str]) -> int:
    from sandbox.files.key_edit import remove_keys
    from sandbox.files.scene_edit import remove_event

    if len(words) > 1:
        raise SandboxError(f"keys remove: unexpected {' '.join(words[1:])!r}")
    if words:
        path, row = _key_at(files, param_id, files.time(words[0]))
        index = row.index
        return _edit(files, path, lambda text: remove_event(text, path, index, files.tempo))
    changes = {
        path: remove_keys(files.texts[path], path, param_id, None, files.tempo).text
        for path in files.paths
    }
    if all(changes[p] == files.texts[p] for p in files.paths):
        raise SandboxError(f"{param_id} has no keys")
    return files.write(changes)


def _list(files: _Files, param_id: str | None, as_json: bool) -> int:
    from sandbox.files.key_edit import key_rows
    from sandbox.timeline.keys import PARAM_PREFIX

    project = files.project
    rows = []
    for _path, _, found in files.scenes():
        targets = {r.target for r in found if r.target.startswith(PARAM_PREFIX)}
        for target in sorted(targets):
            pid = target[len(PARAM_PREFIX) :]
            if param_id is None or pid == param_id:
                rows += [(pid, r) for r in key_rows(found, pid)]
    rows.sort(key=lambda item: (item[0], item[1].start))
    if as_json:
        listed = [
            {
                "param": pid,
                "time": r.start,
                "written": r.start_text,
                "scene": r.scene,
                "value": list(r.params),
                "easing": r.easing,
                "file": project.relative(r.path),
                "line": r.line,
            }
            for pid, r in rows
        ]
        print(json.dumps(listed, indent=2))
        return 0
    if not rows:
        print(f"no keys{f' of {param_id}' if param_id else ''}")
        return 0
    table = [("param", "time", "value", "easing", "file")] + [
        (
            pid,
            f"{r.start:.3f} s" + (f" ({r.start_text})" if ":" in r.start_text else ""),
            ", ".join(f"{v:g}" for v in r.params),
            r.easing,
            f"{project.relative(r.path)}:{r.line}",
        )
        for pid, r in rows
    ]
    widths = [max(len(line[i]) for line in table) for i in range(len(table[0]))]
    for line in table:
        print("  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip())
    return 0
