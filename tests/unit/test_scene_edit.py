"""The edit layer under the timeline editor and `sandbox events`: every field kind, the file
re-read equal to what was written and byte-identical outside the edited values, comments and
number style kept, bad edits refused with path:line."""

from __future__ import annotations

import difflib
import re
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sandbox.audio.midi import load_midi
from sandbox.core.project import bundled_project_dir
from sandbox.files.scene_edit import (
    At,
    EditError,
    NewEvent,
    add_event,
    edit_event,
    list_events,
    parse_params,
    parse_time,
    remove_event,
)
from sandbox.files.scenes import parse_scene_text

BUNDLED = bundled_project_dir()
TEMPO = load_midi(BUNDLED / "music" / "theme.mid").tempo_map
SCENES = sorted((BUNDLED / "scenes").glob("*.toml"))
SUNRISE = BUNDLED / "scenes" / "01_sunrise.toml"
EARTH = BUNDLED / "scenes" / "04_earth.toml"
DEEP = BUNDLED / "scenes" / "03_deep_space.toml"

SMALL = """\
# A scene for the tests.
[scene]
name = "small"
start = 10
end = 30

[[objects]]
id = "ship"
type = "fleet"
seeds = [1]
count = 2
formation = "grid"

# The camera swings in.
[[events]]
start = 1   # whole seconds
end = 3.50  # spelled with two decimals
target = "camera"
action = "move_to"
params = [
    1.0, 2.0,  # x and y
    3,         # z, a whole number
]
easing = "in_quad"

# The music starts.
[[events]]
start = 2
target = "music"
action = "start_music"

# The ships re-form.
[[events]]
start = 4.0
end = 8.0
target = "ship"
action = "formation"
kind = "ring"
params = [2.0]
# the last comment of the file
"""


def changed_lines(old: str, new: str) -> tuple[list[str], list[str]]:
    """The lines taken out of `old` and put into `new`."""
    removed, added = [], []
    for line in difflib.ndiff(old.splitlines(keepends=True), new.splitlines(keepends=True)):
        if line.startswith("- "):
            removed.append(line[2:])
        elif line.startswith("+ "):
            added.append(line[2:])
    return removed, added


def key_of_line(text: str) -> dict[str, str]:
    """Each line of a text -> the key whose value it belongs to (continuation lines of a
    multi-line array belong to the key above them)."""
    owner, key = {}, ""
    for line in text.splitlines(keepends=True):
        match = re.match(r"^\s*([A-Za-z_]+)\s*=", line)
        if match:
            key = match.group(1)
        elif not line.startswith(" "):
            key = ""  # a header, comment or blank line ends a value
        owner.setdefault(line, key)
    return owner


def only_keys_changed(old: str, new: str, keys: set[str]) -> None:
    removed, added = changed_lines(old, new)
    before, after = key_of_line(old), key_of_line(new)
    assert all(before[line] in keys for line in removed), removed
    assert all(after[line] in keys for line in added), added


def rows(text: str, path: Path = Path("small.toml")):
    found, problems = list_events(text, path, TEMPO)
    assert problems == []
    return found


def test_listing_names_every_event_with_both_times():
    found = rows(EARTH.read_text(), EARTH)
    launch = found[3]
    assert (launch.ref, launch.target, launch.action) == ("earth:4", "fleet", "launch")
    assert (launch.start_text, launch.end_text) == ("22:3", "24:1")
    assert launch.start == pytest.approx(TEMPO.bar_beat_to_seconds(22, 3))
    tables = [n for n, t in enumerate(EARTH.read_text().splitlines(), 1) if t == "[[events]]"]
    assert launch.line == tables[3]  # the file's 4th [[events]] table
    music = rows(SUNRISE.read_text(), SUNRISE)[2]
    assert music.action == "start_music" and music.end_text is None and music.end == music.start


