"""Edits of a scene file's events that keep the file as its author wrote it.

The one edit layer under the window's timeline editor and `sandbox events`: each edit takes a
scene file's text and returns a `SceneEdit`: the new text, changed only where the edited values
are, with the Scene it validated to (so that nothing parses it again). tomlkit
holds the document, so comments, blank lines, key order and every untouched value's spelling
stay as they were; an edited time keeps its style (seconds from the scene start stay seconds,
"bar:beat" stays "bar:beat") unless the edit gives the other, a whole number stays whole where
the new value is one. Before an edit returns, its text is parsed again with `sandbox.files.scenes`
(the validation of `sandbox check`) and compared with the intended data, so a bad edit raises
`SceneError` with `path:line` and never reaches a file.

Events are named by their place in the file: index i is the i-th `[[events]]` table (0-based
here; the CLI and the panel show i + 1). Everything about targets, actions, options and easings
comes from the timeline's registries, so new actions and object types need nothing here.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import tomlkit
from tomlkit.exceptions import TOMLKitError
from tomlkit.items import AoT, Comment, Item, Table, Whitespace

from sandbox.core.errors import Problem, SandboxError, SceneError
from sandbox.core.tomlfile import KeyLines
from sandbox.files.scenes import ParsedScene, parse_scene_text, parsed_scene
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.model import Scene

Time = float | str  # seconds from the scene's start, or an absolute "bar:beat"
TIME_DIGITS = 4  # seconds are written to 0.1 ms: a beat at any tempo lands within 50 µs
BEAT_DIGITS = 3  # and beats to a thousandth
PARAM_DIGITS = 6  # significant digits of a number written into params
EVENT_FIELDS = ("start", "end", "target", "action", "params", "easing")
_BARE_LF = re.compile(r"(?<!\r)\n")
_BAR_BEAT = re.compile(r"^\s*(\d+)\s*:\s*(\d+(?:\.\d*)?)\s*$")


@dataclass(frozen=True)
class At:
    """An absolute intro time for `start` or `end`, written in the style the field has."""

    seconds: float


class TempoMapLike(Protocol):
    """What an edit needs of `sandbox.audio.midi.TempoMap`."""

    def bar_beat_to_seconds(self, bar: int, beat: float = 1.0) -> float: ...

    def bar_beat_at(self, seconds: float) -> tuple[int, float]: ...


@dataclass(frozen=True)
class EventRow:
    """One `[[events]]` table as listed: times absolute (seconds) and as written."""

    scene: str
    path: Path
    index: int  # 0-based place among the file's [[events]] tables
    line: int
    target: str
    action: str
    start: float
    end: float
    easing: str
    params: tuple[float, ...]
    options: Mapping[str, str]
    start_text: str
    end_text: str | None  # None: no end (an instant event)

    @property
    def ref(self) -> str:
        """How the CLI names it: `scene:number`, numbered from 1."""
        return f"{self.scene}:{self.index + 1}"


@dataclass(frozen=True)
class NewEvent:
    """The fields of an event to add; times as in `edit_event` (seconds, "bar:beat" or At)."""

    target: str
    action: str
    start: Time | At
    end: Time | At | None = None
    params: tuple[float, ...] = ()
    easing: str | None = None
    options: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class SceneEdit:
    """What an edit made: the file's new `text`, that text `parsed` and validated (the scene
    session takes it instead of parsing the text again), and the `index` of the event it
    changed, added or removed."""

    text: str
    parsed: ParsedScene
    index: int

    @property
    def scene(self) -> Scene:
        assert self.parsed.scene is not None  # an edit returns only valid texts
        return self.parsed.scene


class EditError(SceneError):
    """An edit that cannot be made (no such event, bad value); `problems` as for SceneError."""


def _bar_beat_callable(tempo: TempoMapLike | None) -> Callable[[int, float], float] | None:
    return tempo.bar_beat_to_seconds if tempo is not None else None


def list_events(
    text: str, path: Path, tempo: TempoMapLike | None
) -> tuple[list[EventRow], list[Problem]]:
    """Every event of a scene file's text (none when the file has problems, then listed)."""
    _, rows, problems = read_events(text, path, tempo)
    return rows, problems


