"""Scene files: the default drafts load; every kind of mistake is reported at its path:line."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.audio.midi import load_midi
from sandbox.core.errors import SceneError
from sandbox.files.scenes import load_scene, load_scenes, unknown_textures, validate_scenes

SCENES = Path(__file__).resolve().parents[2] / "scenes"

# The bundled scenes time events in bar:beat: they load with the bundled music's tempo map.
BAR_BEAT = load_midi(SCENES.parent / "music" / "theme.mid").tempo_map.bar_beat_to_seconds

HEADER = """\
[scene]
name = "test"
start = 10.0
end = 30.0
"""

MARS = """
[[objects]]
id = "mars"
type = "planet"
texture = "mars"
radius = 5.0
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def line_of(text: str, needle: str, occurrence: int = 1) -> int:
    """1-based line of the n-th line containing `needle`."""
    hits = [i for i, line in enumerate(text.splitlines(), 1) if needle in line]
    return hits[occurrence - 1]


def error_of(path: Path, bar_beat=None) -> SceneError:
    with pytest.raises(SceneError) as info:
        load_scene(path, bar_beat)
    return info.value


def test_default_scenes_load_and_cover_the_intro():
    assert validate_scenes(SCENES, BAR_BEAT) == []
    tl = load_scenes(SCENES, BAR_BEAT)
    assert [s.name for s in tl.scenes] == ["sunrise", "departure", "deep_space", "earth"]
    assert tl.start == 0.0 and tl.end == pytest.approx(75.0, abs=5.0)
    assert tl.evaluate(7.0).music_start is None
    assert tl.evaluate(9.0).music_start == pytest.approx(8.0, abs=1.0)
    for a, b in zip(tl.scenes, tl.scenes[1:], strict=False):
        assert a.end <= b.start


def test_a_valid_file_gives_absolute_event_times(tmp_path):
    text = (
        HEADER
        + MARS
        + """
[[events]]
start = 2.0
end = 4.0
target = "mars"
action = "move_to"
params = [1, 2, 3]
easing = "smoothstep"
"""
    )
    scene = load_scene(write(tmp_path, "a.toml", text))
    (event,) = scene.events
    assert (event.start, event.end, event.params) == (12.0, 14.0, (1.0, 2.0, 3.0))
    assert event.origin == f"{tmp_path / 'a.toml'}:{line_of(text, '[[events]]')}"


