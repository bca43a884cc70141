"""The C player's event calendar equals Python's: `intro --state T` (checked build) against
`Timeline.evaluate(T)` and `fleet_instance_matrices`, on a scene set that uses every action,
option, easing and formation kind of the registries, and on the bundled intro.

Both sides are written as the same `key value...` lines; numbers must agree within 1e-4 and
names exactly. A registry entry the scene set does not use fails the test, so an action added
to Python alone cannot go untested in C.
"""

from __future__ import annotations

import functools
import random
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from sandbox.audio.midi import load_midi
from sandbox.audio.music_clock import MUSIC_PARAMS, MusicClock
from sandbox.core.errors import SandboxError
from sandbox.core.project import MUSIC_FILE, bundled_project_dir
from sandbox.files.scenes import load_scenes
from sandbox.release.compile import PLAYER_DIR
from sandbox.release.data_timeline import MAX_OBJECTS, OPTION_ENUMS, enum, timeline_part
from sandbox.release.devbuild import build_unpacked
from sandbox.render.shader_objects import mesh_vertex
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.easing import EASINGS
from sandbox.timeline.formations import FORMATION_KINDS, fleet_instance_matrices
from sandbox.timeline.kinds import KINDS, CField
from sandbox.timeline.kinds.shader import slot_name
from sandbox.timeline.state import FleetState, PlanetState, WorldState
from tests.player.conftest import run_player

TOLERANCE = 1e-4
RANDOM_TIMES = 200

SCENE_A = """
[scene]
name = "alpha"
start = 0.0
end = 20.0

[[objects]]
type = "skydome"
radius = 400.0
rotation = [0.0, 10.0, 0.0]

[[objects]]
type = "camera"
position = [0.0, 8.0, 30.0]
look_at = [0.0, 2.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 50.0

[[objects]]
type = "sun"
direction = [0.3, 0.4, -1.0]
distance = 300.0
size = 12.0
opacity = 0.9

[[objects]]
id = "rock"
type = "planet"
texture = "mars"
radius = 5.0
position = [1.0, -2.0, 0.5]
rotation = [10.0, 0.0, 20.0]
spin = 3.0
clouds = true
scale = 1.2

[[objects]]
id = "swarm"
type = "fleet"
seeds = [4, 13, 22]
count = 12
formation = "grid"
spacing = 1.3
position = [0.0, 7.5, 0.0]
heading = [0.2, 0.3, -1.0]
scale = 0.4
landed_on = "rock"
seed = 7
jitter = 0.2
tilt_jitter = 5.0
wobble = 0.05

[[events]]
start = 1.0
end = 6.0
target = "swarm"
action = "lift_off"
params = [0.6]
easing = "in_quad"

[[events]]
start = 5.0
end = 12.0
target = "swarm"
action = "move_to"
params = [4.0, 12.0, -6.0]
easing = "out_quad"

[[events]]
start = 6.0
end = 14.0
target = "swarm"
action = "rotate_to"
params = [10.0, -30.0, 5.0]
easing = "in_out_quad"

# Three formations overlapping: the blend chain grows three deep.
[[events]]
start = 7.0
end = 13.0
target = "swarm"
action = "formation"
kind = "v"
params = [1.5]
easing = "in_cubic"

[[events]]
start = 9.0
end = 15.0
target = "swarm"
action = "formation"
kind = "ring"
params = [1.2]
easing = "out_cubic"

[[events]]
start = 10.0
end = 16.0
target = "swarm"
action = "formation"
kind = "sphere"
params = [1.0, 4.0]
easing = "in_out_cubic"

[[events]]
start = 12.0
end = 18.0
target = "swarm"
action = "scale_to"
params = [0.25]
easing = "in_sine"

[[events]]
start = 16.0
end = 19.0
target = "swarm"
action = "fade"
params = [0.0]
easing = "out_sine"

[[events]]
start = 0.0
end = 20.0
target = "camera"
action = "orbit"
params = [0.0, 0.0, 0.0, 22.0, 70.0]
easing = "in_out_sine"

[[events]]
start = 2.0
end = 9.0
target = "camera"
action = "look_at"
params = [3.0, 9.0, -4.0]
easing = "smoothstep"

[[events]]
start = 4.0
end = 11.0
target = "camera"
action = "up_to"
params = [0.2, 1.0, 0.1]
easing = "smootherstep"

[[events]]
start = 3.0
end = 10.0
target = "camera"
action = "fov_to"
params = [35.0]

[[events]]
start = 0.0
end = 15.0
target = "sun"
action = "move_to"
params = [100.0, 60.0, -250.0]
easing = "in_quad"

[[events]]
start = 5.0
end = 8.0
target = "sun"
action = "scale_to"
params = [18.0]

[[events]]
start = 12.0
end = 17.0
target = "sun"
action = "fade"
params = [0.5]
easing = "out_cubic"

[[events]]
start = 4.5
target = "music"
action = "start_music"

[[events]]
start = 0.0
end = 20.0
target = "rock"
action = "rotate_to"
params = [10.0, 45.0, 20.0]
easing = "in_out_sine"

[[events]]
start = 14.0
end = 20.0
target = "rock"
action = "fade"
params = [0.3]

[[events]]
start = 0.0
end = 20.0
target = "skydome"
action = "rotate_to"
params = [0.0, 30.0, 0.0]

# The finale's actions: missiles (the arc left to its default), then the planet explodes.
[[events]]
start = 11.0
end = 15.0
target = "swarm"
action = "launch"
params = [1.0, -2.0, 0.5]
easing = "in_quad"

[[events]]
start = 15.0
end = 19.5
target = "rock"
action = "explode"
"""