@pytest.mark.parametrize(
    ("index", "changes", "expect"),
    [
        (0, {"start": 2}, {"start": 2}),  # a whole number stays whole
        (0, {"start": 2.25}, {"start": 2.25}),
        (0, {"start": At(12.5)}, {"start": 2.5}),  # absolute time, in the field's seconds
        (0, {"end": 5.0}, {"end": 5.0}),
        (0, {"end": None}, {}),  # an instant event now
        (0, {"start": "4:1"}, {"start": "4:1"}),  # seconds -> bar:beat when asked
        (0, {"target": "ship"}, {"target": "ship"}),
        (0, {"action": "look_at"}, {"action": "look_at"}),
        (0, {"params": (4.0, 5.0, 6.5)}, {"params": [4.0, 5.0, 6.5]}),
        (0, {"easing": "smoothstep"}, {"easing": "smoothstep"}),
        (0, {"easing": None}, {}),  # linear, the default
        (1, {"end": 3.0}, {"end": 3.0}),  # an instant event gets a length
        (2, {"kind": "sphere"}, {"kind": "sphere"}),  # an option of the action
        (2, {"params": (2.0, 6.0)}, {"params": [2.0, 6.0]}),  # numbers of another count
    ],
)
def test_each_field_kind_changes_only_its_own_line(index, changes, expect):
    path = Path("small.toml")
    new = edit_event(SMALL, path, index, changes, TEMPO).text
    data = tomllib.loads(new)
    event = data["events"][index]
    for key, value in expect.items():
        assert event[key] == value and type(event[key]) is type(value)
    for key, value in changes.items():
        if value is None:
            assert key not in event
    # Everything else of the file is what it was, value for value...
    old = tomllib.loads(SMALL)
    for i, table in enumerate(old["events"]):
        if i != index:
            assert data["events"][i] == table
    assert {k: v for k, v in data.items() if k != "events"} == {
        k: v for k, v in old.items() if k != "events"
    }
    # ...and byte for byte: only lines of the edited keys went out, only those came in.
    keys = set(changes)
    if "action" in changes:
        keys.add("kind")  # an option the new action does not take goes with the old one
    only_keys_changed(SMALL, new, keys)
    assert "# whole seconds" in new and "# the last comment of the file" in new
    # The re-read file is valid and lists the change.
    assert rows(new)[index].index == index


def test_an_edit_returns_the_scene_it_validated():
    edit = edit_event(SMALL, Path("small.toml"), 1, {"end": 3.0}, TEMPO)
    scene, problems = parse_scene_text(edit.text, Path("small.toml"), TEMPO.bar_beat_to_seconds)
    assert problems == [] and edit.scene == scene and edit.index == 1
    assert edit.parsed.data == tomllib.loads(edit.text)  # what the rows and the check read
    added = add_event(SMALL, Path("small.toml"), NewEvent("music", "start_music", 3.0), TEMPO)
    assert added.index == len(added.scene.events) - 1 == len(edit.scene.events)


def test_spelling_kept_where_a_value_did_not_change():
    new = edit_event(SMALL, Path("small.toml"), 0, {"start": 1, "end": 3.5}, TEMPO).text
    assert new == SMALL  # 1 stays "1   # whole seconds", 3.5 stays "3.50"
    new = edit_event(SMALL, Path("small.toml"), 0, {"params": (1.0, 2.0, 7.0)}, TEMPO).text
    removed, added = changed_lines(SMALL, new)
    assert removed == ["    3,         # z, a whole number\n"]
    assert added == ["    7,         # z, a whole number\n"]  # whole, as it was


def test_inline_comments_stay_on_edited_lines():
    new = edit_event(SMALL, Path("small.toml"), 0, {"start": 1.5, "end": 4}, TEMPO).text
    assert "start = 1.5   # whole seconds\n" in new
    assert "end = 4.0  # spelled with two decimals\n" in new  # it was a float: stays one


def test_bar_beat_stays_bar_beat():
    text = EARTH.read_text()
    moved = TEMPO.bar_beat_to_seconds(23, 1)
    new = edit_event(text, EARTH, 3, {"start": At(moved)}, TEMPO).text
    assert 'start = "23:1"\n' in new
    half = TEMPO.bar_beat_to_seconds(23, 2.5)
    new = edit_event(text, EARTH, 3, {"start": At(half)}, TEMPO).text
    assert 'start = "23:2.5"\n' in new
    new = edit_event(text, EARTH, 3, {"start": 1.5}, TEMPO).text  # asked for seconds
    assert "start = 1.5\n" in new and rows(new, EARTH)[3].start == pytest.approx(56.5)


