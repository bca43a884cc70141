"""Key edits through the one edit layer: inserted in time order, a span replaced, the rest of
the file byte for byte; `TimelineEditor.replace_keys` as one undo step written at once."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from sandbox.files.key_edit import NewKey, remove_keys, replace_keys, set_key
from sandbox.files.scene_edit import EditError
from sandbox.live.workbench import Workbench

PARAM = "grade.contrast"


def departure(wb: Workbench) -> Path:
    return wb.engine.project.scenes / "02_departure.toml"


def keys_of(text: str, param_id: str = PARAM) -> list[tuple]:
    return [
        (e["start"], e["params"], e.get("easing"))
        for e in tomllib.loads(text).get("events", [])
        if e["target"] == f"param:{param_id}"
    ]


def test_keys_are_inserted_in_time_order_and_removed_back_to_the_same_bytes(intro):
    path = intro.scenes / "02_departure.toml"  # starts at 20 s
    original = path.read_text()
    text = set_key(original, path, PARAM, NewKey(25.0, (1.5,), "smooth"), None).text
    text = set_key(text, path, PARAM, NewKey(22.0, (0.5,)), None).text  # before: inserted above
    text = set_key(text, path, "bloom.tint", NewKey(21.0, (1.0, 0.5, 0.25)), None).text
    text = set_key(text, path, PARAM, NewKey(25.00004, (1.25,)), None).text  # the same key
    assert keys_of(text) == [(2.0, [0.5], None), (5.0, [1.25], "smooth")]
    assert keys_of(text, "bloom.tint") == [(1.0, [1.0, 0.5, 0.25], None)]
    assert text.startswith(original.rstrip("\n"))  # nothing above the new tables changed
    text = remove_keys(text, path, "bloom.tint", None, None).text
    assert remove_keys(text, path, PARAM, None, None).text == original


def test_a_key_inserted_among_others_keeps_their_comments(intro):
    path = intro.scenes / "02_departure.toml"
    text = set_key(path.read_text(), path, PARAM, NewKey(30.0, (2.0,)), None).text
    text = text.replace("[[events]]\nstart = 10.0\ntarget = \"param:", "# the peak\n[[events]]\n"
                        "start = 10.0\ntarget = \"param:")  # fmt: skip
    text = set_key(text, path, PARAM, NewKey(24.0, (1.0,)), None).text
    assert "# the peak\n[[events]]\nstart = 10.0" in text  # the comment stays with its key
    assert keys_of(text) == [(4.0, [1.0], None), (10.0, [2.0], None)]
    assert "\n\n\n" not in text


def test_replace_keys_changes_only_the_span(intro):
    path = intro.scenes / "02_departure.toml"
    text = path.read_text()
    for t, v in ((21.0, 0.4), (24.0, 0.8), (27.0, 1.2), (35.0, 2.0)):
        text = set_key(text, path, PARAM, NewKey(t, (v,)), None).text
    new = [NewKey(23.0, (3.0,), "step"), NewKey(25.0, (3.5,))]
    replaced = replace_keys(text, path, PARAM, new, (22.0, 30.0), None).text
    assert keys_of(replaced) == [(1.0, [0.4], None), (3.0, [3.0], "step"), (5.0, [3.5], None),
                                 (15.0, [2.0], None)]  # fmt: skip
    cleared = replace_keys(text, path, PARAM, [], (22.0, 30.0), None).text
    assert keys_of(cleared) == [(1.0, [0.4], None), (15.0, [2.0], None)]
    with pytest.raises(EditError, match="outside the span"):
        replace_keys(text, path, PARAM, [NewKey(31.0, (1.0,))], (22.0, 30.0), None)
    with pytest.raises(EditError, match="1 to 4 finite numbers"):
        replace_keys(text, path, PARAM, [NewKey(25.0, (float("nan"),))], (22.0, 30.0), None)


def test_editor_replace_keys_is_one_undo_step_across_scenes_written_at_once(scene_wb):
    wb = scene_wb
    first, second = wb.engine.project.scenes / "01_sunrise.toml", departure(wb)
    before = first.read_bytes(), second.read_bytes()
    keys = [NewKey(18.0, (0.5,)), NewKey(20.0, (1.0,)), NewKey(22.0, (2.0,), "smooth")]
    assert wb.events.replace_keys(PARAM, keys, (15.0, 25.0), "record exposure")
    assert keys_of(first.read_text()) == [(18.0, [0.5], None)]  # written at once
    assert keys_of(second.read_text()) == [(0.0, [1.0], None), (2.0, [2.0], "smooth")]
    assert wb.engine.timeline.param_values(21.0)[PARAM] == pytest.approx((1.5,))
    assert wb.undo()
    assert (first.read_bytes(), second.read_bytes()) == before  # both files, one step
    assert not wb.can_undo
    assert wb.redo()
    assert keys_of(second.read_text()) == [(0.0, [1.0], None), (2.0, [2.0], "smooth")]


def test_editor_replace_keys_refused_changes_nothing(scene_wb):
    wb = scene_wb
    paths = sorted(wb.engine.project.scenes.glob("*.toml"))
    before = [p.read_bytes() for p in paths]
    bad = [NewKey(18.0, (0.5,)), NewKey(22.0, (0.5, 1.0, 2.0, 3.0, 4.0))]
    assert not wb.events.replace_keys(PARAM, bad, (15.0, 25.0))
    assert "1 to 4 finite numbers" in wb.notice
    assert [p.read_bytes() for p in paths] == before and not wb.can_undo
    assert not wb.events.replace_keys(PARAM, [NewKey(500.0, (1.0,))], (400.0, 600.0))