SCENE_B = """
[scene]
name = "beta"
start = 20.0
end = 35.0

[[objects]]
type = "camera"
fov = 60.0

[[objects]]
id = "cloud"
type = "fleet"
seeds = [5, 9]
count = 25
formation = "scatter"
spacing = 1.5
radius = 0.0
position = [0.0, 0.0, -5.0]
rotation = [0.0, 20.0, 0.0]
scale = 0.3
seed = 21
tilt_jitter = 8.0
wobble = 0.3

[[objects]]
id = "arrow"
type = "fleet"
seeds = [31]
count = 7
formation = "v"
spacing = 0.8
position = [5.0, 1.0, 0.0]
heading = [-1.0, 0.0, 0.0]
scale = 0.5
seed = 2
jitter = 0.05

[[events]]
start = 0.0
end = 15.0
target = "cloud"
action = "follow_path"
params = [3.0, 2.0, -14.0, -3.0, -1.0, -34.0, 2.0, 1.0, -56.0]
curve = "catmull_rom"
easing = "in_out_quad"

[[events]]
start = 1.0
end = 12.0
target = "arrow"
action = "follow_path"
params = [0.0, 4.0, -10.0, -6.0, 0.0, -20.0, 0.0, -3.0, -30.0]
curve = "bezier"
easing = "smoothstep"

[[events]]
start = 2.0
end = 9.0
target = "cloud"
action = "formation"
kind = "grid"
params = [1.1]

[[events]]
start = 6.0
end = 14.0
target = "cloud"
action = "formation"
kind = "scatter"
params = [2.0, 6.0]
easing = "out_quad"

# An instant re-formation, then two events starting together: the last one wins.
[[events]]
start = 4.0
target = "arrow"
action = "formation"
kind = "ring"
params = [0.9]

[[events]]
start = 8.0
end = 10.0
target = "arrow"
action = "rotate_to"
params = [0.0, 90.0, 0.0]

[[events]]
start = 8.0
end = 11.0
target = "arrow"
action = "rotate_to"
params = [0.0, -90.0, 30.0]
easing = "in_sine"

[[events]]
start = 0.0
end = 15.0
target = "camera"
action = "follow_path"
params = [3.0, 3.0, -10.0, -2.0, 0.0, -28.0]
easing = "out_sine"

[[events]]
start = "11:1"
end = 12.0
target = "camera"
action = "look_at"
params = [0.0, 0.0, -40.0]
"""

