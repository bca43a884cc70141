"""`sandbox events`: the listing, each field kind set from the command line (the file re-read
equal to what was asked, unchanged outside the edited lines), add and remove, and bad edits
refused with `path:line` like `sandbox check`, the file untouched."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from sandbox import cli
from sandbox.core.project import Project


def run(capsys, *words: str) -> tuple[int, str, str]:
    status = cli.main(["events", *words])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def changed_keys(before: str, after: str) -> list[str]:
    """The keys of the lines that differ (files of equal line count)."""
    old, new = before.splitlines(), after.splitlines()
    assert len(old) == len(new)
    return [a.split(" =")[0] for a, b in zip(old, new, strict=True) if a != b]


def test_the_listing(intro: Project, capsys):
    status, out, err = run(capsys, str(intro.root))
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert lines[0].split() == ["event", "target", "action", "start", "end", "easing", "file"]
    assert len(lines) == 1 + 43  # 26 events and 17 keys
    launch = next(line for line in lines if line.startswith("earth:4 "))
    assert launch.split()[:7] == ["earth:4", "fleet", "launch", "22:3", "(56.75", "s)", "24:1"]
    lines_of_file = (intro.root / "scenes" / "04_earth.toml").read_text().splitlines()
    tables = [n for n, text in enumerate(lines_of_file, start=1) if text == "[[events]]"]
    assert launch.endswith(f"scenes/04_earth.toml:{tables[3]}")  # the 4th [[events]] table
    music = next(line for line in lines if line.startswith("sunrise:3 "))
    assert " start_music " in music and " - " in music  # no end: instant
    status, out, _ = run(capsys, "list", str(intro.root), "--json")
    rows = json.loads(out)
    assert status == 0 and rows[37]["event"] == "earth:4" and rows[37]["start_written"] == "22:3"


@pytest.mark.parametrize(
    ("ref", "fields", "expect", "keys"),
    [
        ("sunrise:4", ["start=11", "end=17.5"], {"start": 11.0, "end": 17.5}, ["start", "end"]),
        ("earth:4", ["start=22:4"], {"start": "22:4"}, ["start"]),
        ("sunrise:1", ["end="], {"end": None}, ["end"]),
        ("sunrise:1", ["easing=smoothstep"], {"easing": "smoothstep"}, ["easing"]),
        ("sunrise:1", ["params=1,2,3"], {"params": [1.0, 2.0, 3.0]}, ["params"]),
        ("sunrise:6", ["target=mars", "action=rotate_to", "params=[0 90 0]"],
         {"target": "mars", "action": "rotate_to", "params": [0.0, 90.0, 0.0]},
         ["target", "action", "params"]),
        ("earth:1", ["kind=ring"], {"kind": "ring"}, ["kind"]),
    ],
)  # fmt: skip
def test_set_each_field_kind(intro: Project, capsys, ref, fields, expect, keys):
    scene = {"sunrise": "01_sunrise", "earth": "04_earth"}[ref.split(":")[0]]
    path = intro.scenes / f"{scene}.toml"
    before = path.read_text()
    status, out, err = run(capsys, "set", str(intro.root), ref, *fields)
    assert (status, err) == (0, ""), err
    assert out.startswith(f"wrote scenes/{scene}.toml")
    after = path.read_text()
    table = tomllib.loads(after)["events"][int(ref.split(":")[1]) - 1]
    for key, value in expect.items():
        assert table.get(key) == value
    if "end" in expect and expect["end"] is None:  # a line went: compare the others
        assert before.replace("end = 11.0\n", "", 1) == after
    else:
        assert changed_keys(before, after) == keys


def test_add_and_remove(intro: Project, capsys):
    path = intro.scenes / "01_sunrise.toml"
    before = path.read_text()
    status, out, err = run(
        capsys, "add", str(intro.root), "sunrise", "start=2", "end=4", "target=camera",
        "action=fov_to", "params=40", "easing=in_sine",
    )  # fmt: skip
    assert (status, err) == (0, ""), err
    added = tomllib.loads(path.read_text())["events"][-1]
    assert added == {
        "start": 2.0, "end": 4.0, "target": "camera", "action": "fov_to", "params": [40.0],
        "easing": "in_sine",
    }  # fmt: skip
    status, out, _ = run(capsys, str(intro.root))
    assert "sunrise:9" in out and "fov_to" in out  # after its 6 events and 2 keys
    status, _, err = run(capsys, "remove", str(intro.root), "01_sunrise:9")  # by file name too
    assert status == 0 and path.read_text() == before


def events_table_line(path: Path, n: int) -> int:
    """The line of the n-th (1-based; -1: the last) [[events]] table of a scene file."""
    lines = path.read_text().splitlines()
    tables = [i for i, text in enumerate(lines, start=1) if text == "[[events]]"]
    return tables[n - 1] if n > 0 else tables[n]


# (words, file, where: an [[events]] table's number, or "new" for the table an add appends,
# lines after it, the message)
BAD_EDITS = [
    (["set", "sunrise:4", "start=40"], "01_sunrise.toml", 4, 1, "event starts at 40 s"),
    (["set", "sunrise:4", "easing=bouncy"], "01_sunrise.toml", 4, 6, "unknown easing 'bouncy'"),
    (["set", "sunrise:4", "params=1,2"], "01_sunrise.toml", 4, 5, "params: lift_off takes"),
    (["set", "sunrise:4", "colour=red"], "01_sunrise.toml", 4, 0, "event: unknown field 'colour'"),
    (["set", "sunrise:9", "start=1"], "01_sunrise.toml", -1, 0, "no event 9"),
    (["set", "earth:4", "start=99:1"], "04_earth.toml", 4, 1, "event starts at"),
    (["add", "sunrise", "start=1", "target=moon", "action=fade", "params=0"], "01_sunrise.toml",
     "new", 2, "unknown target 'moon'"),
]  # fmt: skip


@pytest.mark.parametrize(("words", "file", "table", "after", "message"), BAD_EDITS)
def test_a_bad_edit_says_path_and_line_and_writes_nothing(
    intro: Project, capsys, words, file, table, after, message
):
    path = intro.scenes / file
    if table == "new":  # appended after a blank line at the end of the file
        line = len(path.read_text().splitlines()) + 2 + after
    else:
        line = events_table_line(path, table) + after
    message = f"{file}:{line}: {message}"
    files = {p: p.read_bytes() for p in intro.scenes.glob("*.toml")}
    action, *rest = words
    status, out, err = run(capsys, action, str(intro.root), *rest)
    assert status == 2 and out == ""
    assert message in err and str(intro.scenes) in err and "Traceback" not in err
    assert err.rstrip().endswith("nothing written")
    assert {p: p.read_bytes() for p in intro.scenes.glob("*.toml")} == files


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (["set", "nowhere:1", "start=1"], "no scene 'nowhere' (scenes: sunrise, departure"),
        (["set", "sunrise", "start=1"], "expected SCENE:N like sunrise:2"),
        (["set", "sunrise:1"], "give FIELD=VALUE"),
        (["set", "sunrise:1", "start"], "expected FIELD=VALUE"),
        (["set", "sunrise:1", "params=1,x"], "params: expected numbers"),
        (["add", "sunrise", "start=1"], "events add: give target=, action="),
        (["remove"], "name the event"),
    ],
)
def test_usage_mistakes_are_clean_errors(intro: Project, capsys, words, message):
    action, *rest = words
    status, _, err = run(capsys, action, str(intro.root), *rest)
    assert status == 2 and message in err and "Traceback" not in err
