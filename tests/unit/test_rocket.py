"""GNU Rocket's XML, written here from the format as the editor saves it: tracks to keys
(components joined, rows to times), the edge cases (keys before row 0, two keys on a row,
unknown tracks, bad numbers), and keys back to XML that imports unchanged."""

from __future__ import annotations

import pytest

from sandbox.core.errors import SandboxError
from sandbox.core.params import ParamSpec
from sandbox.files.rocket import export_tracks, import_tracks, parse_rocket, track_target
from sandbox.timeline.keys import Key, KeyTrack

SPECS = {
    s.id: s
    for s in (
        ParamSpec("grade.exposure", "float", 1.0, 0.0, 4.0),
        ParamSpec("bloom.tint", "color", (1.0, 1.0, 1.0)),
        ParamSpec("nebula.steps", "int", 24, 4, 96),
    )
}
ROWS_PER_S = 8.0  # 120 bpm at 4 rows per beat


def row_seconds(row: float) -> float:
    return row / ROWS_PER_S


def seconds_row(t: float) -> float:
    return t * ROWS_PER_S


EDITOR_FILE = """<?xml version="1.0" encoding="utf-8"?>
<sync rows="128">
\t<tracks>
\t\t<track name="grade:exposure" folded="0" muteKeyCount="0" color="ff00ff">
\t\t\t<key row="0" value="0.500000" interpolation="2"/>
\t\t\t<key row="16" value="1.500000" interpolation="1"/>
\t\t\t<key row="32" value="1.000000" interpolation="0"/>
\t\t</track>
\t\t<track name="bloom:tint.x"><key row="8" value="1.0" interpolation="1"/></track>
\t\t<track name="bloom:tint.y"><key row="8" value="0.5" interpolation="1"/></track>
\t\t<track name="bloom:tint.z"><key row="8" value="0.25" interpolation="1"/></track>
\t\t<track name="camera:shake"><key row="4" value="1.0" interpolation="0"/></track>
\t</tracks>
</sync>
"""


def test_tracks_map_to_parameters_and_components():
    assert track_target("grade:exposure") == ("grade.exposure", None)
    assert track_target("grade.exposure") == ("grade.exposure", None)
    assert track_target("bloom:tint.y") == ("bloom.tint", 1)
    assert track_target("bloom.tint.b") == ("bloom.tint", 2)
    assert track_target("Camera Shake") is None


def test_an_editor_file_imports_with_unknown_tracks_named():
    imported = import_tracks(parse_rocket(EDITOR_FILE), SPECS, row_seconds)
    assert imported.keys["grade.exposure"] == [
        Key(0.0, (0.5,), "smooth"), Key(2.0, (1.5,), "linear"), Key(4.0, (1.0,), "step")
    ]  # fmt: skip
    assert imported.keys["bloom.tint"] == [Key(1.0, (1.0, 0.5, 0.25), "linear")]
    assert imported.warnings == ["track camera:shake: no parameter of this project; left out"]


def test_keys_before_row_0_become_one_key_at_row_0_with_the_value_there():
    text = """<sync><tracks><track name="grade:exposure">
      <key row="-8" value="0.0" interpolation="1"/>
      <key row="-4" value="1.0" interpolation="1"/>
      <key row="4" value="3.0" interpolation="0"/>
    </track></tracks></sync>"""
    imported = import_tracks(parse_rocket(text), SPECS, row_seconds)
    assert imported.keys["grade.exposure"] == [Key(0.0, (2.0,), "linear"), Key(0.5, (3.0,), "step")]
    assert "before row 0" in imported.warnings[0]


def test_two_keys_on_one_row_keep_the_last_and_ints_step():
    text = """<sync><tracks><track name="nebula:steps">
      <key row="4" value="10" interpolation="1"/>
      <key row="4" value="12.4" interpolation="1"/>
      <key row="8" value="40" interpolation="0"/>
    </track></tracks></sync>"""
    imported = import_tracks(parse_rocket(text), SPECS, row_seconds)
    assert imported.keys["nebula.steps"] == [Key(0.5, (12.0,), "step"), Key(1.0, (40.0,), "step")]
    assert any("two keys on row 4" in w for w in imported.warnings)
    assert any("its key at row 4 steps" in w for w in imported.warnings)


def test_a_vector_needs_every_component_and_a_number_no_component():
    text = """<sync><tracks>
      <track name="bloom:tint.x"><key row="0" value="1" interpolation="0"/></track>
      <track name="grade:exposure.x"><key row="0" value="1" interpolation="0"/></track>
    </tracks></sync>"""
    imported = import_tracks(parse_rocket(text), SPECS, row_seconds)
    assert imported.keys == {}
    assert any("no track for .y, .z" in w for w in imported.warnings)
    assert any("grade.exposure is a float, it takes a whole-value track" in w
               for w in imported.warnings)  # fmt: skip


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<sync><tracks><track name='a:b'><key row='x' value='1'/></track></tracks></sync>",
         "not a number"),
        ("<sync><tracks><track name='a:b'><key row='1' value='nan'/></track></tracks></sync>",
         "is not finite"),
        ("<sync><tracks><track name='a:b'><key row='1' value='1' interpolation='7'/>"
         "</track></tracks></sync>", "is not 0..3"),
        ("<sync><tracks><track/></tracks></sync>", "without a name"),
        ("<sync>", "not Rocket XML"),
        ("<html/>", "no <tracks>"),
    ],
)  # fmt: skip
def test_bad_files_are_refused(text, message):
    with pytest.raises(SandboxError, match=message):
        parse_rocket(text, "f.rocket")


def test_import_export_import_is_unchanged():
    first = import_tracks(parse_rocket(EDITOR_FILE), SPECS, row_seconds)
    tracks = {pid: KeyTrack(keys) for pid, keys in first.keys.items()}
    text, warnings = export_tracks(tracks, SPECS, seconds_row)
    assert warnings == []
    assert '<track name="bloom:tint.z">' in text and 'rows="33"' in text
    again = import_tracks(parse_rocket(text), SPECS, row_seconds)
    assert again.keys == first.keys and again.warnings == []


def test_export_names_what_rocket_cannot_hold():
    track = KeyTrack([Key(0.01, (1.0,), "in_out_sine"), Key(1.0, (2.0,))])
    text, warnings = export_tracks({"grade.exposure": track}, SPECS, seconds_row)
    assert any("between rows; moved to row 0" in w for w in warnings)
    assert any("eases in_out_sine, which Rocket has not; written as linear" in w for w in warnings)
    assert 'interpolation="1"' in text
