"""Scene files (`scenes/*.toml`, one scene per file, played in filename order) → a `Timeline`.

Scene files are data: they are parsed with tomllib and checked field by field, never evaluated.
Every problem is reported as `path:line: message`; `validate_scenes` collects all of a folder's
problems (for `sandbox check`), `load_scene`/`load_scenes` raise the first as a `SceneError`.
Loading has no side effects, so a hot reload can simply call `load_scenes` again and keep the
last good Timeline when it raises.

A file holds a `[scene]` table (name; start and end in absolute seconds), `[[objects]]` and
`[[events]]`. Event times are seconds from the scene's start, or "bar:beat" strings (absolute,
resolved by the `bar_beat_to_seconds(bar, beat)` callable, which returns absolute seconds).
"""

from __future__ import annotations

import math
import os
import re
import sys
import unicodedata
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sandbox.core.errors import Problem, SandboxError, SceneError
from sandbox.core.project import outside, outside_message
from sandbox.core.tomlfile import KeyLines, parse_toml, read_toml
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.easing import EASINGS
from sandbox.timeline.keys import INTERPOLATIONS, KEY_ACTION, param_of
from sandbox.timeline.kinds import GLOBAL_TARGETS, KINDS, Field
from sandbox.timeline.model import TYPE_CHANNELS, Event, ObjectDecl, Scene

BarBeat = Callable[[int, float], float]
# What the window keeps beside a scene file when that file changed on disk under unsaved edits
# (sandbox.files.scene_session); never a scene.
CONFLICT_SUFFIX = ".conflict.toml"

_BAR_BEAT = re.compile(r"^\s*(\d+)\s*:\s*(\d+(?:\.\d*)?)\s*$")
_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")
_BAD = object()  # a field that was present but invalid (already reported)
_FLOAT_MAX = int(sys.float_info.max)
MAX_SCENE_NAME = 200


OBJECT_FIELDS: dict[str, Mapping[str, Field]] = {
    name: kind.fields for name, kind in KINDS.items() if kind.declarable
}
_PATH = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_\-]*(/[A-Za-z0-9_][A-Za-z0-9_\-]*)*$")


class _File:
    """Problems of one scene file, with the key lines to place them."""

    def __init__(self, path: Path, lines: KeyLines | None = None):
        self.path = path
        self.lines = lines
        self.problems: list[Problem] = []
        # Objects that failed validation: events may still name them without a second error.
        self.broken: dict[str, str] = {}

    def line(self, *keys: str | int) -> int:
        return self.lines.line(*keys) if self.lines else 0

    def report(self, message: str, *keys: str | int) -> None:
        self.problems.append(Problem(str(self.path), self.line(*keys), message))

    def value(self, table: Mapping[str, Any], key: str, field: Field, *where: str | int) -> Any:
        """The checked value of `table[key]`; the default when absent, _BAD when invalid."""
        here = (*where, key)
        if key not in table:
            if field.required:
                self.report(f"missing field '{key}'", *where)
                return _BAD
            return field.default
        raw = table[key]
        value = _convert(raw, field)
        if isinstance(value, str) and field.kind not in ("string", "path", "strings"):
            self.report(f"{key}: {value}, got {_show(raw)}", *here)
            return _BAD
        if field.kind in ("string", "path"):
            if not isinstance(raw, str) or not raw:
                self.report(f"{key}: expected a non-empty string, got {_show(raw)}", *here)
                return _BAD
            if field.choices and raw not in field.choices:
                self.report(f"{key}: {raw!r} is not one of {', '.join(field.choices)}", *here)
                return _BAD
            if field.kind == "path" and not _PATH.match(raw):
                self.report(f"{key}: expected a path under shaders/ like \"objects/ring\" "
                            f"(no extension, no ..), got {_show(raw)}", *here)  # fmt: skip
                return _BAD
            return raw
        if field.kind == "strings":
            names = raw if isinstance(raw, list) else None
            if names is None or not all(isinstance(n, str) and n for n in names):
                self.report(f"{key}: expected a list of names like [\"mars\"], got "
                            f"{_show(raw)}", *here)  # fmt: skip
                return _BAD
            if field.max_items is not None and len(names) > field.max_items:
                self.report(f"{key}: at most {field.max_items} names, got {len(names)}", *here)
                return _BAD
            return tuple(names)
        numbers = value if isinstance(value, tuple) else (value,)
        if field.kind != "bool":
            for number in numbers:
                if (field.low is not None and number < field.low) or (
                    field.high is not None and number > field.high
                ):
                    self.report(f"{key}: {_show(number)} is outside {_range(field)}", *here)
                    return _BAD
        if field.nonzero and not any(numbers):
            self.report(f"{key}: must not be all zeros", *here)
            return _BAD
        return value