def read_events(
    text: str, path: Path, tempo: TempoMapLike | None, parsed: ParsedScene | None = None
) -> tuple[Scene | None, list[EventRow], list[Problem]]:
    """The scene a text describes and its events as rows; (None, [], problems) when invalid.
    `parsed` is the text already parsed with this tempo (the scene session's), else it is."""
    if parsed is None:
        parsed = parsed_scene(text, path, _bar_beat_callable(tempo))
    scene, problems = parsed.scene, parsed.problems
    if problems or scene is None or parsed.data is None or parsed.lines is None:
        return None, [], problems
    data, lines = parsed.data, parsed.lines
    rows = []
    for index, (event, table) in enumerate(zip(scene.events, data.get("events", []), strict=True)):
        end = table.get("end")
        rows.append(
            EventRow(
                scene.name,
                path,
                index,
                lines.line("events", index),
                event.target,
                event.action,
                event.start,
                event.end,
                event.easing,
                tuple(event.params),
                dict(event.options),
                _time_text(table["start"]),
                None if end is None else _time_text(end),
            )
        )
    return scene, rows, []


def edit_event(
    text: str,
    path: Path,
    index: int,
    changes: Mapping[str, Any],
    tempo: TempoMapLike | None,
) -> SceneEdit:
    """The text with event `index` changed: `changes` maps a field (start, end, target,
    action, params, easing, or an option of the action such as kind) to its new value; None
    removes an optional field (end: an instant event; easing: linear; an option: its default).
    Times are seconds from the scene start, "bar:beat", or `At(absolute seconds)`."""
    doc, data, scene_start = _open(text, path)
    table, plain = _event_table(doc, data, index, path, text)
    expected = dict(plain)
    new_action = changes.get("action", plain.get("action"))
    if "action" in changes and new_action != plain.get("action"):
        _follow_action(table, expected, new_action, changes)
    for key, value in changes.items():
        if key == "action" and value == plain.get("action"):
            continue
        _check_field(key, new_action, path, text, index)
        converted = _convert(key, value, plain.get(key), scene_start, tempo, path)
        if converted is None:
            if key in table:
                del table[key]
            expected.pop(key, None)
            continue
        _assign(table, key, converted)
        expected[key] = converted
    return _finish(doc, data, path, tempo, _replaced(data, index, expected), index)


def add_event(text: str, path: Path, event: NewEvent, tempo: TempoMapLike | None) -> SceneEdit:
    """The text with `event` appended as the file's last [[events]] table (its index the
    edit's)."""
    doc, data, scene_start = _open(text, path)
    table, values = new_event_table(event, scene_start, tempo, path)
    events = doc.get("events")
    if isinstance(events, AoT) and len(events):
        last = events[len(events) - 1]
        tail = _take_tail(last)
        _end_with_blank_line(last)
        for item in tail:
            table.append(None, item)
        events.append(table)
    else:
        if "events" in doc:
            del doc["events"]
        _end_with_blank_line(_last_table(doc))
        doc.append("events", tomlkit.aot())
        doc["events"].append(table)
    old = list(data.get("events", []))
    return _finish(doc, data, path, tempo, [*old, values], len(old))


def new_event_table(
    event: NewEvent, scene_start: float, tempo: TempoMapLike | None, path: Path
) -> tuple[Table, dict[str, Any]]:
    """The [[events]] table for `event` as an edit writes it, and its plain values."""
    start = _convert("start", event.start, None, scene_start, tempo, path)
    values: dict[str, Any] = {"start": start}
    if event.end is not None:
        values["end"] = _convert("end", event.end, None, scene_start, tempo, path)
    values["target"] = event.target
    values["action"] = event.action
    values.update(event.options)
    if event.params:
        values["params"] = [_param(v) for v in event.params]
    if event.easing is not None:
        values["easing"] = event.easing
    table = tomlkit.table()
    for key, value in values.items():
        table[key] = value
    return table, values


