"""`sandbox keys` on a copy of the bundled intro: keys added, listed, changed and removed in
the scene files (the rest byte for byte), refused with `path:line` against the declarations."""

from __future__ import annotations

import json
import tomllib

import pytest

from sandbox.cli import main
from sandbox.core.project import new_project
from tests.keys_support import without_keys

pytestmark = pytest.mark.gl


@pytest.fixture
def project(tmp_path):
    project = new_project(tmp_path / "intro")
    # Without the bundled intro's own animation: these tests key from a clean slate (and its
    # in_out_sine keys would export to Rocket as linear, as the export warns).
    without_keys(project.root, "grade.exposure", "nebula.density", "bloom.intensity")
    return project


def keys(capsys, *words: str) -> tuple[int, str, str]:
    capsys.readouterr()
    status = main(["keys", *words])
    out, err = capsys.readouterr()
    return status, out, err


def test_add_list_set_remove_round_trip(project, capsys):
    root, sunrise = str(project.root), project.scenes / "01_sunrise.toml"
    departure = project.scenes / "02_departure.toml"
    before = sunrise.read_bytes(), departure.read_bytes()
    assert keys(capsys, "add", root, "grade.exposure", "12", "1.4")[0] == 0
    assert keys(capsys, "add", root, "grade.exposure", "2", "0.6", "easing=smooth")[0] == 0
    assert keys(capsys, "add", root, "grade.exposure", "25", "1.1")[0] == 0  # the next scene
    assert keys(capsys, "add", root, "grade.exposure", "11:1", "0.9")[0] == 0  # bar:beat
    assert '\nstart = "11:1"\ntarget = "param:grade.exposure"' in departure.read_text()
    assert keys(capsys, "remove", root, "grade.exposure", "11:1")[0] == 0
    status, out, _ = keys(capsys, "list", root, "grade.exposure", "--json")
    listed = json.loads(out)
    assert [(k["time"], k["value"], k["easing"], k["scene"]) for k in listed] == [
        (2.0, [0.6], "smooth", "sunrise"),
        (12.0, [1.4], "linear", "sunrise"),
        (25.0, [1.1], "linear", "departure"),
    ]
    lines = sunrise.read_text().splitlines()
    assert lines[listed[0]["line"] - 1] == "[[events]]"
    status, _, err = keys(capsys, "set", root, "grade.exposure", "12", "value=1.8", "time=14")
    assert status == 0, err
    events = tomllib.loads(sunrise.read_text())["events"]
    assert [e["start"] for e in events if e["target"] == "param:grade.exposure"] == [2.0, 14.0]
    status, _, err = keys(capsys, "add", root, "grade.exposure", "14", "1.0")
    assert status == 2 and "has a key at 14 s already" in err
    assert keys(capsys, "remove", root, "grade.exposure", "25")[0] == 0
    assert departure.read_bytes() == before[1]
    assert keys(capsys, "remove", root, "grade.exposure")[0] == 0
    assert sunrise.read_bytes() == before[0]


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (("bloom.tint", "3", "1,0.5"), "bloom.tint is a color: a key takes 3 numbers, got 2"),
        (("earth.fraction", "3", "0.5"), "earth.fraction is a bake parameter"),
        (("grade.exposure", "3", "nan"), "expected finite numbers"),
        (("grade.nope", "3", "1"), "no parameter grade.nope"),
        (("nebula.steps", "45", "8"), 'its keys step (write easing = "step")'),
    ],
)
def test_refused_keys_name_the_line_and_write_nothing(project, capsys, words, message):
    paths = sorted(project.scenes.glob("*.toml"))
    before = [p.read_bytes() for p in paths]
    status, _, err = keys(capsys, "add", str(project.root), *words)
    assert status == 2 and message in err, err
    if "finite" not in message:  # a value the command line refuses before any file
        assert f"{project.scenes}/" in err.splitlines()[0].split(": ")[0]
    assert [p.read_bytes() for p in paths] == before


ROCKET = """<?xml version="1.0" encoding="utf-8"?>
<sync rows="256"><tracks>
  <track name="grade:exposure">
    <key row="0" value="0.5" interpolation="2"/>
    <key row="64" value="1.5" interpolation="1"/>
    <key row="160" value="1.0" interpolation="0"/>
  </track>
  <track name="bloom:tint.x"><key row="32" value="1.0" interpolation="1"/></track>
  <track name="bloom:tint.y"><key row="32" value="0.5" interpolation="1"/></track>
  <track name="bloom:tint.z"><key row="32" value="0.25" interpolation="1"/></track>
  <track name="camera:shake"><key row="4" value="1.0" interpolation="0"/></track>
</tracks></sync>
"""


def test_rocket_import_export_import_leaves_the_scene_files_unchanged(project, capsys, tmp_path):
    root = str(project.root)
    rocket = tmp_path / "sync.rocket"
    rocket.write_text(ROCKET)
    status, out, err = keys(capsys, "import", root, str(rocket))
    assert status == 0, err
    assert "camera:shake: no parameter of this project; left out" in err
    assert "imported 2 parameter(s): bloom.tint, grade.exposure" in out
    listed = json.loads(keys(capsys, "list", root, "--json")[1])
    tempo_rows = sorted(k["time"] for k in listed if k["param"] == "grade.exposure")
    assert len(tempo_rows) == 3 and tempo_rows[0] == 0.0
    assert len({k["scene"] for k in listed}) >= 2  # the keys went to the scenes playing then
    imported = {p: p.read_bytes() for p in project.scenes.glob("*.toml")}
    exported = tmp_path / "out.rocket"
    assert keys(capsys, "export", root, str(exported))[0] == 0
    status, _, err = keys(capsys, "import", root, str(exported))
    assert status == 0 and err == "", err
    assert {p: p.read_bytes() for p in project.scenes.glob("*.toml")} == imported