def _convert(raw: Any, field: Field) -> Any:
    """Convert to the field's kind; a string result is what was wrong (for non-strings)."""
    if field.kind in ("string", "path", "strings"):
        return raw
    if field.kind == "bool":
        return raw if isinstance(raw, bool) else "expected true or false"
    if field.kind in ("vec3", "ints"):
        if not isinstance(raw, list) or (field.kind == "vec3" and len(raw) != 3) or not raw:
            return "expected 3 numbers [x, y, z]" if field.kind == "vec3" else "expected [1, 2, …]"
        kind = "number" if field.kind == "vec3" else "int"
        items = tuple(_number(item, kind) for item in raw)
        bad = next((item for item in items if isinstance(item, str)), None)
        return bad if bad is not None else items
    return _number(raw, field.kind)


def _number(raw: Any, kind: str) -> Any:
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        return "expected a whole number" if kind == "int" else "expected a number"
    if kind == "int":
        return raw if isinstance(raw, int) else "expected a whole number"
    if isinstance(raw, int) and abs(raw) > _FLOAT_MAX:  # float() would raise OverflowError
        return "expected a finite number"
    if not math.isfinite(raw):
        return "expected a finite number"
    return float(raw)


def _show(raw: Any) -> str:
    try:
        text = repr(raw)
    except RecursionError:  # tables nested thousands deep by dotted keys
        text = f"<deeply nested {type(raw).__name__}>"
    return text if len(text) <= 40 else text[:37] + "..."


def _range(field: Field) -> str:
    low = "" if field.low is None else f"{field.low:g}"
    high = "" if field.high is None else f"{field.high:g}"
    return f"{low}..{high}"


def parse_scene(
    path: str | Path, bar_beat_to_seconds: BarBeat | None = None
) -> tuple[Scene | None, list[Problem]]:
    """Read and check one scene file: the Scene (None when it has problems) and every problem."""
    path = Path(path)
    try:
        data, lines = read_toml(path, SceneError)
    except SceneError as exc:
        return None, [exc.problem]
    return _check_scene(path, data, lines, bar_beat_to_seconds)


def parse_scene_text(
    text: str, path: str | Path, bar_beat_to_seconds: BarBeat | None = None
) -> tuple[Scene | None, list[Problem]]:
    """`parse_scene` of a scene file's text that is not (or not yet) on disk at `path`."""
    parsed = parsed_scene(text, path, bar_beat_to_seconds)
    return parsed.scene, parsed.problems


@dataclass(frozen=True)
class ParsedScene:
    """A scene file's text parsed once: its Scene (None when it has problems), the problems,
    and the plain TOML data with its key lines (None when the TOML itself is broken), which
    the edit layer and the timeline's rows read instead of parsing the text again."""

    scene: Scene | None
    problems: list[Problem]
    data: dict[str, Any] | None = None
    lines: KeyLines | None = None


def parsed_scene(
    text: str, path: str | Path, bar_beat_to_seconds: BarBeat | None = None
) -> ParsedScene:
    """A scene file's text validated as `sandbox check` does, with what the parse read."""
    try:
        data, lines = parse_toml(text, path, SceneError)
    except SceneError as exc:
        return ParsedScene(None, [exc.problem])
    scene, problems = _check_scene(Path(path), data, lines, bar_beat_to_seconds)
    return ParsedScene(scene, problems, data, lines)