def remove_event(text: str, path: Path, index: int, tempo: TempoMapLike | None) -> SceneEdit:
    """The text without event `index`; the comment right above its header goes with it."""
    doc, data, _ = _open(text, path)
    _event_table(doc, data, index, path, text)
    events: AoT = doc["events"]
    table = events[index]
    previous = events[index - 1] if index > 0 else _table_before(doc, "events")
    tail = _take_tail(table)
    if previous is not None:
        kept = _take_tail(previous)
        while kept and isinstance(kept[-1], Comment):  # this event's own comment
            kept.pop()
        if kept and isinstance(kept[-1], Whitespace):  # one blank line between, not two
            while tail and isinstance(tail[0], Whitespace):
                tail.pop(0)
        if not tail and index == len(events) - 1:  # the file's last event: as before it came
            while kept and isinstance(kept[-1], Whitespace):
                kept.pop()
        for item in [*kept, *tail]:
            previous.append(None, item)
    if len(events) == 1:
        del doc["events"]  # an empty array of tables would be written as `events = []`
    else:
        del events[index]
    old = list(data["events"])
    return _finish(doc, data, path, tempo, old[:index] + old[index + 1 :], index)


# -- values --------------------------------------------------------------------------------


def parse_time(text: str) -> Time | None:
    """A time typed by a person: seconds ("3.5"), "bar:beat" ("5:2") or nothing ("")."""
    text = text.strip()
    if not text:
        return None
    try:
        return float(text)
    except ValueError:
        return text  # "bar:beat", or a mistake the validation names with its line


def parse_params(text: str) -> tuple[float, ...]:
    """Numbers typed by a person: "1, 2, 3", "[1 2 3]" or ""."""
    words = text.strip().strip("[]").replace(",", " ").split()
    try:
        values = tuple(float(w) for w in words)
    except ValueError:
        raise SandboxError(f"params: expected numbers like 1,2,3, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise SandboxError(f"params: expected finite numbers, got {text!r}")
    return values


def _time_text(raw: Any) -> str:
    return raw if isinstance(raw, str) else f"{raw}"


def _convert(
    key: str,
    value: Any,
    old: Any,
    scene_start: float,
    tempo: TempoMapLike | None,
    path: Path,
) -> Any:
    """A change's value as the plain TOML value to write (None: remove the field)."""
    if value is None:
        if key in ("start", "target", "action"):
            raise EditError(f"{key} cannot be removed", path)
        return None
    if key in ("start", "end"):
        if isinstance(value, At):
            return _styled_time(value.seconds, old, scene_start, tempo, path)
        if isinstance(value, str):
            return value.strip()
        return _seconds(float(value), old)
    if key == "params":
        numbers = [float(v) for v in value]
        if isinstance(old, list) and len(old) == len(numbers):
            return [o if _same(o, n) else _param(n, o) for o, n in zip(old, numbers, strict=True)]
        return [_param(n) for n in numbers]
    return value


def _styled_time(
    seconds: float, old: Any, scene_start: float, tempo: TempoMapLike | None, path: Path
) -> Time:
    """Absolute `seconds` as the field writes times: "bar:beat" if it did, else seconds."""
    if isinstance(old, str) and _BAR_BEAT.match(old):
        if tempo is None:
            raise EditError(f'"{old}" is bar:beat but there is no music to place it', path)
        bar, beat = tempo.bar_beat_at(seconds)
        beat = round(beat, BEAT_DIGITS)
        return f"{bar}:{int(beat) if beat.is_integer() else beat}"
    return _seconds(seconds - scene_start, old)


def _seconds(value: float, old: Any) -> float | int:
    value = round(value, TIME_DIGITS) + 0.0  # + 0.0: no "-0.0"
    if isinstance(old, (int, float)) and not isinstance(old, bool) and _same(old, value):
        return old  # unchanged: keep its spelling
    if isinstance(old, int) and not isinstance(old, bool) and value.is_integer():
        return int(value)
    return value


def _param(value: float, old: Any = None) -> float | int:
    if isinstance(old, int) and not isinstance(old, bool) and float(value).is_integer():
        return int(value)
    return float(f"{value:.{PARAM_DIGITS}g}") + 0.0


def _same(a: Any, b: Any) -> bool:
    return isinstance(a, (int, float)) and not isinstance(a, bool) and float(a) == float(b)


# -- the document --------------------------------------------------------------------------


def _open(text: str, path: Path) -> tuple[tomlkit.TOMLDocument, dict[str, Any], float]:
    """The tomlkit document, the plain data and the scene's start (0 where it has none)."""
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError, RecursionError):
        _, problems = parse_scene_text(text, path)
        raise _error(problems) from None
    _refuse_interleaved_tables(text, path)
    try:
        doc = tomlkit.parse(text)
    except TOMLKitError as exc:  # tomllib read it: a difference between the two parsers
        raise EditError(f"cannot edit this file in place: {exc}", path) from None
    header = data.get("scene")
    start = header.get("start") if isinstance(header, dict) else None
    ok = isinstance(start, (int, float)) and not isinstance(start, bool)
    return doc, data, float(start) if ok else 0.0