CASES = {
    "syntax": (HEADER + MARS + "\nradius = = 3\n", "radius = = 3", "TOML syntax"),
    "unknown action": (
        HEADER + MARS + '\n[[events]]\nstart = 1\ntarget = "mars"\naction = "teleport"\n',
        'action = "teleport"',
        "unknown action 'teleport'",
    ),
    "unknown target": (
        HEADER
        + MARS
        + '\n[[events]]\nstart = 1\ntarget = "venus"\naction = "fade"\nparams = [0]\n',
        'target = "venus"',
        "unknown target 'venus'",
    ),
    "unknown object type": (
        HEADER + '\n[[objects]]\nid = "x"\ntype = "asteroid"\n',
        'type = "asteroid"',
        "unknown object type 'asteroid'",
    ),
    "string where number": (
        HEADER + MARS.replace("radius = 5.0", 'radius = "big"'),
        'radius = "big"',
        "expected a number",
    ),
    "param count": (
        HEADER + MARS + '\n[[events]]\nstart = 1\ntarget = "mars"\naction = "move_to"\n'
        "params = [1, 2]\n",
        "params = [1, 2]",
        "move_to takes 3 numbers (x, y, z), got 2",
    ),
    "event end before start": (
        HEADER + MARS + '\n[[events]]\nstart = 5\nend = 2.5\ntarget = "mars"\naction = "fade"\n'
        "params = [0.5]\n",
        "end = 2.5",
        "is before its start",
    ),
    "scene end before start": (
        HEADER.replace("end = 30.0", "end = 5.0"),
        "end = 5.0",
        "is not after its start",
    ),
    "missing field": (
        HEADER + MARS + '\n[[events]]\ntarget = "mars"\naction = "fade"\nparams = [0.5]\n',
        "[[events]]",
        "missing field 'start'",
    ),
    "duplicate id": (
        HEADER + MARS + MARS,
        'id = "mars"',
        "duplicate object id 'mars'",
    ),
    "wrong target type": (
        HEADER + MARS + '\n[[events]]\nstart = 1\ntarget = "mars"\naction = "lift_off"\n',
        'action = "lift_off"',
        "lift_off cannot act on planet 'mars'",
    ),
    "option missing": (
        HEADER
        + '\n[[objects]]\nid = "f"\ntype = "fleet"\nseeds = [1]\ncount = 3\n'
        + '\n[[events]]\nstart = 1\ntarget = "f"\naction = "formation"\nparams = [2]\n',
        "[[events]]",
        "formation: missing field 'kind'",
    ),
    "event outside scene": (
        HEADER
        + MARS
        + '\n[[events]]\nstart = 25\ntarget = "mars"\naction = "fade"\nparams = [0]\n',
        "start = 25",
        "outside the scene",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_errors_point_at_the_right_line(tmp_path, case):
    text, needle, message = CASES[case]
    path = write(tmp_path, "bad.toml", text)
    occurrence = 2 if case == "duplicate id" else 1
    expected_line = line_of(text, needle, occurrence)
    error = error_of(path)
    assert (error.path, error.line) == (str(path), expected_line), str(error)
    assert message in error.message
    assert str(error).startswith(f"{path}:{expected_line}: ")


def test_all_problems_of_a_folder_are_collected(tmp_path):
    text = (
        HEADER
        + MARS.replace("radius = 5.0", 'radius = "big"')
        + """
[[events]]
start = 1
target = "venus"
action = "fade"
params = [0]

[[events]]
start = 2
target = "camera"
action = "fov_to"
params = [1, 2]
"""
    )
    path = write(tmp_path, "a.toml", text)
    write(tmp_path, "b.toml", HEADER.replace("start = 10.0", "start = 40.0").replace("30.0", "50"))
    problems = validate_scenes(tmp_path)
    assert [(p.path, p.line) for p in problems] == [
        (str(path), line_of(text, "radius")),
        (str(path), line_of(text, 'target = "venus"')),
        (str(path), line_of(text, "params = [1, 2]")),
    ]
    with pytest.raises(SceneError, match=r"and 2 more problems") as info:
        load_scenes(tmp_path)
    assert info.value.problems == problems


def test_overlapping_scene_spans_name_both_files(tmp_path):
    first = write(tmp_path, "01_a.toml", HEADER)
    text = HEADER.replace("start = 10.0", "start = 25.0").replace("end = 30.0", "end = 40.0")
    second = write(tmp_path, "02_b.toml", text)
    (problem,) = validate_scenes(tmp_path)
    assert (problem.path, problem.line) == (str(second), line_of(text, "start = 25.0"))
    assert str(first) in problem.message and "overlaps" in problem.message
    # Filename order is play order: an earlier span in a later file is an overlap too.
    write(tmp_path, "02_b.toml", HEADER.replace("start = 10.0", "start = 0.0").replace("30.0", "5"))
    assert len(validate_scenes(tmp_path)) == 1


EVENT_AT_BAR = (
    HEADER + MARS + '\n[[events]]\nstart = "5:1"\nend = "5:2.5"\ntarget = "mars"\n'
    'action = "fade"\nparams = [0]\n'
)


def test_bar_beat_resolves_through_the_callable(tmp_path):
    path = write(tmp_path, "a.toml", EVENT_AT_BAR)
    calls = []

    def bar_beat(bar: int, beat: float) -> float:
        calls.append((bar, beat))
        return 8.0 + (bar - 1) * 2.0 + (beat - 1) * 0.5  # 120 bpm in 4/4, music from 8 s

    (event,) = load_scene(path, bar_beat).events
    assert calls == [(5, 1.0), (5, 2.5)]
    assert (event.start, event.end) == (16.0, 16.75)


def test_bar_beat_without_a_tempo_map_is_an_error(tmp_path):
    path = write(tmp_path, "a.toml", EVENT_AT_BAR)
    error = error_of(path)
    assert error.line == line_of(EVENT_AT_BAR, 'start = "5:1"')
    assert "bar:beat" in error.message


def test_bad_time_string_is_an_error(tmp_path):
    text = EVENT_AT_BAR.replace('"5:1"', '"soon"')
    error = error_of(write(tmp_path, "a.toml", text), lambda bar, beat: 0.0)
    assert error.line == line_of(text, 'start = "soon"')


def test_loading_is_repeatable_and_side_effect_free(tmp_path):
    before = sorted(p.name for p in SCENES.iterdir())
    a, b = load_scenes(SCENES, BAR_BEAT), load_scenes(SCENES, BAR_BEAT)
    assert a.scenes == b.scenes
    assert a.evaluate(33.3) == b.evaluate(33.3)
    assert sorted(p.name for p in SCENES.iterdir()) == before


def test_empty_or_missing_folder(tmp_path):
    assert "no scene files" in validate_scenes(tmp_path)[0].message
    assert "not found" in validate_scenes(tmp_path / "nope")[0].message


@pytest.mark.parametrize(
    ("toml_name", "message"),
    [
        (r'"a\rb"', "U+000D"),
        (r'"a\u0000b"', "U+0000"),
        (r'"tab\there"', "U+0009"),
        (r'"esc\u001b[31m"', "U+001B"),
        (r'"del\u007f"', "U+007F"),
        (r'"c1\u0085"', "U+0085"),
        ('"' + "x" * 201 + '"', "201 characters"),
    ],
)
def test_a_scene_name_is_one_line_of_text(tmp_path, toml_name, message):
    text = HEADER.replace('name = "test"', f"name = {toml_name}")
    error = error_of(write(tmp_path, "a.toml", text))
    assert error.line == line_of(text, "name =") and message in error.message, error


@pytest.mark.parametrize("name", ["Really??!", 'say "hi" \\ ok', "Ünïcödé ☄ 🚀", "a" * 200])
def test_scene_names_with_any_printable_text_load(tmp_path, name):
    quoted = name.replace("\\", "\\\\").replace('"', '\\"')
    scene = load_scene(write(tmp_path, "a.toml", HEADER.replace('"test"', f'"{quoted}"')))
    assert scene.name == name


def test_planet_textures_are_checked_against_the_baked_ones(tmp_path):
    other = MARS.replace('id = "mars"', 'id = "phobos"').replace('texture = "mars"\n', "")
    text = HEADER + MARS.replace('texture = "mars"', 'texture = "mars??!"') + other
    write(tmp_path, "a.toml", text)
    timeline = load_scenes(tmp_path)
    problems = unknown_textures(timeline, {"mars", "earth"})
    assert [(p.line, p.path) for p in problems] == [
        (line_of(text, 'texture = "mars??!"'), str(tmp_path / "a.toml")),
        (line_of(text, "[[objects]]", 2), str(tmp_path / "a.toml")),  # the id names its texture
    ]
    assert "'mars??!'" in problems[0].message and "earth, mars" in problems[0].message
    assert "'phobos'" in problems[1].message
    assert unknown_textures(timeline, {"mars", "phobos", "mars??!"}) == []