def _check_scene(
    path: Path, data: dict[str, Any], lines: KeyLines, bar_beat_to_seconds: BarBeat | None
) -> tuple[Scene | None, list[Problem]]:
    f = _File(path, lines)
    for key in data:
        if key not in ("scene", "objects", "events"):
            f.report(f"unknown table '{key}' (expected scene, objects, events)", key)
    header = _scene_header(f, data.get("scene"))
    objects = _objects(f, data.get("objects", []))
    events: list[Event] = []
    if header is not None:
        events = _events(f, data.get("events", []), header, objects, bar_beat_to_seconds)
    if f.problems or header is None:
        return None, sorted(f.problems, key=lambda p: p.line)
    name, start, end = header
    line = f.line("scene", "start")
    return Scene(name, start, end, tuple(objects.values()), tuple(events), str(path), line), []


def _scene_header(f: _File, table: Any) -> tuple[str, float, float] | None:
    if not isinstance(table, dict):
        f.report(
            "missing [scene] table (name, start, end)"
            if table is None
            else "[scene] must be a table",
            "scene",
        )
        return None
    for key in table:
        if key not in ("name", "start", "end"):
            f.report(f"scene: unknown field '{key}'", "scene", key)
    name = f.value(table, "name", Field("string", required=True), "scene")
    if name is not _BAD:
        problem = scene_name_problem(name)
        if problem:
            f.report(f"name: {problem}", "scene", "name")
            name = _BAD
    start = f.value(table, "start", Field("number", required=True, low=0.0), "scene")
    end = f.value(table, "end", Field("number", required=True), "scene")
    if _BAD in (name, start, end):
        return None
    if end <= start:
        f.report(f"scene end ({end:g} s) is not after its start ({start:g} s)", "scene", "end")
        return None
    return name, start, end


def scene_name_problem(name: str) -> str | None:
    """What is wrong with a scene name, or None: one line of text, at most
    MAX_SCENE_NAME characters, no control characters (a NUL would end the name in the
    intro's C data; CR, tabs and escapes garble the terminal and the panel)."""
    if len(name) > MAX_SCENE_NAME:
        return f"{len(name)} characters, more than {MAX_SCENE_NAME}"
    control = next((c for c in name if unicodedata.category(c) == "Cc"), None)
    if control is not None:
        return f"control character U+{ord(control):04X} in a scene name (one line of text)"
    return None


def unknown_textures(timeline: Timeline, textures: Collection[str]) -> list[Problem]:
    """Planets whose texture is no baked texture of the project (`textures`: the pass names),
    at the line of their `texture` (or of their `[[objects]]`: without `texture` the id names
    the texture). Checked against the passes found now, so it is asked again when they change."""
    problems = []
    known = ", ".join(sorted(textures)) or "none"
    for scene in timeline.scenes:
        index = {id(o): i for i, o in enumerate(scene.objects)}  # the file's [[objects]] order
        lines: KeyLines | None = None
        for obj in scene.objects:
            texture = obj.props.get("texture") if obj.type == "planet" else None
            if texture is None or texture in textures:
                continue
            if lines is None:
                lines = _key_lines(Path(scene.path))
            where = ("objects", index[id(obj)])
            line = lines.line(*where, "texture") if lines else 0  # else the [[objects]] line
            problems.append(
                Problem(
                    scene.path,
                    line,
                    f"texture: no baked texture {_show(texture)} for planet '{obj.id}' "
                    f"(shaders/textures/ has: {known})",
                )
            )
    return problems


def _key_lines(path: Path) -> KeyLines | None:
    try:
        return KeyLines(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError):
        return None  # changed since it loaded: the problem is still reported, at line 0