SCENE_C = """
[scene]
name = "gamma"
start = 35.0
end = 50.0

[[objects]]
type = "skydome"
opacity = 0.8

[[objects]]
type = "sun"
position = [-200.0, 50.0, 100.0]

[[objects]]
id = "earth"
type = "planet"
texture = "earth"
radius = 6.0
rotation = [0.0, 0.0, 23.4]
spin = 4.0
clouds = true

[[objects]]
id = "ring"
type = "fleet"
seeds = [4, 13, 14, 22]
count = 40
formation = "ring"
spacing = 2.0
radius = 15.0
scale = 0.3
seed = 5
jitter = 0.6
tilt_jitter = 4.0
wobble = 0.1

# Starts with the scene: applies after the scene file's camera values.
[[events]]
start = 0.0
end = 6.0
target = "camera"
action = "move_to"
params = [0.0, 10.0, 40.0]
easing = "in_out_cubic"

[[events]]
start = 0.0
end = 14.0
target = "ring"
action = "formation"
kind = "sphere"
params = [2.0, 10.5]
easing = "in_out_cubic"

[[events]]
start = 6.0
end = 15.0
target = "ring"
action = "rotate_to"
params = [0.0, 45.0, 0.0]
easing = "in_out_sine"

[[events]]
start = 2.0
end = 2.0
target = "earth"
action = "move_to"
params = [1.0, 0.0, 0.0]

[[events]]
start = 3.0
end = 12.0
target = "earth"
action = "scale_to"
params = [1.5]
easing = "smootherstep"

[[events]]
start = 1.0
end = 9.0
target = "skydome"
action = "fade"
params = [1.0]

# A second launch after the first has arrived starts from nothing again.
[[events]]
start = 2.0
end = 5.0
target = "ring"
action = "launch"
params = [0.0, 1.0, 0.0, 0.8]

[[events]]
start = 7.0
end = 9.0
target = "ring"
action = "launch"
params = [2.0, 0.0, -1.0, 0.1]
easing = "out_cubic"

[[events]]
start = 5.0
end = 12.0
target = "earth"
action = "explode"
easing = "out_quad"
"""


def _numbers(values) -> list[str]:
    return [repr(float(v)) for v in values]


def expected_state(world: WorldState, project: Path | None = None) -> dict[str, list[str]]:
    """Python's world at one instant in the player's `--state` form, with the music uniforms
    (`project`: the folder of the project, whose shaders and music the player has)."""
    project = project or bundled_project_dir()
    shaders = project / "shaders"
    scene = world.scene
    camera, sun = world.camera, world.sun
    music = "none" if world.music_start is None else repr(float(world.music_start))
    state = {
        "time": _numbers([world.time]),
        "scene": [str(scene.index), scene.name, *_numbers([scene.start, scene.end])],
        "camera.position": _numbers(camera.position),
        "camera.target": _numbers(camera.target),
        "camera.up": _numbers(camera.up),
        "camera.fov": _numbers([camera.fov]),
        "sun.direction": _numbers(sun.direction),
        "sun.distance": _numbers([sun.distance]),
        "sun.size": _numbers([sun.size]),
        "sun.opacity": _numbers([sun.opacity]),
        "music.start": [music],
    }
    clock = music_clock(project)
    values = clock.at(world.time)
    state["music.beat"] = _numbers([values.beat])
    state["music.bar"] = _numbers([values.bar])
    state["music.channels"] = _numbers(values.channels)
    for obj in world.objects.values():
        key = obj.id
        state[f"object.{key}"] = [obj.type]
        state[f"{key}.position"] = _numbers(obj.position)
        state[f"{key}.rotation"] = _numbers(obj.rotation)
        state[f"{key}.scale"] = _numbers([obj.scale])
        state[f"{key}.opacity"] = _numbers([obj.opacity])
        state[f"{key}.visible"] = [str(int(obj.visible))]
        for field in KINDS[obj.type].c_row:  # the kind's static properties
            state[f"{key}.{field.name}"] = _prop(field, getattr(obj, field.key), obj, shaders)
        if isinstance(obj, PlanetState):
            state[f"{key}.explosion"] = _numbers([obj.explosion])
        elif isinstance(obj, FleetState):
            state.update(_fleet_state(obj, world))
    return state