def _refuse_interleaved_tables(text: str, path: Path) -> None:
    """tomlkit writes the tables of one array together: a file whose [[objects]] come again
    after its [[events]] would be reordered. Such a file is refused, with where to look. The
    headers are found by the TOML parser (`[["objects"]]` is `[[objects]]`), and a file that
    tomlkit would not write back as it is is refused too."""
    runs: list[str] = []
    for number, name in _table_headers(text):
        if runs and runs[-1] == name:
            continue
        if name in runs:
            raise EditError(
                f"[[{name}]] tables come again after [[{runs[-1]}]] ones; the editor keeps a "
                f"file's layout only where each kind of table is in one run: move this one up "
                "to the others (nothing written)",
                path,
                number,
            )
        runs.append(name)
    try:
        written = tomlkit.dumps(tomlkit.parse(text))
    except TOMLKitError:
        return  # the caller reports what tomlkit cannot read
    if written != text:
        old, new = text.splitlines(), written.splitlines()
        pairs = enumerate(zip(old, new, strict=False))
        line = next((i for i, (a, b) in pairs if a != b), min(len(old), len(new))) + 1
        raise EditError(
            "cannot edit this file in place: it would not be written back as it is from "
            "here on (nothing written)",
            path,
            line,
        )


def _table_headers(text: str) -> list[tuple[int, str]]:
    """(line, top-level table name) of each table header of valid TOML `text`: a line that
    begins with `[` outside any multi-line value (the text before it parses on its own), read
    by the TOML parser itself."""
    lines = text.splitlines(keepends=True)
    found = []
    for number, line in enumerate(lines, start=1):
        if not line.lstrip().startswith("["):
            continue
        try:
            header = tomllib.loads(line)
            tomllib.loads("".join(lines[: number - 1]))
        except (tomllib.TOMLDecodeError, ValueError, RecursionError):
            continue  # inside a multi-line string or array: no header
        if len(header) == 1:
            found.append((number, next(iter(header))))
    return found


def _event_table(
    doc: tomlkit.TOMLDocument, data: dict[str, Any], index: int, path: Path, text: str
) -> tuple[Table, dict[str, Any]]:
    events = data.get("events")
    count = len(events) if isinstance(events, list) else 0
    if not 0 <= index < count:
        line = KeyLines(text).line("events", count - 1) if count else 0
        raise EditError(
            f"no event {index + 1}: this scene has {count} event(s) (1..{count})", path, line
        )
    table = doc["events"][index]
    if not isinstance(table, Table) or not isinstance(events[index], dict):
        raise EditError(f"event {index + 1} is not a table", path, KeyLines(text).line("events"))
    return table, dict(events[index])


def _check_field(key: str, action: Any, path: Path, text: str, index: int) -> None:
    spec = ACTIONS.get(action) if isinstance(action, str) else None
    options = tuple(spec.options) if spec else ()
    if key not in EVENT_FIELDS and key not in options:
        known = ", ".join([*EVENT_FIELDS, *options])
        line = KeyLines(text).line("events", index)
        raise EditError(f"event: unknown field '{key}' (known: {known})", path, line)


