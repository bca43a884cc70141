"""Scene files as a careless or hostile person leaves them (issue 29): a quoted table header
that would slip past a regex, Windows line ends on an added event, a byte order mark, an end
past the scene's end. Each is either edited as written or refused with `path:line`."""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.files.scene_edit import EditError, NewEvent, add_event, edit_event
from sandbox.files.scenes import parse_scene_text

PATH = Path("small.toml")
SMALL = """[scene]
name = "small"
start = 0.0
end = 20.0

[[objects]]
id = "sun"
type = "sun"

[[events]]
start = 1
end = 3.5
target = "sun"
action = "move_to"
params = [1.0, 2.0, 3.0]
"""
LATE = '\n# the late one\n{header}\nid = "late"\ntype = "skydome"\n'


@pytest.mark.parametrize(
    "header", ['[["objects"]]', "[['objects']]", "[[ objects ]]", '[[ "objects" ]]']
)
def test_a_table_header_in_any_spelling_is_found(header):
    text = SMALL + LATE.format(header=header)
    line = len(SMALL.splitlines()) + 3
    with pytest.raises(EditError) as caught:
        edit_event(text, PATH, 0, {"easing": "smoothstep"}, None)
    assert caught.value.line == line
    assert "[[objects]] tables come again" in caught.value.message


def test_an_added_event_keeps_windows_line_ends():
    text = SMALL.replace("\n", "\r\n")
    event = NewEvent("sun", "move_to", 5.0, 6.0, (1.0, 1.0, 1.0))
    new = add_event(text, PATH, event, None).text
    assert new.startswith(text)
    assert "\n" not in new.replace("\r\n", "")  # every line ends CRLF, the new ones too


def test_a_byte_order_mark_is_named_with_the_fix():
    text = "\ufeff" + SMALL
    _, problems = parse_scene_text(text, PATH)
    assert [(p.line, "remove the BOM" in p.message) for p in problems] == [(1, True)]
    with pytest.raises(EditError, match="remove the BOM"):
        edit_event(text, PATH, 0, {"start": 2}, None)


def test_an_end_past_the_scene_is_refused_like_a_start_past_it():
    text = SMALL.replace("end = 3.5", "end = 500")
    _, problems = parse_scene_text(text, PATH)
    assert len(problems) == 1
    assert problems[0].line == SMALL.splitlines().index("end = 3.5") + 1
    assert "ends at 500 s" in problems[0].message and "0..20 s" in problems[0].message
    with pytest.raises(EditError, match="outside the scene"):
        edit_event(SMALL, PATH, 0, {"end": 25}, None)
