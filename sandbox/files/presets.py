"""Presets: parameter values in TOML keyed by stable ids, with a schema version.

    schema = 1
    [earth]
    fraction = 0.45      # the id earth.fraction

Loading validates every value against the registry and reports `path:line: id: problem` — never
a silent clamp. Ids the registry does not know are kept (a shader may declare them again later)
and reported as warnings. Saving is atomic.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sandbox.core.atomic import write_atomic
from sandbox.core.errors import ParamError, PresetError, Problem
from sandbox.core.params import Registry, Value
from sandbox.core.tomlfile import read_toml

SCHEMA_VERSION = 1
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")  # ASCII only: str.isalnum() would pass "é"
MAX_ID_PARTS = 16  # dotted keys can nest tables thousands deep; ids have two or three parts


@dataclass
class Preset:
    """Values by parameter id, plus ids not in the registry (kept verbatim for saving)."""

    values: dict[str, Value] = field(default_factory=dict)
    unknown: dict[str, Any] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)


def flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested TOML tables → dotted ids (`{"earth": {"fraction": 1}}` → `{"earth.fraction": 1}`)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, dotted + "."))
        else:
            out[dotted] = value
    return out


def _too_deep(table: dict[str, Any], depth: int = 1) -> list[str] | None:
    """The key path of a table nested deeper than MAX_ID_PARTS (flatten would recurse that deep)."""
    for key, value in table.items():
        if isinstance(value, dict):
            if depth >= MAX_ID_PARTS:
                return [key]
            found = _too_deep(value, depth + 1)
            if found is not None:
                return [key, *found]
    return None


def load_preset(path: Path, registry: Registry) -> Preset:
    """Read and validate a preset; raises PresetError naming the file, line and parameter."""
    data, lines = read_toml(path, PresetError)
    schema = data.pop("schema", None)
    if schema is None:
        raise PresetError(f"missing 'schema = {SCHEMA_VERSION}'", path, 1)
    if schema != SCHEMA_VERSION:
        raise PresetError(
            f"schema {schema!r} is not supported (this sandbox reads schema {SCHEMA_VERSION})",
            path,
            lines.line("schema"),
        )
    deep = _too_deep(data)
    if deep is not None:
        message = f"tables nested deeper than {MAX_ID_PARTS} levels"
        raise PresetError(message, path, lines.line(*deep))
    preset = Preset()
    for param_id, value in flatten(data).items():
        line = lines.line(*param_id.split("."))
        if param_id not in registry.specs:
            preset.unknown[param_id] = value
            preset.warnings.append(Problem(str(path), line, f"unknown parameter {param_id} (kept)"))
            continue
        try:
            preset.values[param_id] = registry.spec(param_id).coerce(value)
        except ParamError as exc:
            raise PresetError(exc.message, path, line) from None
    return preset


def apply_preset(preset: Preset, registry: Registry) -> None:
    """Set every known value of the preset; parameters it does not mention keep their value."""
    for param_id, value in preset.values.items():
        registry.set(param_id, value)


def preset_values(values: dict[str, Value], unknown: dict[str, Any] | None) -> dict[str, Any]:
    """What a save writes: `values` plus the kept unknown ids that fit beside them in TOML.

    An unknown id that is a table prefix of a known one, or has one as its prefix (`earth = 1`
    next to `earth.fraction`), cannot be written with it; the declared parameter wins."""
    tables = {prefix for param_id in values for prefix in _prefixes(param_id)}
    kept = {
        param_id: value
        for param_id, value in (unknown or {}).items()
        if param_id not in tables and not any(p in values for p in _prefixes(param_id))
    }
    return {**kept, **values}


def _prefixes(param_id: str) -> list[str]:
    """The table names an id sits in: `a.b.c` → `a`, `a.b`."""
    parts = param_id.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def preset_text(values: dict[str, Any]) -> str:
    """The TOML text of a preset holding `values` (dotted ids): one table per group, sorted."""
    groups: dict[str, dict[str, Any]] = {}
    for param_id in sorted(values):
        group, _, name = param_id.rpartition(".")
        groups.setdefault(group, {})[name] = values[param_id]
    lines = ["# Intro sandbox preset: parameter values by stable id.", f"schema = {SCHEMA_VERSION}"]
    # Top-level keys (group "") go before the first [table], or they would land in it.
    for group, members in sorted(groups.items(), key=lambda item: item[0] != ""):
        lines += ["", f"[{_toml_key(group)}]" if group else ""]
        lines += [f"{_toml_key(name)} = {_toml_value(value)}" for name, value in members.items()]
    return "\n".join(lines) + "\n"


def _toml_key(dotted: str) -> str:
    return ".".join(_key_part(p) for p in dotted.split("."))


def _key_part(key: str) -> str:
    """One key, bare when TOML allows it, else quoted (dots and all)."""
    return key if _BARE_KEY.fullmatch(key) else _toml_string(key)


def _toml_string(text: str) -> str:
    """A TOML basic string: JSON's escapes, minus the surrogate pairs TOML rejects, plus DEL."""
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_value(value: Any) -> str:
    """One TOML value on one line (inline arrays and tables), for values loaded from TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = ", ".join(f"{_key_part(k)} = {_toml_value(v)}" for k, v in value.items())
        return "{" + items + "}"
    return value.isoformat()  # TOML dates and times


def save_preset(path: Path, registry: Registry, unknown: dict[str, Any] | None = None) -> None:
    """Write every registry value (and the unknown ids kept from loading) atomically."""
    write_atomic(path, preset_text(preset_values(registry.values, unknown)))


def diff_values(a: dict[str, Any], b: dict[str, Any]) -> list[tuple[str, Any, Any]]:
    """(id, value in a, value in b) for every id whose values differ; None where missing."""
    ids = sorted(set(a) | set(b))
    return [(i, a.get(i), b.get(i)) for i in ids if a.get(i) != b.get(i)]