def _objects(f: _File, items: Any) -> dict[str, ObjectDecl]:
    if not isinstance(items, list):
        f.report("objects must be an array of tables: [[objects]]", "objects")
        return {}
    decls: dict[str, ObjectDecl] = {}
    first_line: dict[str, int] = {}
    index: dict[str, int] = {}
    for i, table in enumerate(items):
        if not isinstance(table, dict):
            f.report("each [[objects]] entry must be a table", "objects", i)
            continue
        decl = _object(f, table, i)
        if decl is None:
            kind = table.get("type")
            if isinstance(table.get("id"), str) and isinstance(kind, str) and kind in OBJECT_FIELDS:
                f.broken[table["id"]] = table["type"]
            continue
        if decl.id in decls:
            f.report(
                f"duplicate object id '{decl.id}' (first defined on line {first_line[decl.id]})",
                "objects",
                i,
                "id",
            )
            continue
        decls[decl.id] = decl
        index[decl.id] = i
        first_line[decl.id] = f.line("objects", i, "id") or f.line("objects", i)
    for decl in decls.values():
        planet = decl.props.get("landed_on")
        if planet is not None and (planet not in decls or decls[planet].type != "planet"):
            f.report(
                f"landed_on: no planet '{planet}' in this scene",
                "objects",
                index[decl.id],
                "landed_on",
            )
    return decls


def _object(f: _File, table: dict[str, Any], i: int) -> ObjectDecl | None:
    where = ("objects", i)
    kind = table.get("type")
    if not isinstance(kind, str) or kind not in OBJECT_FIELDS:
        known = ", ".join(OBJECT_FIELDS)
        if kind is None:
            f.report(f"missing field 'type' ({known})", *where)
        else:
            f.report(f"unknown object type {_show(kind)} (known: {known})", *where, "type")
        return None
    spec = KINDS[kind]
    fields = spec.fields
    ok = True
    object_id = table.get("id", kind if spec.default_id else None)
    if object_id is None:
        f.report(f"missing field 'id' of this {kind}", *where)
        ok = False
    elif not isinstance(object_id, str) or not _ID.match(object_id):
        f.report(f"id: expected a name like 'mars', got {_show(object_id)}", *where, "id")
        ok = False
    elif (object_id in GLOBAL_TARGETS or kind in GLOBAL_TARGETS) and object_id != kind:
        f.report(f"id: '{object_id}' is reserved; a {kind}'s id is '{kind}'", *where, "id")
        ok = False
    values: dict[str, Any] = {}
    for key in table:
        if key not in fields and key not in ("id", "type"):
            f.report(f"{kind}: unknown field '{key}' (known: {', '.join(fields)})", *where, key)
            ok = False
    for key, field in fields.items():
        values[key] = f.value(table, key, field, *where)
        ok = ok and values[key] is not _BAD
    pair = spec.exclusive
    if pair and all(key in table for key in pair):
        f.report(f"give either {pair[0]} or {pair[1]}, not both", *where, pair[1])
        ok = False
    if not ok:
        return None
    for key, message in spec.check(values) if spec.check else ():
        f.report(f"{kind}: {message}", *where, key if key in table else "type")
        ok = False
    if not ok:
        return None
    initial, props = spec.declare(object_id, values)
    origin = f"{f.path}:{f.line(*where, 'id') or f.line(*where)}"
    return ObjectDecl(object_id, kind, initial, props, origin)


def _events(
    f: _File,
    items: Any,
    header: tuple[str, float, float],
    objects: Mapping[str, ObjectDecl],
    bar_beat: BarBeat | None,
) -> list[Event]:
    if not isinstance(items, list):
        f.report("events must be an array of tables: [[events]]", "events")
        return []
    types = {t: t for t in GLOBAL_TARGETS}
    types.update(f.broken)
    types.update({d.id: d.type for d in objects.values()})
    events = []
    last_key: dict[str, float] = {}  # each parameter's latest key time in this file
    for i, table in enumerate(items):
        if not isinstance(table, dict):
            f.report("each [[events]] entry must be a table", "events", i)
            continue
        target = table.get("target")
        if isinstance(target, str) and param_of(target) is not None:
            event = _key_event(f, table, i, header, bar_beat, last_key)
        else:
            event = _event(f, table, i, header, objects, types, bar_beat)
        if event is not None:
            events.append(event)
    return events


_PARAM_ID = re.compile(r"^[a-z][a-z0-9_]*(\.[a-z][a-z0-9_]*)+$")
KEY_FIELDS = ("start", "target", "action", "params", "easing")


