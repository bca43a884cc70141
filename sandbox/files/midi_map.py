"""MIDI mappings: which controller control drives which parameter, kept in the project.

The file is `<project>/midi/mappings.toml`, written by the window's "Learn MIDI" and free to edit:

    schema = 1

    [[mapping]]
    param = "earth.fraction"     # the parameter's stable id
    port = "nanoKONTROL2:nanoKONTROL2 MIDI 1"   # by name: ALSA's client:port numbers dropped
    channel = 1                  # 1..16
    control = "cc"               # cc | cc14 (MSB 0-31 with LSB +32) | note | pitch_bend
    number = 7                   # the CC (the MSB for cc14) or the note; 0 for pitch_bend
    mode = "absolute"            # see MODES
    takeover = true              # a control far from the value does nothing until it passes it
    smoothing = 0.06             # seconds to get most of the way to a new value (0: at once)

A pad can recall a preset: `control = "note"`, `mode = "preset"`, `preset = "sunset.toml"`, no
`param`. Reading validates everything and raises `MidiMapError` at `path:line`; writing edits the
existing document with tomlkit (comments and order kept) and replaces the file atomically.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import tomlkit
from tomlkit.exceptions import TOMLKitError

from sandbox.core.errors import SandboxError
from sandbox.core.tomlfile import parse_toml

SCHEMA_VERSION = 1
CONTROLS = ("cc", "cc14", "note", "pitch_bend")
ABSOLUTE = "absolute"
RELATIVE_MODES = ("relative-twos", "relative-offset", "relative-sign")
NOTE_MODES = ("toggle", "hold", "step", "preset")
MODES = (ABSOLUTE, *RELATIVE_MODES, *NOTE_MODES)
# Which modes each control can have (a CC pad can toggle or be held as a note can).
MODES_OF = {
    "cc": (ABSOLUTE, *RELATIVE_MODES, "toggle", "hold"),
    "cc14": (ABSOLUTE,),
    "pitch_bend": (ABSOLUTE,),
    "note": NOTE_MODES,
}
DEFAULT_SMOOTHING_S = 0.06
FIELDS = ("param", "port", "channel", "control", "number", "mode", "takeover", "smoothing")
OPTIONAL = ("step", "preset")
HEADER = (
    "MIDI mappings of this project: written by the window's Learn MIDI (right-click a slider),\n"
    "free to edit; fields are described in docs/midi.md. Saved, the window reloads it.\n"
)
_ALSA_NUMBERS = re.compile(r"\s+\d+:\d+$")
_WINDOWS_INDEX = re.compile(r"\s+\d+$")


class MidiMapError(SandboxError):
    """A mapping file that cannot be used: bad TOML, an unknown field or value."""


@dataclass(frozen=True)
class Mapping:
    """One control bound to one parameter (or, for a preset pad, to a preset)."""

    param: str | None
    port: str
    channel: int  # 0..15 as MIDI counts; the file says 1..16
    control: str
    number: int
    mode: str = ABSOLUTE
    takeover: bool = True
    smoothing: float = DEFAULT_SMOOTHING_S
    step: float | None = None  # relative: per tick (default: 1/127 of the range, 1 for an int)
    preset: str | None = None
    line: int = 0  # where it is in the file (0: not from a file)

    @property
    def source(self) -> tuple[str, int, str, int]:
        """The control it listens to: port, channel, kind, number."""
        return (self.port, self.channel, self.control, self.number)

    @property
    def target(self) -> str:
        """What it drives: a parameter id, or `preset:NAME`."""
        return self.param if self.param is not None else f"preset:{self.preset}"

    def describe(self) -> str:
        """`port ch1 CC 7` and the like, as the panel and `sandbox midi` show a control."""
        kind = {"cc": "CC", "cc14": "CC14", "note": "note", "pitch_bend": "pitch bend"}
        number = "" if self.control == "pitch_bend" else f" {self.number}"
        return f"{self.port} ch{self.channel + 1} {kind[self.control]}{number}"


def port_key(name: str, api: str = "") -> str:
    """A port's name as a mapping stores it: without the numbers the system gives it (ALSA's
    `20:0` client:port, Windows' index), which change from one plug-in to the next."""
    name = _ALSA_NUMBERS.sub("", name)
    return _WINDOWS_INDEX.sub("", name) if api == "WINDOWS_MM" else name


