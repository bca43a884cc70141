"""`sandbox keys` on a copy of the bundled intro: keys added, listed, changed and removed in
the scene files (the rest byte for byte), refused with `path:line` against the declarations."""

from __future__ import annotations

import json
import tomllib

import pytest

from sandbox.cli import main
from sandbox.project import new_project

pytestmark = pytest.mark.gl


@pytest.fixture
def project(tmp_path):
    return new_project(tmp_path / "intro")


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