def test_a_new_key_goes_after_the_last_key_not_under_the_next_comment():
    new = edit_event(SMALL, Path("small.toml"), 1, {"end": 3.0, "easing": "in_sine"}, TEMPO).text
    block = new.split("# The music starts.\n")[1].split("# The ships re-form.")[0]
    assert block == (
        '[[events]]\nstart = 2\ntarget = "music"\naction = "start_music"\nend = 3.0\n'
        'easing = "in_sine"\n\n'
    )


def test_removing_an_event_takes_its_own_comment_and_keeps_the_next_ones():
    new = remove_event(SMALL, Path("small.toml"), 1, TEMPO).text
    assert "# The music starts." not in new and "start_music" not in new
    assert "# The ships re-form.\n[[events]]" in new and "# The camera swings in." in new
    assert [r.action for r in rows(new)] == ["move_to", "formation"]
    new = remove_event(SMALL, Path("small.toml"), 2, TEMPO).text
    assert new.endswith(
        'easing = "in_quad"\n\n# The music starts.\n[[events]]\nstart = 2\ntarget = "music"\n'
        'action = "start_music"\n\n# the last comment of the file\n'
    )
    new = remove_event(SMALL, Path("small.toml"), 0, TEMPO).text
    assert "# The camera swings in." not in new and "# A scene for the tests." in new
    assert 'formation = "grid"\n\n# The music starts.\n[[events]]' in new


def test_removing_every_event_leaves_no_empty_array():
    text = SMALL
    for _ in range(3):
        text = remove_event(text, Path("small.toml"), 0, TEMPO).text
    assert "events" not in tomllib.loads(text) and "[[events]]" not in text
    assert "# the last comment of the file" in text
    added = add_event(text, Path("small.toml"), NewEvent("music", "start_music", 3.0), TEMPO)
    back, index = added.text, added.index
    assert index == 0 and rows(back)[0].action == "start_music"


def test_adding_an_event_appends_a_table_and_keeps_the_end_of_the_file():
    event = NewEvent("camera", "look_at", At(20.0), At(21.25), (1.0, 2, 3.5), "smoothstep")
    added = add_event(SMALL, Path("small.toml"), event, TEMPO)
    new, index = added.text, added.index
    assert index == 3
    assert new.startswith(SMALL.removesuffix("# the last comment of the file\n"))
    assert new.endswith(
        '\n[[events]]\nstart = 10.0\nend = 11.25\ntarget = "camera"\naction = "look_at"\n'
        'params = [1.0, 2.0, 3.5]\neasing = "smoothstep"\n# the last comment of the file\n'
    )
    row = rows(new)[3]
    assert (row.start, row.end, row.params) == (20.0, 21.25, (1.0, 2.0, 3.5))


def test_windows_line_ends_are_kept():
    text = SMALL.replace("\n", "\r\n")
    new = edit_event(text, Path("small.toml"), 0, {"start": 2}, TEMPO).text
    assert new == text.replace("start = 1   #", "start = 2   #")


def line_of(text: str, snippet: str, nth: int = 0) -> int:
    """1-based line of the nth line of `text` that starts with `snippet`."""
    found = [i for i, line in enumerate(text.splitlines(), 1) if line.startswith(snippet)]
    return found[nth]


@pytest.mark.parametrize(
    ("index", "changes", "message", "where"),
    [
        (0, {"start": 30.0}, "outside the scene", "start = 1 "),
        (0, {"end": 0.5}, "is before its start", "end = 3.50"),
        (0, {"action": "fov_to"}, "params: fov_to takes 1 numbers (degrees), got 3", "params"),
        (0, {"action": "spin"}, "unknown action 'spin'", 'action = "move_to"'),
        (0, {"target": "moon"}, "unknown target 'moon'", 'target = "camera"'),
        (0, {"target": "music"}, "move_to cannot act on music", 'action = "move_to"'),
        (0, {"easing": "bouncy"}, "unknown easing 'bouncy'", "easing"),
        (0, {"start": "bar 4"}, 'expected seconds or "bar:beat"', "start = 1 "),
        (0, {"params": (1.0,)}, "move_to takes 3 numbers", "params"),
        (2, {"kind": "blob"}, "kind: 'blob' is not one of", "kind"),
        (0, {"kind": "ring"}, "unknown field 'kind'", "[[events]]"),
    ],
)
def test_a_bad_edit_is_refused_with_path_and_line(index, changes, message, where):
    with pytest.raises(EditError) as caught:
        edit_event(SMALL, Path("scenes/small.toml"), index, changes, TEMPO)
    error = caught.value
    assert message in error.message
    # The line is the edited text's (unchanged here: no line was added above it).
    assert (error.path, error.line) == ("scenes/small.toml", line_of(SMALL, where)), str(error)