def _key_event(
    f: _File,
    table: dict[str, Any],
    i: int,
    header: tuple[str, float, float],
    bar_beat: BarBeat | None,
    last_key: dict[str, float],
) -> Event | None:
    """A key of a parameter (target `param:<id>`, action `key`; docs/keys.md). What the
    parameter is (its type, uniform or bake) is checked against the shaders' declarations
    by `key_problems`; here only what the file alone says."""
    where = ("events", i)
    _, scene_start, scene_end = header
    problems = len(f.problems)
    target = table["target"]
    param_id = param_of(target) or ""
    if not _PARAM_ID.match(param_id):
        f.report(f"key: {_show(target)} names no parameter id like 'param:bloom.intensity'",
                 *where, "target")  # fmt: skip
    for key in table:
        if key not in KEY_FIELDS:
            hint = " (a key is an instant: no end)" if key == "end" else ""
            f.report(f"key: unknown field '{key}'{hint} (known: {', '.join(KEY_FIELDS)})",
                     *where, key)  # fmt: skip
    for key in ("start", "action", "params"):
        if key not in table:
            f.report(f"key: missing field '{key}'", *where)
    if "action" in table and table["action"] != KEY_ACTION:
        f.report(f'a param: target takes action = "{KEY_ACTION}", not {_show(table["action"])}',
                 *where, "action")  # fmt: skip
    easing = table.get("easing", "linear")
    if not isinstance(easing, str) or easing not in INTERPOLATIONS:
        f.report(f"unknown interpolation {_show(easing)} (known: {', '.join(INTERPOLATIONS)})",
                 *where, "easing")  # fmt: skip
    params: tuple[float, ...] | None = None
    raw = table.get("params")
    if "params" in table:
        values = tuple(_number(v, "number") for v in raw) if isinstance(raw, list) else ()
        if not values or len(values) > 4 or any(isinstance(v, str) for v in values):
            f.report(f"params: a key's value is 1 to 4 finite numbers, got {_show(raw)}",
                     *where, "params")  # fmt: skip
        else:
            params = values
    start = _time(f, table, "start", header, bar_beat, *where)
    if start is not None and not 0.0 <= start <= scene_end - scene_start:
        f.report(f"key at {start:g} s from the scene start, outside the scene "
                 f"(0..{scene_end - scene_start:g} s)", *where, "start")  # fmt: skip
    elif start is not None and param_id in last_key and start <= last_key[param_id]:
        f.report(f"key of {param_id} at {start:g} s is not after the one before it "
                 f"({last_key[param_id]:g} s): keep a parameter's keys in time order, one per "
                 "time", *where, "start")  # fmt: skip
    if start is not None:
        last_key[param_id] = max(start, last_key.get(param_id, start))
    if len(f.problems) > problems or params is None or start is None:
        return None
    origin = f"{f.path}:{f.line(*where)}"
    at = scene_start + start
    return Event(at, at, target, KEY_ACTION, params, easing, {}, origin)


