"""Edits of a scene file's keys (docs/keys.md), through the one edit layer.

A key is an `[[events]]` table with `target = "param:<id>"` and `action = "key"`, so moving
one in time, changing its value or its interpolation, or removing it is `scene_edit`'s
`edit_event`/`remove_event`. What keys need beyond that is here: the keys of a parameter
are kept in time order within a file (`sandbox check` refuses them otherwise), so a new key
is inserted before the parameter's next key rather than appended, and a span of keys can be
replaced at once. Each function takes the file's text and returns a `SceneEdit` (the new
text, changed only where the keys are, and the Scene it validated to), validated as `sandbox
check` validates (`scene_edit.EditError` with `path:line` otherwise).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from tomlkit.items import AoT

from sandbox.files.scene_edit import (
    At,
    EditError,
    EventRow,
    NewEvent,
    SceneEdit,
    TempoMapLike,
    _bar_beat_callable,
    _end_with_blank_line,
    _finish,
    _open,
    _table_before,
    _take_tail,
    add_event,
    edit_event,
    new_event_table,
    read_events,
    remove_event,
)
from sandbox.files.scenes import parsed_scene
from sandbox.timeline.keys import KEY_ACTION, PARAM_PREFIX

SAME_TIME_S = 1e-4  # scene_edit writes times to 0.1 ms: keys closer than that are one key


@dataclass(frozen=True)
class NewKey:
    """A key to write: absolute time (s), the value's components, its interpolation onwards
    (None: not written, which reads as linear; int and bool parameters take "step")."""

    time: float
    value: tuple[float, ...]
    interpolation: str | None = None
    written: str | None = None  # "bar:beat" to write instead of seconds (the same time)


def key_rows(rows: Sequence[EventRow], param_id: str) -> list[EventRow]:
    """The rows of `param_id`'s keys among a file's event rows, in time order."""
    target = PARAM_PREFIX + param_id
    return sorted((r for r in rows if r.target == target and r.action == KEY_ACTION),
                  key=lambda r: r.start)  # fmt: skip


def set_key(
    text: str, path: Path, param_id: str, key: NewKey, tempo: TempoMapLike | None
) -> SceneEdit:
    """The text with a key of `param_id` at `key.time`: the key already there (within
    SAME_TIME_S) gets the new value (and interpolation, when given), else one is inserted
    in time order."""
    _, rows, problems = read_events(text, path, tempo)
    if problems:
        raise EditError(problems[0].message, problems[0].path, problems[0].line)
    here = [r for r in key_rows(rows, param_id) if abs(r.start - key.time) < SAME_TIME_S]
    if here:
        changes: dict[str, object] = {"params": key.value}
        if key.interpolation is not None:
            changes["easing"] = key.interpolation
        return edit_event(text, path, here[0].index, changes, tempo)
    return _insert_keys(text, path, param_id, [key], rows, tempo)


def remove_keys(
    text: str,
    path: Path,
    param_id: str,
    span: tuple[float, float] | None,
    tempo: TempoMapLike | None,
) -> SceneEdit:
    """The text without `param_id`'s keys whose time is in `span` (absolute seconds, both
    ends included; None: all of them): "remove animation" is `span` None."""
    _, rows, problems = read_events(text, path, tempo)
    if problems:
        raise EditError(problems[0].message, problems[0].path, problems[0].line)
    doomed = [r.index for r in key_rows(rows, param_id) if _inside(r.start, span)]
    edit = _unchanged(text, path, tempo)
    for index in sorted(doomed, reverse=True):  # later indices first: earlier ones stay put
        edit = remove_event(edit.text, path, index, tempo)
    return edit


def _unchanged(text: str, path: Path, tempo: TempoMapLike | None) -> SceneEdit:
    """The text as it is, as an edit (validated)."""
    parsed = parsed_scene(text, path, _bar_beat_callable(tempo))
    if parsed.problems or parsed.scene is None:
        problem = parsed.problems[0]
        raise EditError(problem.message, problem.path, problem.line)
    return SceneEdit(text, parsed, -1)


def replace_keys(
    text: str,
    path: Path,
    param_id: str,
    keys: Sequence[NewKey],
    span: tuple[float, float],
    tempo: TempoMapLike | None,
) -> SceneEdit:
    """The text with `param_id`'s keys in `span` (absolute seconds, both ends included)
    replaced by `keys`, all of which must lie in `span` and in this file's scene; keys of
    the parameter outside the span and everything else of the file stay byte for byte.

    For recordings (MIDI controller moves, a Rocket import): one call per file, one text
    out. `TimelineEditor.replace_keys` wraps it as one undo step written at once."""
    low, high = span
    if high < low:
        raise EditError(f"span {low:g}..{high:g} s ends before it starts", path)
    outside = [k.time for k in keys if not low - SAME_TIME_S <= k.time <= high + SAME_TIME_S]
    if outside:
        raise EditError(f"key at {outside[0]:g} s is outside the span {low:g}..{high:g} s", path)
    edit = remove_keys(text, path, param_id, span, tempo)
    if not keys:
        return edit
    _, rows, _ = read_events(edit.text, path, tempo, edit.parsed)
    return _insert_keys(edit.text, path, param_id, keys, rows, tempo)


def _inside(t: float, span: tuple[float, float] | None) -> bool:
    return span is None or span[0] - SAME_TIME_S <= t <= span[1] + SAME_TIME_S


def _insert_keys(
    text: str,
    path: Path,
    param_id: str,
    keys: Sequence[NewKey],
    rows: Sequence[EventRow],
    tempo: TempoMapLike | None,
) -> SceneEdit:
    """`keys` inserted, each before the parameter's first later key (appended when none)."""
    places = [(r.start, r.index) for r in key_rows(rows, param_id)]  # (time, table index)
    edit = _unchanged(text, path, tempo)
    for key in keys:
        start = key.written or At(key.time)
        event = NewEvent(PARAM_PREFIX + param_id, KEY_ACTION, start, None, key.value,
                         key.interpolation)  # fmt: skip
        following = [index for start, index in places if start > key.time]
        if following:
            index = min(following)
            edit = _insert_event(edit.text, path, index, event, tempo)
            places = [(t, i + 1 if i >= index else i) for t, i in places]
        else:
            edit = add_event(edit.text, path, event, tempo)
            index = edit.index
        places.append((key.time, index))
    return edit


def _insert_event(
    text: str, path: Path, index: int, event: NewEvent, tempo: TempoMapLike | None
) -> SceneEdit:
    """The text with `event` as the `index`-th [[events]] table (the one there moves down,
    with the comment above it)."""
    doc, data, scene_start = _open(text, path)
    new, values = new_event_table(event, scene_start, tempo, path)
    events: AoT = doc["events"]
    previous = events[index - 1] if index > 0 else _table_before(doc, "events")
    tail = _take_tail(previous) if previous is not None else []
    if previous is not None:
        _end_with_blank_line(previous)
    for item in tail:  # the blank line and comment above the table that moves down
        new.append(None, item)
    if not tail:
        _end_with_blank_line(new)
    events.insert(index, new)
    old = list(data["events"])
    return _finish(doc, data, path, tempo, [*old[:index], values, *old[index:]], index)
