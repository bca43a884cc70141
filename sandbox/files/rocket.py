"""GNU Rocket's sync files: the editor's XML read into keys and keys written back as XML.

The editor saves `<sync rows="N"><tracks><track name="…"><key row="R" value="V"
interpolation="I"/>…</track></tracks></sync>` (older versions: `<rootElement>` around
`<tracks>`); interpolation 0..3 is step, linear, smooth, ramp (docs/keys.md has the formulas,
the same as ours). A row is a beat ÷ rows-per-beat: rows become times through the music's
tempo map, as a scene file's "bar:beat" does (row 0 is bar 1, beat 1). A track named
`group:name` or `group.name` is parameter `group.name`; `…name.x` (`.y .z .w`, or
`.r .g .b .a`) one component of a vector or colour parameter.

Pure: no files, no GL. `sandbox.cli.rocket_cli` reads and writes the files and the scene files.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from sandbox.core.errors import SandboxError
from sandbox.core.params import VECTOR_SIZES, ParamSpec
from sandbox.timeline.keys import ROCKET_NUMBERS, STEP, Key, KeyTrack

COMPONENTS = {"x": 0, "y": 1, "z": 2, "w": 3, "r": 0, "g": 1, "b": 2, "a": 3}
EXPORT_COMPONENTS = "xyzw"
_TRACK = re.compile(r"^([a-z][a-z0-9_]*)[:.]([a-z][a-z0-9_.]*?)(?:\.([xyzwrgba]))?$")


@dataclass(frozen=True)
class RocketKey:
    row: int
    value: float
    interpolation: int  # 0 step, 1 linear, 2 smooth, 3 ramp


@dataclass
class Imported:
    """What a Rocket file gives: keys (absolute times) by parameter id, and what was left
    out or changed on the way, one line each."""

    keys: dict[str, list[Key]] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


def parse_rocket(text: str, path: str = "") -> dict[str, list[RocketKey]]:
    """The tracks of a Rocket XML file by name, keys in file order; SandboxError when the
    text is not one (with the line of an XML error)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SandboxError(f"not Rocket XML: {exc.msg}", path, exc.position[0]) from None
    tracks_element = root.find("tracks") if root.tag != "tracks" else root
    if tracks_element is None:
        raise SandboxError("not a Rocket file: no <tracks> element", path)
    tracks: dict[str, list[RocketKey]] = {}
    for track in tracks_element.findall("track"):
        name = track.get("name")
        if not name:
            raise SandboxError("a <track> without a name", path)
        keys = tracks.setdefault(name, [])
        for key in track.findall("key"):
            try:
                row = int(key.get("row", ""))
                value = float(key.get("value", ""))
                interpolation = int(key.get("interpolation", "0"))
            except ValueError:
                raise SandboxError(f"track {name}: a key's row, value or interpolation is "
                                   f"not a number: {ET.tostring(key, 'unicode').strip()}",
                                   path) from None  # fmt: skip
            if not math.isfinite(value):
                raise SandboxError(f"track {name}: key at row {row}: {value} is not finite", path)
            if not 0 <= interpolation < len(ROCKET_NUMBERS):
                raise SandboxError(f"track {name}: key at row {row}: interpolation "
                                   f"{interpolation} is not 0..3", path)  # fmt: skip
            keys.append(RocketKey(row, value, interpolation))
    return tracks


def track_target(name: str) -> tuple[str, int | None] | None:
    """(parameter id, component or None) a track name maps to, or None."""
    match = _TRACK.match(name)
    if not match:
        return None
    group, rest, component = match.groups()
    return f"{group}.{rest}", COMPONENTS[component] if component else None


def _rocket_value(keys: Sequence[RocketKey], row: float) -> float:
    """The track's value at `row`, as Rocket's player computes it."""
    track = KeyTrack(Key(float(k.row), (k.value,), ROCKET_NUMBERS[k.interpolation]) for k in keys)
    return track.value(row)[0]


def import_tracks(
    tracks: Mapping[str, list[RocketKey]],
    specs: Mapping[str, ParamSpec],
    row_seconds: Callable[[float], float],
) -> Imported:
    """Keys for the parameters the tracks name. Rows become seconds by `row_seconds`; keys
    on one row keep the last; keys before row 0 (the intro's start) are replaced by one key
    at row 0 with the value there; component tracks of a vector are joined (each component
    evaluated at every row any of them has a key on)."""
    out = Imported()
    by_param: dict[str, dict[int | None, list[RocketKey]]] = {}
    for name, keys in tracks.items():
        target = track_target(name)
        spec = specs.get(target[0]) if target else None
        if target is None or spec is None:
            out.warnings.append(f"track {name}: no parameter of this project; left out")
            continue
        size = VECTOR_SIZES.get(spec.type, 1)
        component = target[1]
        if (component is None) != (size == 1) or (component is not None and component >= size):
            what = "a component track" if size > 1 else "a whole-value track"
            out.warnings.append(f"track {name}: {spec.id} is a {spec.type}, it takes {what} "
                                "(.x .y .z, or none for a number); left out")  # fmt: skip
            continue
        if not keys:
            continue
        by_param.setdefault(spec.id, {})[component] = _one_per_row(name, keys, out.warnings)
    for param_id, parts in by_param.items():
        spec = specs[param_id]
        size = VECTOR_SIZES.get(spec.type, 1)
        missing = [EXPORT_COMPONENTS[c] for c in range(size) if size > 1 and c not in parts]
        if missing:
            out.warnings.append(f"{param_id}: no track for .{', .'.join(missing)}; the "
                                "tuned value is not known to Rocket: left out")  # fmt: skip
            continue
        out.keys[param_id] = _joined(param_id, spec, parts, row_seconds, out.warnings)
    return out


