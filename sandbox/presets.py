"""Presets: parameter values in TOML keyed by stable ids, with a schema version.

    schema = 1
    [earth]
    fraction = 0.45      # the id earth.fraction

Loading validates every value against the registry and reports `path:line: id: problem` — never
a silent clamp. Ids the registry does not know are kept (a shader may declare them again later)
and reported as warnings. Saving is atomic.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from sandbox.atomic import write_atomic
from sandbox.errors import ParamError, PresetError, Problem
from sandbox.params import Registry, Value
from sandbox.tomlfile import read_toml

SCHEMA_VERSION = 1


@dataclass
class Preset:
    """Values by parameter id, plus ids not in the registry (kept verbatim for saving)."""

    values: dict[str, Value] = field(default_factory=dict)
    unknown: dict[str, Any] = field(default_factory=dict)
    warnings: list[Problem] = field(default_factory=list)

    def all_values(self) -> dict[str, Any]:
        return {**self.unknown, **self.values}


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


def preset_text(values: dict[str, Any]) -> str:
    """The TOML text of a preset holding `values` (dotted ids), tables sorted by id."""
    nested: dict[str, Any] = {}
    for param_id in sorted(values):
        *groups, name = param_id.split(".")
        table = nested
        for group in groups:
            table = table.setdefault(group, {})
        value = values[param_id]
        table[name] = list(value) if isinstance(value, tuple) else value
    header = "# Intro sandbox preset: parameter values by stable id.\n"
    return header + tomli_w.dumps({"schema": SCHEMA_VERSION, **nested})


def save_preset(path: Path, registry: Registry, unknown: dict[str, Any] | None = None) -> None:
    """Write every registry value (and the unknown ids kept from loading) atomically."""
    write_atomic(path, preset_text({**(unknown or {}), **registry.values}))


def diff_values(a: dict[str, Any], b: dict[str, Any]) -> list[tuple[str, Any, Any]]:
    """(id, value in a, value in b) for every id whose values differ; None where missing."""
    ids = sorted(set(a) | set(b))
    return [(i, a.get(i), b.get(i)) for i in ids if a.get(i) != b.get(i)]
