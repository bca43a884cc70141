"""Keys: every interpolation against hand-worked values, the file rules at path:line, and what
the declarations refuse (bake parameters, wrong sizes, int/bool that do not step, NaN)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sandbox.core.params import ParamSpec
from sandbox.files.scenes import load_scenes, parse_scene_text
from sandbox.timeline.keys import Key, KeyTrack, key_problems, typed_value

VECTORS = json.loads((Path(__file__).parents[1] / "data" / "key_vectors.json").read_text())

HEADER = """\
[scene]
name = "test"
start = 10.0
end = 30.0
"""


def key(start: object, target: str = "param:grade.exposure", params: str = "[1.0]", **more) -> str:
    fields = "".join(f"{k} = {v}\n" for k, v in more.items())
    return (
        f'\n[[events]]\nstart = {start}\ntarget = "{target}"\naction = "key"\n'
        f"params = {params}\n{fields}"
    )


def problems_of(text: str) -> list[str]:
    scene, problems = parse_scene_text(text, "s.toml")
    assert (scene is None) == bool(problems)
    return [str(p) for p in problems]


@pytest.mark.parametrize("track", VECTORS["tracks"], ids=lambda t: t["name"])
def test_golden_vectors(track):
    keys = KeyTrack(Key(t, tuple(v), interpolation) for t, v, interpolation in track["keys"])
    for t, expected in track["samples"]:
        assert keys.value(t) == pytest.approx(tuple(expected), abs=1e-12), t


def test_keys_at_their_scene_times_make_one_track_across_scenes(tmp_path):
    folder = tmp_path / "scenes"
    folder.mkdir()
    (folder / "a.toml").write_text(HEADER + key(0, params="[1.0]") + key(10, params="[2.0]"))
    second = '[scene]\nname = "b"\nstart = 30.0\nend = 50.0\n'
    (folder / "b.toml").write_text(second + key(10, params="[4.0]", easing='"step"'))
    timeline = load_scenes(folder)
    track = timeline.keys["grade.exposure"]
    assert [k.time for k in track.keys] == [10.0, 20.0, 40.0]
    assert timeline.param_values(15.0) == {"grade.exposure": (1.5,)}
    assert timeline.param_values(30.0) == {"grade.exposure": (3.0,)}
    assert timeline.param_values(45.0) == {"grade.exposure": (4.0,)}
    assert not timeline.events[0].end > timeline.events[0].start  # an instant on the calendar


@pytest.mark.parametrize(
    ("entry", "line", "message"),
    [
        (key(1, params="[nan]"), 10, "a key's value is 1 to 4 finite numbers"),
        (key(1, params="[1, 2, 3, 4, 5]"), 10, "a key's value is 1 to 4 finite numbers"),
        (key(1, params="[]"), 10, "a key's value is 1 to 4 finite numbers"),
        (key(1, easing='"bounce"'), 11, "unknown interpolation 'bounce'"),
        (key(1, end=2), 11, "a key is an instant: no end"),
        (key(1, target="param:Bad"), 8, "names no parameter id"),
        (key(25), 7, "outside the scene (0..20 s)"),
        (key(1).replace('"key"', '"fade"'), 9, 'takes action = "key"'),
    ],
)
def test_hostile_keys_are_refused_at_their_line(entry, line, message):
    found = problems_of(HEADER + entry)
    assert len(found) == 1 and message in found[0], found
    assert found[0].startswith(f"s.toml:{line}:"), found


def test_keys_out_of_time_order_are_refused_at_the_later_table():
    text = HEADER + key(5) + key(2) + key(2, target="param:bloom.intensity") + key(5)
    found = problems_of(text)
    assert len(found) == 2
    assert found[0].startswith("s.toml:13:") and "not after the one before it (5 s)" in found[0]
    assert found[1].startswith("s.toml:25:") and "not after" in found[1]  # equal times too


SPECS = {
    s.id: s
    for s in (
        ParamSpec("grade.exposure", "float", 1.0, 0.25, 4.0, origin="g.frag:10"),
        ParamSpec("grade.tint", "color", (1.0, 1.0, 1.0), origin="g.frag:11"),
        ParamSpec("nebula.steps", "int", 24, 4, 96, origin="n.frag:3"),
        ParamSpec("post.on", "bool", True, origin="p.frag:1"),
        ParamSpec("earth.fraction", "float", 0.3, 0, 1, kind="bake", origin="e.frag:4"),
    )
}


@pytest.mark.parametrize(
    ("param_id", "k", "message"),
    [
        ("grade.nope", Key(1, (1.0,)), "no parameter grade.nope"),
        ("earth.fraction", Key(1, (0.5,)), "is a bake parameter"),
        ("grade.tint", Key(1, (1.0,)), "a color: a key takes 3 numbers, got 1"),
        ("grade.exposure", Key(1, (1.0, 2.0)), "a float: a key takes 1 numbers, got 2"),
        ("grade.exposure", Key(1, (9.0,)), "outside 0.25..4.0"),
        ("nebula.steps", Key(1, (8.0,), "linear"), 'its keys step (write easing = "step")'),
        ("nebula.steps", Key(1, (8.5,), "step"), "expected a whole number"),
        ("post.on", Key(1, (0.5,), "step"), "a key's value is 0 or 1"),
    ],
)
def test_declarations_refuse_keys_at_their_origin(param_id, k, message):
    k = Key(k.time, k.value, k.interpolation, "scenes/a.toml:42")
    found = key_problems({param_id: KeyTrack([k])}, SPECS)
    assert len(found) == 1 and message in found[0].message, found
    assert (found[0].path, found[0].line) == ("scenes/a.toml", 42)


def test_valid_keys_of_every_type_pass_and_convert():
    tracks = {
        "grade.exposure": KeyTrack([Key(0, (0.5,), "ramp"), Key(1, (2.0,))]),
        "grade.tint": KeyTrack([Key(0, (1.0, 0.5, 0.0), "smooth")]),
        "nebula.steps": KeyTrack([Key(0, (8.0,), "step"), Key(2, (16.0,), "step")]),
        "post.on": KeyTrack([Key(0, (0.0,), "step")]),
    }
    assert key_problems(tracks, SPECS) == []
    assert typed_value(SPECS["nebula.steps"], tracks["nebula.steps"].value(1.9)) == 8
    assert typed_value(SPECS["post.on"], (0.0,)) is False
    assert typed_value(SPECS["grade.tint"], (1.0, 0.5, 0.0)) == (1.0, 0.5, 0.0)
    assert typed_value(SPECS["grade.exposure"], tracks["grade.exposure"].value(0.5)) == 0.875