def _one_per_row(name: str, keys: list[RocketKey], warnings: list[str]) -> list[RocketKey]:
    rows: dict[int, RocketKey] = {}
    for key in keys:
        if key.row in rows:
            warnings.append(f"track {name}: two keys on row {key.row}; the last one kept")
        rows[key.row] = key
    return [rows[r] for r in sorted(rows)]


def _joined(
    param_id: str,
    spec: ParamSpec,
    parts: Mapping[int | None, list[RocketKey]],
    row_seconds: Callable[[float], float],
    warnings: list[str],
) -> list[Key]:
    order = sorted(parts, key=lambda c: c or 0)
    rows = sorted({k.row for keys in parts.values() for k in keys})
    if len({tuple(k.row for k in keys) for keys in parts.values()}) > 1:
        warnings.append(f"{param_id}: its component tracks have keys on different rows; each "
                        "component is taken at every row any of them has a key on")  # fmt: skip
    if rows[0] < 0:
        warnings.append(f"{param_id}: keys before row 0 (before the intro starts) become one "
                        "key at row 0 with the value there")  # fmt: skip
        rows = [0, *(r for r in rows if r > 0)]
    step = spec.type in ("int", "bool")
    keys = []
    for row in rows:
        value = tuple(_rocket_value(parts[c], row) for c in order)
        names = {_governing(parts[c], row) for c in order}
        interpolation = names.pop() if len(names) == 1 else "linear"
        if names:
            warnings.append(f"{param_id}: components interpolate differently after row {row}; "
                            "linear kept")  # fmt: skip
        if step and interpolation != STEP:
            warnings.append(f"{param_id} is a{'n' if spec.type == 'int' else ''} {spec.type}: "
                            f"its key at row {row} steps")  # fmt: skip
            interpolation = STEP
        if spec.type == "int":
            value = (float(round(value[0])),)
        elif spec.type == "bool":
            value = (1.0 if value[0] >= 0.5 else 0.0,)
        keys.append(Key(row_seconds(row), value, interpolation))
    return keys


def _governing(part: Sequence[RocketKey], row: int) -> str:
    """How a track goes on after `row`: its last key's interpolation there (a track holds
    its first value before its first key)."""
    before = [k for k in part if k.row <= row]
    return ROCKET_NUMBERS[before[-1].interpolation] if before else STEP


def export_tracks(
    tracks: Mapping[str, KeyTrack],
    specs: Mapping[str, ParamSpec],
    seconds_row: Callable[[float], float],
) -> tuple[str, list[str]]:
    """The Rocket XML of the parameters' keys (rows rounded to whole rows) and the warnings:
    a key off the row grid moved, an interpolation Rocket does not have written as linear."""
    warnings: list[str] = []
    root = ET.Element("sync")
    tracks_element = ET.SubElement(root, "tracks")
    last_row = 0
    for param_id in sorted(tracks):
        spec = specs.get(param_id)
        size = VECTOR_SIZES.get(spec.type, 1) if spec else len(tracks[param_id].keys[0].value)
        group, name = param_id.split(".", 1)
        names = [f"{group}:{name}"] if size == 1 else [
            f"{group}:{name}.{EXPORT_COMPONENTS[c]}" for c in range(size)
        ]  # fmt: skip
        elements = [ET.SubElement(tracks_element, "track", name=n) for n in names]
        for key in tracks[param_id].keys:
            exact = seconds_row(key.time)
            row = round(exact)
            if abs(exact - row) > 1e-3:
                warnings.append(f"{param_id}: key at {key.time:g} s is between rows; moved to "
                                f"row {row}")  # fmt: skip
            if key.interpolation in ROCKET_NUMBERS:
                number = ROCKET_NUMBERS.index(key.interpolation)
            else:
                number = 1
                warnings.append(f"{param_id}: key at {key.time:g} s eases {key.interpolation}, "
                                "which Rocket has not; written as linear")  # fmt: skip
            last_row = max(last_row, row)
            for element, value in zip(elements, key.value, strict=True):
                ET.SubElement(element, "key", row=str(row), value=repr(float(value)),
                              interpolation=str(number))  # fmt: skip
    root.set("rows", str(last_row + 1))
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(
        root, "unicode"
    ) + "\n", warnings