def _follow_action(
    table: Table, expected: dict[str, Any], action: Any, changes: Mapping[str, Any]
) -> None:
    """A new action: options it does not take go, and numbers it takes none of."""
    spec = ACTIONS.get(action) if isinstance(action, str) else None
    if spec is None:
        return  # the validation names the unknown action
    for key in list(expected):
        if key in EVENT_FIELDS or key in spec.options or key in changes:
            continue
        if any(key in other.options for other in ACTIONS.values()):
            del table[key]
            del expected[key]
    numbers = expected.get("params")
    takes_none = spec.params.accepts(0) and not spec.params.names and not spec.params.repeat
    if "params" not in changes and isinstance(numbers, list) and takes_none:
        del table["params"]
        del expected["params"]


def _assign(table: Table, key: str, value: Any) -> None:
    """Set `table[key]`, keeping the old item's spelling where the value did not change and
    a list's layout where only its numbers did; a new key goes after the table's last key."""
    if key in table:
        old = table[key]
        if isinstance(value, list) and isinstance(old, list) and len(old) == len(value):
            for i, item in enumerate(value):
                if old[i] != item or type(old[i].unwrap()) is not type(item):
                    old[i] = item
            return
        if old.unwrap() == value and type(old.unwrap()) is type(value):
            return
        table[key] = value
        return
    tail = _take_tail(table)
    table.append(key, value)
    for item in tail:
        table.append(None, item)


def _take_tail(table: Table) -> list[Item]:
    """Remove and return the blank lines and comments after a table's last key.

    tomlkit keeps what stands between a table's last key and the next header in that table,
    though a comment there speaks of the next table; edits move these items explicitly. Only
    key-less items after every key are taken, so the table's key index stays valid."""
    body = table.value.body
    start = len(body)
    while start and body[start - 1][0] is None:
        start -= 1
    tail = [item for _, item in body[start:]]
    del body[start:]
    return tail


def _end_with_blank_line(table: Table | None) -> None:
    if table is None:
        return
    rendered = table.as_string()
    if not rendered.endswith("\n\n"):
        table.append(None, tomlkit.ws("\n" if rendered.endswith("\n") else "\n\n"))


def _table_before(doc: tomlkit.TOMLDocument, key: str) -> Table | None:
    """The table written just before the top-level `key` (None: only comments are)."""
    previous = None
    for name, item in doc.body:
        if name is not None and name.key == key:
            return previous
        if isinstance(item, Table):
            previous = item
        elif isinstance(item, AoT) and len(item):
            previous = item[len(item) - 1]
        elif name is not None:
            previous = None
    return None


def _last_table(doc: tomlkit.TOMLDocument) -> Table | None:
    last = None
    for _, item in doc.body:
        if isinstance(item, Table):
            last = item
        elif isinstance(item, AoT) and len(item):
            last = item[len(item) - 1]
    return last


def _replaced(data: dict[str, Any], index: int, table: dict[str, Any]) -> list[dict[str, Any]]:
    events = list(data["events"])
    events[index] = table
    return events


def _finish(
    doc: tomlkit.TOMLDocument,
    data: dict[str, Any],
    path: Path,
    tempo: TempoMapLike | None,
    events: Sequence[Mapping[str, Any]],
    index: int,
) -> SceneEdit:
    """The edited text, once it validates and holds exactly the intended data; in a file
    with Windows line ends, the lines the edit added end as the others do."""
    text = tomlkit.dumps(doc)
    if "\r\n" in text:
        text = _BARE_LF.sub("\r\n", text)
    parsed = parsed_scene(text, path, _bar_beat_callable(tempo))
    if parsed.problems or parsed.scene is None:
        raise _error(parsed.problems)
    expected = {k: v for k, v in data.items() if k != "events"}
    if events:
        expected["events"] = [dict(e) for e in events]
    if parsed.data != expected:  # tomlkit wrote something else than was meant
        raise EditError("the edit would change other values of the file; nothing written", path)
    return SceneEdit(text, parsed, index)


def _error(problems: list[Problem]) -> EditError:
    first = problems[0] if problems else Problem("", 0, "invalid scene")
    more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
    error = EditError(first.message + more, first.path, first.line)
    error.problems = problems
    return error