@functools.cache
def music_clock(project: Path) -> MusicClock:
    """The music uniforms of a project's song, at the default envelope decay."""
    song = load_midi(project / "music" / MUSIC_FILE)
    return MusicClock(song, MUSIC_PARAMS[0].default)


def _prop(field: CField, value, obj, shaders: Path) -> list[str]:
    """A property as the player writes it: numbers, names, seed lists; absent is the default.
    A program is written as the slot that draws it (its own .vert, or the mesh's default)."""
    value = field.default if value is None else value
    if field.c_type == "program":
        own = (shaders / f"{value}.vert").is_file()
        return [slot_name(value, None if own else mesh_vertex(obj.mesh))]
    if field.c_type in ("seeds", "textures"):
        return [str(v) for v in value]
    if field.c_type in ("int", "bool"):
        return [str(int(value))]
    if field.c_type == "double":
        return _numbers([value])
    return [str(value)]


def _fleet_state(fleet: FleetState, world: WorldState) -> dict[str, list[str]]:
    key = fleet.id
    chain: list[str] = []
    formation = fleet.formation
    while formation is not None:
        chain += [formation.kind, *_numbers([formation.spacing, formation.radius, formation.blend])]
        formation = formation.previous
    lift = fleet.lift
    state = {
        f"{key}.formation": chain,
        f"{key}.lift": [lift.planet or "none", *_numbers([lift.progress, lift.stagger])],
        f"{key}.time": _numbers([fleet.time]),
        f"{key}.launch": _numbers([fleet.launch.progress, *fleet.launch.target, fleet.launch.arc]),
    }
    matrices = fleet_instance_matrices(fleet, world.objects)
    for i, m in enumerate(matrices):  # the player writes them column-major, as GL reads them
        state[f"{key}.ship.{i}"] = _numbers(m.T.reshape(16))
    return state


def parse_state(text: str) -> dict[str, list[str]]:
    state: dict[str, list[str]] = {}
    for line in text.splitlines():
        key, *values = line.split()
        assert key not in state, f"{key} written twice"
        state[key] = values
    return state


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def assert_same_state(player: dict[str, list[str]], python: dict[str, list[str]], t: float):
    assert sorted(player) == sorted(python), f"t={t!r}: different fields"
    for key, want in python.items():
        got = player[key]
        assert len(got) == len(want), f"t={t!r} {key}: {got} != {want}"
        for a, b in zip(got, want, strict=True):
            if _is_number(b) and _is_number(a):
                assert abs(float(a) - float(b)) <= TOLERANCE, f"t={t!r} {key}: {got} != {want}"
            else:
                assert a == b, f"t={t!r} {key}: {got} != {want}"


def player_state(player: Path, t: float) -> dict[str, list[str]]:
    return parse_state(run_player(player, "--state", repr(t)).stdout)


def project_timeline(project: Path) -> Timeline:
    song = load_midi(project / "music" / MUSIC_FILE)
    return load_scenes(project / "scenes", song.tempo_map.bar_beat_to_seconds)


def test_scene_set_uses_every_action_option_easing_and_formation(tmp_path):
    scenes = tmp_path / "scenes"
    _write_scene_set(scenes)
    timeline = project_timeline_with_bundled_music(scenes)
    events = timeline.events
    assert {e.action for e in events} == set(ACTIONS)
    assert {e.easing for e in events} == set(EASINGS)
    assert {e.options["kind"] for e in events if e.action == "formation"} == set(FORMATION_KINDS)
    for spec in ACTIONS.values():
        for name, option in spec.options.items():
            used = {e.options.get(name, option.default) for e in events if e.action == spec.name}
            assert used == set(option.choices), f"{spec.name} {name}: {used}"