def _event(
    f: _File,
    table: dict[str, Any],
    i: int,
    header: tuple[str, float, float],
    objects: Mapping[str, ObjectDecl],
    types: Mapping[str, str],
    bar_beat: BarBeat | None,
) -> Event | None:
    where = ("events", i)
    _, scene_start, scene_end = header
    problems = len(f.problems)
    for key in ("start", "target", "action"):
        if key not in table:
            f.report(f"event: missing field '{key}'", *where)
    name = table.get("action")
    spec = ACTIONS.get(name) if isinstance(name, str) else None
    if "action" in table and spec is None:
        f.report(
            f"unknown action {_show(name)} (known: {', '.join(sorted(ACTIONS))})", *where, "action"
        )
    allowed = {
        "start",
        "end",
        "target",
        "action",
        "params",
        "easing",
        *(spec.options if spec else ()),
    }
    for key in table:
        if key not in allowed:
            f.report(
                f"event: unknown field '{key}' (known: {', '.join(sorted(allowed))})", *where, key
            )

    target = table.get("target")
    target_type = types.get(target) if isinstance(target, str) else None
    if "target" in table and target_type is None:
        known = ", ".join(sorted(types))
        f.report(
            f"unknown target {_show(target)} (objects of this scene: {known})", *where, "target"
        )
    if spec and target_type and spec.channel not in TYPE_CHANNELS[target_type]:
        can = sorted(t for t, channels in TYPE_CHANNELS.items() if spec.channel in channels)
        f.report(
            f"{spec.name} cannot act on {target_type} '{target}' (only on: {', '.join(can)})",
            *where,
            "action",
        )
    landed = (isinstance(target, str) and target in f.broken) or (
        target_type == "fleet" and objects[target].props.get("landed_on") is not None
    )
    if spec and spec.name == "lift_off" and target_type == "fleet" and not landed:
        f.report(
            f"lift_off: fleet '{target}' is not landed (give it landed_on = \"planet\")",
            *where,
            "action",
        )

    start = _time(f, table, "start", header, bar_beat, *where)
    end = _time(f, table, "end", header, bar_beat, *where) if "end" in table else start
    if start is not None and not 0.0 <= start <= scene_end - scene_start:
        f.report(
            f"event starts at {start:g} s from the scene start, outside the scene "
            f"(0..{scene_end - scene_start:g} s)",
            *where,
            "start",
        )
    if end is not None and "end" in table and not 0.0 <= end <= scene_end - scene_start:
        f.report(
            f"event ends at {end:g} s from the scene start, outside the scene "
            f"(0..{scene_end - scene_start:g} s): the scene would end before it does",
            *where,
            "end",
        )
    elif start is not None and end is not None and end < start:
        f.report(f"event end ({end:g} s) is before its start ({start:g} s)", *where, "end")

    easing = table.get("easing", "linear")
    if not isinstance(easing, str) or easing not in EASINGS:
        f.report(f"unknown easing {_show(easing)} (known: {', '.join(EASINGS)})", *where, "easing")

    params = _params(f, table.get("params", []), spec, *where)
    options: dict[str, str] = {}
    for key, option in spec.options.items() if spec else ():
        value = table.get(key, option.default)
        if value is None:
            f.report(f"{spec.name}: missing field '{key}' ({', '.join(option.choices)})", *where)
        elif value not in option.choices:
            f.report(
                f"{key}: {_show(value)} is not one of {', '.join(option.choices)}", *where, key
            )
        else:
            options[key] = value
    if len(f.problems) > problems or spec is None or params is None or start is None or end is None:
        return None
    origin = f"{f.path}:{f.line(*where)}"
    return Event(
        scene_start + start, scene_start + end, target, spec.name, params, easing, options, origin
    )


def _time(
    f: _File,
    table: Mapping[str, Any],
    key: str,
    header: tuple[str, float, float],
    bar_beat: BarBeat | None,
    *where: str | int,
) -> float | None:
    """Seconds from the scene start, from a number or an absolute "bar:beat"."""
    if key not in table:
        return None
    raw = table[key]
    if isinstance(raw, str):
        match = _BAR_BEAT.match(raw)
        if not match:
            f.report(
                f'{key}: expected seconds or "bar:beat" like "5:1", got {_show(raw)}', *where, key
            )
            return None
        if bar_beat is None:
            f.report(
                f'{key}: "{raw}" is bar:beat but no tempo map is loaded; use seconds', *where, key
            )
            return None
        try:
            seconds = float(bar_beat(int(match.group(1)), float(match.group(2))))
        except (SandboxError, ValueError, KeyError, IndexError, ArithmeticError) as exc:
            f.report(f'{key}: cannot place "{raw}": {exc}', *where, key)
            return None
        return seconds - header[1]
    value = _number(raw, "number")
    if isinstance(value, str):
        f.report(f'{key}: {value} or "bar:beat", got {_show(raw)}', *where, key)
        return None
    return value