def test_an_event_that_is_not_there():
    with pytest.raises(EditError) as caught:
        edit_event(SMALL, Path("scenes/small.toml"), 5, {"start": 1.0}, TEMPO)
    assert "no event 6: this scene has 3 event(s) (1..3)" in caught.value.message
    assert caught.value.line == line_of(SMALL, "[[events]]", 2)


def test_the_same_validation_as_sandbox_check():
    """An edit's error is the one `sandbox check` would print for that file."""
    bad = SMALL.replace("start = 4.0", "start = 44.0")
    _, problems = parse_scene_text(bad, Path("scenes/small.toml"), TEMPO.bar_beat_to_seconds)
    with pytest.raises(EditError) as caught:
        edit_event(SMALL, Path("scenes/small.toml"), 2, {"start": 44.0}, TEMPO)
    assert caught.value.problems == problems


def test_a_file_that_is_not_toml_is_reported_not_edited():
    with pytest.raises(EditError) as caught:
        edit_event("[scene\nname = 1", Path("x.toml"), 0, {"start": 1.0}, TEMPO)
    assert "TOML syntax" in caught.value.message and caught.value.line == 1


def test_typed_values():
    assert parse_time(" 3.5 ") == 3.5 and parse_time("22:3") == "22:3" and parse_time("") is None
    assert parse_params("[1, 2 3]") == (1.0, 2.0, 3.0) and parse_params("") == ()
    with pytest.raises(Exception, match="expected numbers"):
        parse_params("1, two")


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_every_bundled_event_moves_and_comes_back_byte_for_byte(path: Path):
    text = path.read_text()
    for row in rows(text, path):
        moved = edit_event(text, path, row.index, {"start": At(row.start + 0.5)}, TEMPO).text
        assert rows(moved, path)[row.index].start == pytest.approx(row.start + 0.5, abs=1e-3)
        removed, added = changed_lines(text, moved)
        assert len(removed) == len(added) == 1 and removed[0].startswith("start = ")
        written = row.start_text if ":" in row.start_text else float(row.start_text)
        assert edit_event(moved, path, row.index, {"start": written}, TEMPO).text == text


# an event ends within the scene (issue 29): start <= 19 and length <= 1 in the 20 s sunrise
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    index=st.integers(0, 5),
    start=st.floats(0.0, 19.0, allow_nan=False),
    length=st.one_of(st.none(), st.floats(0.0, 1.0, allow_nan=False)),
    easing=st.sampled_from([None, "linear", "in_quad", "smootherstep"]),
)
def test_random_edits_of_the_sunrise_reread_as_written(index, start, length, easing):
    text = SUNRISE.read_text()
    changes = {"start": start, "easing": easing, "end": None if length is None else start + length}
    new = edit_event(text, SUNRISE, index, changes, TEMPO).text
    row = rows(new, SUNRISE)[index]
    assert row.start == pytest.approx(round(start, 4), abs=1e-9)
    if length is None:
        assert row.end_text is None and row.end == row.start
    else:
        assert row.end == pytest.approx(round(start + length, 4), abs=1e-9)
    assert row.easing == (easing or "linear")
    before, after = tomllib.loads(text), tomllib.loads(new)
    for i in range(len(before["events"])):
        if i != index:
            assert after["events"][i] == before["events"][i]
    only_keys_changed(text, new, set(changes))


def test_a_file_that_interleaves_arrays_of_tables_is_refused_not_reordered():
    """tomlkit writes an array's tables together: [[objects]] after [[events]] would move."""
    text = SUNRISE.read_text() + '\n[[objects]]\nid = "late"\ntype = "skydome"\n'
    line = len(SUNRISE.read_text().splitlines()) + 2
    with pytest.raises(EditError) as caught:
        edit_event(text, SUNRISE, 0, {"easing": "smoothstep"}, TEMPO)
    assert caught.value.line == line and "[[objects]] tables come again" in caught.value.message
