"""Presets: round trip, validation with lines, unknown ids kept, atomic writes, diff."""

import os

import pytest

from sandbox.core.atomic import write_atomic
from sandbox.core.errors import PresetError
from sandbox.core.params import ParamSpec, Registry
from sandbox.files.presets import apply_preset, diff_values, load_preset, save_preset


def registry() -> Registry:
    reg = Registry()
    reg.declare(ParamSpec("earth.fraction", "float", 0.45, 0.0, 1.0, kind="bake"))
    reg.declare(ParamSpec("earth.sea", "color", (0.1, 0.2, 0.5), 0.0, 1.0))
    reg.declare(ParamSpec("ships.seed", "int", 7, 0, 1000))
    return reg


def test_round_trip_keeps_values_and_unknown_ids(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('schema = 1\n[earth]\nfraction = 0.3\n[old]\nthing = "kept"\n')
    reg = registry()
    preset = load_preset(path, reg)
    assert preset.values == {"earth.fraction": 0.3}
    assert preset.unknown == {"old.thing": "kept"}
    assert "unknown parameter old.thing" in str(preset.warnings[0])
    apply_preset(preset, reg)
    reg.set("earth.sea", (0.5, 0.5, 0.5))
    save_preset(path, reg, preset.unknown)
    again = load_preset(path, registry())
    assert again.values == {"earth.fraction": 0.3, "earth.sea": (0.5, 0.5, 0.5), "ships.seed": 7}
    assert again.unknown == {"old.thing": "kept"}


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        ("schema = 1\n[earth]\nfraction = 2.0\n", 3, "earth.fraction: 2.0 is outside"),
        ("schema = 1\n\n[ships]\nseed = 1.5\n", 4, "whole number"),
        ("schema = 1\n[earth]\nsea = [1, 2]\n", 3, "3 numbers"),
        ("schema = 9\n", 1, "schema 9"),
        ("[earth]\nfraction = 0.2\n", 1, "missing 'schema"),
        ("schema = 1\n[earth\n", 2, "TOML syntax"),
    ],
)
def test_validation_names_file_line_and_parameter(tmp_path, text, line, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(PresetError) as info:
        load_preset(path, registry())
    assert info.value.line == line
    assert fragment in str(info.value)
    assert str(info.value).startswith(f"{path}:{line}:")


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(PresetError, match="not found"):
        load_preset(tmp_path / "none.toml", registry())
    garbage = tmp_path / "g.toml"
    garbage.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(PresetError, match="UTF-8"):
        load_preset(garbage, registry())


def test_failed_atomic_write_leaves_old_file_whole(tmp_path, monkeypatch):
    path = tmp_path / "p.toml"
    path.write_text("old content\n")

    def full_disk(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(OSError):
        write_atomic(path, "new content\n")
    assert path.read_text() == "old content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["p.toml"]


def test_diff_values():
    a = {"earth.fraction": 0.3, "ships.seed": 1}
    b = {"earth.fraction": 0.3, "ships.seed": 2, "sun.rays": 8}
    assert diff_values(a, b) == [("ships.seed", 1, 2), ("sun.rays", None, 8)]