def _params(f: _File, raw: Any, spec: Any, *where: str | int) -> tuple[float, ...] | None:
    if not isinstance(raw, list):
        f.report(f"params: expected a list of numbers, got {_show(raw)}", *where, "params")
        return None
    values = tuple(_number(item, "number") for item in raw)
    bad = next((v for v in values if isinstance(v, str)), None)
    if bad is not None:
        f.report(f"params: expected a list of numbers, got {_show(raw)}", *where, "params")
        return None
    if spec is None:
        return None
    if not spec.params.accepts(len(values)):
        f.report(
            f"params: {spec.name} takes {spec.params.describe()}, got {len(values)}",
            *where,
            "params",
        )
        return None
    full = spec.params.complete(values)
    for name, value in zip(spec.params.names, full, strict=False):
        low, high = spec.params.ranges.get(name, (-math.inf, math.inf))
        if not low <= value <= high:
            f.report(f"params: {name} = {value:g} is outside {low:g}..{high:g}", *where, "params")
            return None
    return values


def load_scene(path: str | Path, bar_beat_to_seconds: BarBeat | None = None) -> Scene:
    """One scene file as a Scene; raises SceneError (path:line) for its first problem."""
    scene, problems = parse_scene(path, bar_beat_to_seconds)
    if problems or scene is None:
        raise _error(problems)
    return scene


def scene_files(folder: str | Path) -> list[Path]:
    """The scene files of a folder, in play order (filename order)."""
    paths = sorted(Path(folder).glob("*.toml"))
    return [p for p in paths if not p.name.endswith(CONFLICT_SUFFIX)]


ParseScene = Callable[[Path], tuple[Scene | None, list[Problem]]]


def assemble_scenes(folder: str | Path, parse: ParseScene) -> tuple[list[Scene], list[Problem]]:
    """The scene files of `folder` in play order, each parsed by `parse` (from disk, or from
    the texts and parses the live window keeps: sandbox/files/scene_session.py), with the
    problems of all of them; a file linked to outside the project is refused unread, and a
    scene overlapping the one before is left out."""
    folder = Path(folder)
    if not folder.is_dir():
        return [], [Problem(str(folder), 0, "scene folder not found")]
    paths = scene_files(folder)
    if not paths:
        return [], [Problem(str(folder), 0, "no scene files (*.toml) in this folder")]
    scenes: list[Scene] = []
    problems: list[Problem] = []
    project = Path(os.path.abspath(folder)).parent  # the scenes folder's own link counts too
    for path in paths:
        real = outside(path, project)
        if real is not None:
            problems.append(Problem(str(path), 0, outside_message(real)))
            continue
        scene, found = parse(path)
        problems.extend(found)
        if scene is None:
            continue
        if scenes and scene.start < scenes[-1].end:
            prev = scenes[-1]
            problems.append(
                Problem(
                    str(path),
                    scene.line,
                    f"scene span {scene.start:g}..{scene.end:g} s overlaps {prev.path} "
                    f"({prev.start:g}..{prev.end:g} s); scenes play in filename order",
                )
            )
            continue
        scenes.append(scene)
    return scenes, problems


def _read_folder(folder: str | Path, bar_beat: BarBeat | None) -> tuple[list[Scene], list[Problem]]:
    return assemble_scenes(folder, lambda path: parse_scene(path, bar_beat))


def validate_scenes(
    folder: str | Path, bar_beat_to_seconds: BarBeat | None = None
) -> list[Problem]:
    """Every problem of every scene file in `folder`, in file order (empty when all is well)."""
    return _read_folder(folder, bar_beat_to_seconds)[1]


def load_scenes(folder: str | Path, bar_beat_to_seconds: BarBeat | None = None) -> Timeline:
    """All scene files of `folder`, in filename order, as a Timeline; raises SceneError."""
    return timeline_of(*_read_folder(folder, bar_beat_to_seconds))


def timeline_of(scenes: list[Scene], problems: list[Problem]) -> Timeline:
    """The Timeline of assembled scenes; SceneError carrying every problem when there are any."""
    if problems:
        raise _error(problems)
    return Timeline(scenes)


def _error(problems: list[Problem]) -> SceneError:
    first = problems[0]
    more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
    error = SceneError(first.message + more, first.path, first.line)
    error.problems = problems  # all of them, as ShaderCompileError carries its log's problems
    return error
