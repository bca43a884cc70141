"""The finale's actions: `launch` (a fleet's missiles) and `explode` (a planet), pure functions
of t through the calendar, checked by the scene loader like every action."""

from __future__ import annotations

import pytest

from sandbox.core.errors import SceneError
from sandbox.files.scenes import load_scene
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.state import LaunchState
from tests.unit.test_scenes import HEADER, MARS, line_of, write

FLEET = """
[[objects]]
id = "fleet"
type = "fleet"
seeds = [4]
count = 3
"""

EVENTS = """
[[events]]
start = 2.0
end = 6.0
target = "fleet"
action = "launch"
params = [1.0, 2.0, 3.0]

[[events]]
start = 6.0
end = 16.0
target = "mars"
action = "explode"
easing = "in_quad"
"""


def test_launch_and_explode_are_functions_of_time(tmp_path):
    scene = load_scene(write(tmp_path, "finale.toml", HEADER + MARS + FLEET + EVENTS))
    timeline = Timeline([scene])

    def at(t: float):
        world = timeline.evaluate(t)
        return world.objects["fleet"].launch, world.objects["mars"].explosion

    assert at(11.0) == (LaunchState(), 0.0)  # nothing before the events
    launch, explosion = at(14.0)
    assert launch == LaunchState(0.5, (1.0, 2.0, 3.0), 0.3)  # the arc's default
    assert explosion == 0.0
    assert at(17.0) == (LaunchState(1.0, (1.0, 2.0, 3.0), 0.3), pytest.approx(0.1**2))
    assert at(30.0)[1] == 1.0  # over, and stays over
    # Evaluating in any order gives the same values: nothing accumulates.
    assert [at(t) for t in (25.0, 12.5, 17.0)] == [at(t) for t in (17.0, 12.5, 25.0)][::-1]


@pytest.mark.parametrize(
    ("event", "message"),
    [
        ('target = "mars"\naction = "launch"\nparams = [0, 0, 0]', "launch cannot act on planet"),
        ('target = "fleet"\naction = "explode"', "explode cannot act on fleet"),
        ('target = "fleet"\naction = "launch"\nparams = [0, 0]', "launch"),
        ('target = "mars"\naction = "explode"\nparams = [1]', "explode"),
    ],
)
def test_misused_finale_actions_name_their_line(tmp_path, event, message):
    text = HEADER + MARS + FLEET + f"\n[[events]]\nstart = 1\n{event}\n"
    path = write(tmp_path, "bad.toml", text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    error = info.value
    assert error.path == str(path) and message in error.message, str(error)
    assert error.line >= line_of(text, "[[events]]")