def test_every_registry_name_has_its_c_enum_constant():
    """The data names actions, easings, formations and options by these constants: one that
    the player's headers lack would stop the build, so name it here first."""
    headers = " ".join(p.read_text() for p in (PLAYER_DIR / "timeline").glob("*.h"))
    declared = set(re.findall(r"\b[A-Z][A-Z0-9_]+\b", headers))
    names = [enum("ACTION", a) for a in ACTIONS] + [enum("EASING", e) for e in EASINGS]
    names += [enum("FORMATION", k) for k in FORMATION_KINDS]
    names += [enum("CHANNEL", spec.channel) for spec in ACTIONS.values()]
    for spec in ACTIONS.values():
        for option_name, option in spec.options.items():
            names += [enum(OPTION_ENUMS[option_name], choice) for choice in option.choices]
    assert [n for n in names if n not in declared] == []
    state_h = (PLAYER_DIR / "timeline/state.h").read_text()
    assert re.search(rf"#define MAX_OBJECTS {MAX_OBJECTS}\b", state_h)


def test_timeline_data_refuses_what_the_player_cannot_hold():
    from sandbox.core.params import Registry
    from sandbox.release.snapshot import ExportScene, build_export
    from sandbox.timeline.model import ObjectDecl

    with pytest.raises(SandboxError, match="no scenes"):
        timeline_part(build_export(Registry(), [], []))
    domes = tuple(ObjectDecl(f"d{i}", "skydome") for i in range(MAX_OBJECTS + 1))
    crowded = build_export(Registry(), [], [], [ExportScene("crowd", 0.0, 1.0, domes)])
    with pytest.raises(SandboxError, match="crowd has 65 objects"):
        timeline_part(crowded)


def project_timeline_with_bundled_music(scenes: Path) -> Timeline:
    song = load_midi(bundled_project_dir() / "music" / MUSIC_FILE)
    return load_scenes(scenes, song.tempo_map.bar_beat_to_seconds)


def _write_scene_set(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in (("01_alpha", SCENE_A), ("02_beta", SCENE_B), ("03_gamma", SCENE_C)):
        (folder / f"{name}.toml").write_text(text)


@pytest.fixture(scope="module")
def scene_set_project(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A copy of the bundled project whose scenes are the test's scene set, and its checked
    player."""
    root = tmp_path_factory.mktemp("state") / "project"
    source = bundled_project_dir()
    for folder in ("shaders", "presets", "music"):
        shutil.copytree(source / folder, root / folder)
    _write_scene_set(root / "scenes")
    player = build_unpacked(root.parent / "build" / "intro", project=str(root), checked=True)
    return root, player


def test_state_equals_python_at_random_times(scene_set_project):
    root, player = scene_set_project
    timeline = project_timeline(root)
    rng = random.Random(20261215)
    times = [rng.uniform(timeline.start - 1.0, timeline.end + 1.0) for _ in range(RANDOM_TIMES)]
    # Exact edges too: scene changes, every event's start and end.
    times += [s.start for s in timeline.scenes] + [e.start for e in timeline.events]
    times += [e.end for e in timeline.events]
    for t in times:
        world = timeline.evaluate(t)
        assert_same_state(player_state(player, t), expected_state(world, root), t)


def test_bundled_intro_state_equals_python(checked_player):
    timeline = project_timeline(bundled_project_dir())
    times = [s.start for s in timeline.scenes] + [s.end - 1e-3 for s in timeline.scenes]
    times += [-1.0, 8.0, 12.5, 13.37, 27.0, 47.25, 61.5, timeline.end + 2.0]
    for t in times:
        assert_same_state(player_state(checked_player, t), expected_state(timeline.evaluate(t)), t)


def test_ship_matrices_are_column_major_model_matrices(scene_set_project):
    """The renderer uploads the player's matrices as they are: translation in floats 12..14."""
    root, player = scene_set_project
    timeline = project_timeline(root)
    world = timeline.evaluate(25.0)
    fleet = world.objects["cloud"]
    state = player_state(player, 25.0)
    first = np.array([float(v) for v in state["cloud.ship.0"]], dtype=np.float32)
    python = fleet_instance_matrices(fleet, world.objects)[0]
    assert np.allclose(first[12:15], python[:3, 3], atol=TOLERANCE)
    assert np.allclose(first.reshape(4, 4).T, python, atol=TOLERANCE)