def load_mappings(path: Path) -> list[Mapping]:
    """The mappings in `path` (none when it does not exist); MidiMapError at path:line."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError) as exc:
        raise MidiMapError(f"cannot read: {exc}", path) from None
    return parse_mappings(text, path)


def parse_mappings(text: str, path: Path | str) -> list[Mapping]:
    """Validate a mapping file's text; every problem names its line."""
    data, lines = parse_toml(text, path, MidiMapError)
    schema = data.get("schema")
    if schema != SCHEMA_VERSION:
        raise MidiMapError(f"expected 'schema = {SCHEMA_VERSION}'", path, lines.line("schema") or 1)
    unknown = sorted(set(data) - {"schema", "mapping"})
    if unknown:
        raise MidiMapError(f"unknown key {unknown[0]!r}", path, lines.line(unknown[0]))
    tables = data.get("mapping", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise MidiMapError("'mapping' must be [[mapping]] tables", path, lines.line("mapping"))
    mappings: list[Mapping] = []
    seen: dict[tuple[str, int, str, int], int] = {}
    for index, table in enumerate(tables):
        mapping = _mapping(table, path, lambda *key, i=index: lines.line("mapping", i, *key))
        if mapping.source in seen:
            raise MidiMapError(
                f"{mapping.describe()} is mapped twice (first at line {seen[mapping.source]})",
                path,
                mapping.line,
            )
        seen[mapping.source] = mapping.line
        mappings.append(mapping)
    return mappings


def _mapping(table: dict[str, Any], path: Path | str, line: Any) -> Mapping:
    def fail(message: str, key: str = "") -> MidiMapError:
        return MidiMapError(message, path, line(key) if key else line())

    extra = sorted(set(table) - set(FIELDS) - set(OPTIONAL))
    if extra:
        raise fail(f"unknown field {extra[0]!r} (fields: {', '.join(FIELDS + OPTIONAL)})", extra[0])
    for key in ("port", "channel", "control"):
        if key not in table:
            raise fail(f"missing {key!r}")
    control = table["control"]
    if control not in CONTROLS:
        raise fail(f"control {control!r}: expected one of {', '.join(CONTROLS)}", "control")
    port = table["port"]
    if not isinstance(port, str) or not port:
        raise fail("port: expected the port's name", "port")
    channel = _integer(table["channel"], 1, 16, "channel", fail)
    high = 31 if control == "cc14" else 127
    number = table.get("number", 0) if control == "pitch_bend" else table.get("number")
    number = _integer(number, 0, 0 if control == "pitch_bend" else high, "number", fail)
    default_mode = "toggle" if control == "note" else ABSOLUTE
    mode = table.get("mode", default_mode)
    if mode not in MODES_OF[control]:
        choices = ", ".join(MODES_OF[control])
        raise fail(f"mode {mode!r} for a {control}: expected one of {choices}", "mode")
    param, preset = table.get("param"), table.get("preset")
    if mode == "preset":
        if not isinstance(preset, str) or not preset or param is not None:
            raise fail("a preset pad names its `preset` (a file in presets/) and no param")
    elif not isinstance(param, str) or not param:
        raise fail("param: expected a parameter id", "param")
    takeover = table.get("takeover", True)
    if not isinstance(takeover, bool):
        raise fail("takeover: expected true or false", "takeover")
    smoothing = _number(table.get("smoothing", DEFAULT_SMOOTHING_S), 0.0, 10.0, "smoothing", fail)
    step = table.get("step")
    if step is not None:
        step = _number(step, -1e9, 1e9, "step", fail)
    return Mapping(
        param, port, channel - 1, control, number, mode, takeover, smoothing, step, preset, line()
    )


def _integer(value: Any, low: int, high: int, key: str, fail: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise fail(f"{key}: expected a whole number {low}..{high}, got {value!r}", key)
    return value


def _number(value: Any, low: float, high: float, key: str, fail: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
        raise fail(f"{key}: expected a number {low:g}..{high:g}, got {value!r}", key)
    return float(value)


def mappings_text(old_text: str, mappings: Sequence[Mapping]) -> str:
    """The file's new text: `old_text` (may be empty) with its [[mapping]] tables made these,
    a table that stays keeping its comments; other comments and keys kept as they were."""
    try:
        doc = tomlkit.parse(old_text) if old_text.strip() else _new_document()
    except TOMLKitError:
        doc = _new_document()  # a file that does not parse was refused on load: start clean
    kept: dict[tuple[str, int, str, int], Any] = {}
    for table in doc.get("mapping", []):
        try:
            source = (table["port"], int(table["channel"]) - 1, table["control"], table["number"])
        except (KeyError, TypeError, ValueError):
            continue
        kept.setdefault(source, table)
    tables = tomlkit.aot()
    for mapping in mappings:
        table = kept.get(mapping.source, tomlkit.table())
        for key, value in _fields(mapping).items():
            if value is None:
                if key in table:
                    del table[key]
            elif table.get(key) != value:
                table[key] = value
        tables.append(table)
    if "mapping" in doc:
        del doc["mapping"]
    if tables:
        doc.append("mapping", tables)
    return tomlkit.dumps(doc)


def _new_document() -> tomlkit.TOMLDocument:
    doc = tomlkit.document()
    for line in HEADER.splitlines():
        doc.add(tomlkit.comment(line))
    doc.add("schema", SCHEMA_VERSION)
    return doc


def _fields(mapping: Mapping) -> dict[str, Any]:
    return {
        "param": mapping.param,
        "preset": mapping.preset,
        "port": mapping.port,
        "channel": mapping.channel + 1,
        "control": mapping.control,
        "number": mapping.number,
        "mode": mapping.mode,
        "takeover": mapping.takeover,
        "smoothing": mapping.smoothing,
        "step": mapping.step,
    }


def rebind(mappings: Sequence[Mapping], new: Mapping) -> list[Mapping]:
    """`mappings` with `new` in: it replaces what drove the same target and what listened to
    the same control (one control drives one thing; Learn again moves a parameter)."""
    out = [m for m in mappings if m.target != new.target and m.source != new.source]
    return [*out, replace(new, line=0)]
