"""The event calendar: progress, easing, seeking, fleet matrices, evaluation cost."""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import numpy as np
import pytest

from sandbox.audio.midi import load_midi
from sandbox.files.scenes import load_scenes
from sandbox.timeline import events as events_module
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.easing import EASINGS, ease
from sandbox.timeline.formations import (
    euler_matrix,
    fleet_instance_matrices,
    formation_slots,
    heading_to_euler,
)
from sandbox.timeline.model import TYPE_CHANNELS, Event, ObjectDecl, Scene
from sandbox.timeline.state import FleetState, FormationState, LiftState, PlanetState

SCENES = Path(__file__).resolve().parents[2] / "scenes"

# The bundled scenes time events in bar:beat: they load with the bundled music's tempo map.
BAR_BEAT = load_midi(SCENES.parent / "music" / "theme.mid").tempo_map.bar_beat_to_seconds


@pytest.fixture(scope="module")
def default_timeline() -> Timeline:
    return load_scenes(SCENES, BAR_BEAT)


def planet(**initial) -> ObjectDecl:
    return ObjectDecl("mars", "planet", initial, {"texture": "mars", "radius": 2.0})


def one_scene(*events: Event, objects=None, end: float = 100.0) -> Timeline:
    return Timeline([Scene("s", 0.0, end, tuple(objects or [planet()]), tuple(events))])


def move(start, end, to, target="mars", easing="linear") -> Event:
    return Event(start, end, target, "move_to", tuple(to), easing)


@pytest.mark.parametrize("name", sorted(EASINGS))
def test_easing_ends_and_monotone(name):
    curve = EASINGS[name]
    assert ease(curve, 0.0) == 0.0 and ease(curve, 1.0) == 1.0
    assert ease(curve, -3.0) == 0.0 and ease(curve, 7.0) == 1.0
    values = [ease(curve, i / 200) for i in range(201)]
    assert all(b >= a for a, b in itertools.pairwise(values))
    assert curve(0.0) == pytest.approx(0.0, abs=1e-12)
    assert curve(1.0) == pytest.approx(1.0, abs=1e-12)


def test_progress_at_start_middle_end():
    tl = one_scene(move(1.0, 3.0, (10.0, 0.0, -4.0)))
    pos = lambda t: tl.evaluate(t).objects["mars"].position  # noqa: E731
    assert pos(0.5) == (0.0, 0.0, 0.0)
    assert pos(1.0) == (0.0, 0.0, 0.0)
    assert pos(2.0) == pytest.approx((5.0, 0.0, -2.0))
    assert pos(3.0) == (10.0, 0.0, -4.0)
    assert pos(50.0) == (10.0, 0.0, -4.0)


def test_easing_shapes_progress():
    tl = one_scene(move(0.0, 2.0, (8.0, 0.0, 0.0), easing="in_quad"))
    assert tl.evaluate(1.0).objects["mars"].position[0] == pytest.approx(2.0)


def test_to_style_starts_from_current_value():
    tl = one_scene(
        move(0.0, 2.0, (10.0, 0.0, 0.0)),
        move(1.0, 3.0, (10.0, 10.0, 0.0)),  # interrupts the first half-way
    )
    assert tl.evaluate(1.0).objects["mars"].position == pytest.approx((5.0, 0.0, 0.0))
    assert tl.evaluate(2.0).objects["mars"].position == pytest.approx((7.5, 5.0, 0.0))
    assert tl.evaluate(3.0).objects["mars"].position == (10.0, 10.0, 0.0)


def test_instant_event_and_music_start():
    tl = one_scene(Event(8.0, 8.0, "music", "start_music"))
    assert tl.evaluate(7.99).music_start is None
    assert tl.evaluate(8.0).music_start == 8.0
    assert tl.evaluate(60.0).music_start == 8.0


def test_orbit_keeps_height_and_reaches_radius():
    decl = planet(position=(4.0, 1.5, 0.0))
    tl = one_scene(Event(0.0, 4.0, "mars", "orbit", (0.0, 0.0, 0.0, 6.0, 90.0)), objects=[decl])
    x, y, z = tl.evaluate(4.0).objects["mars"].position
    assert y == 1.5
    assert (x, z) == pytest.approx((0.0, 6.0))
    x, _, z = tl.evaluate(2.0).objects["mars"].position
    assert np.hypot(x, z) == pytest.approx(5.0)


@pytest.mark.parametrize("curve", ["catmull_rom", "bezier"])
def test_follow_path_ends_on_last_point(curve):
    points = (3.0, 0.0, 0.0, 3.0, 3.0, 0.0, 0.0, 3.0, 3.0)
    event = Event(0.0, 3.0, "mars", "follow_path", points, options={"curve": curve})
    tl = one_scene(event)
    assert tl.evaluate(3.0).objects["mars"].position == (0.0, 3.0, 3.0)
    if curve == "catmull_rom":  # passes through every point, one span per second
        assert tl.evaluate(1.0).objects["mars"].position == pytest.approx((3.0, 0.0, 0.0))
        assert tl.evaluate(2.0).objects["mars"].position == pytest.approx((3.0, 3.0, 0.0))


def test_camera_carries_across_scenes_and_scene_fields_reset_it():
    cam1 = ObjectDecl("camera", "camera", {"position": (0.0, 0.0, 5.0), "fov": 40.0})
    cam2 = ObjectDecl("camera", "camera", {"fov": 70.0})
    tl = Timeline(
        [
            Scene("a", 0.0, 10.0, (cam1,), (move(0.0, 5.0, (1.0, 2.0, 3.0), "camera"),)),
            Scene("b", 10.0, 20.0, (cam2,)),
        ]
    )
    second = tl.evaluate(15.0)
    assert second.scene.name == "b" and second.scene.index == 1
    assert second.camera.position == (1.0, 2.0, 3.0)
    assert second.camera.fov == 70.0
    assert tl.evaluate(9.0).camera.fov == 40.0


def test_objects_belong_to_their_scene(default_timeline):
    assert "mars" in default_timeline.evaluate(10.0).objects
    assert "mars" not in default_timeline.evaluate(70.0).objects
    assert "earth" in default_timeline.evaluate(70.0).objects


def _same_state(a, b):
    assert a == b
    for key, obj in a.objects.items():
        if isinstance(obj, FleetState):
            np.testing.assert_array_equal(
                fleet_instance_matrices(obj, a.objects),
                fleet_instance_matrices(b.objects[key], b.objects),
            )


def test_random_seeks_equal_linear_play(default_timeline):
    tl = default_timeline
    times = [i / 30 for i in range(int(tl.end * 30) + 1)]
    linear = {t: tl.evaluate(t) for t in times}
    rng = random.Random(4)
    sample = rng.sample(times, 120)  # random order, backwards and forwards
    for t in sample:
        _same_state(tl.evaluate(t), linear[t])
    # A freshly loaded timeline (as after a hot reload) gives the same states too.
    again = load_scenes(SCENES, BAR_BEAT)
    for t in sample[:30]:
        _same_state(again.evaluate(t), linear[t])


def test_cost_does_not_grow_with_time_or_past_events(monkeypatch):
    chain = [move(i, i + 1.0, (float(i + 1), 0.0, 0.0)) for i in range(500)]
    tl = one_scene(*chain, end=600.0)
    calls = []
    original = events_module.apply_segment

    def counted(segment, start_value, t):
        calls.append(t)
        return original(segment, start_value, t)

    monkeypatch.setattr(events_module, "apply_segment", counted)
    tl.evaluate(1.5)
    early = len(calls)
    calls.clear()
    assert tl.evaluate(499.5).objects["mars"].position == pytest.approx((499.5, 0.0, 0.0))
    assert len(calls) == early == 1


def test_default_scenes_apply_at_most_one_segment_per_channel(monkeypatch, default_timeline):
    calls = []
    original = events_module.apply_segment
    monkeypatch.setattr(
        events_module, "apply_segment", lambda s, v, t: calls.append(t) or original(s, v, t)
    )
    for t in (1.0, 70.0):
        calls.clear()
        state = default_timeline.evaluate(t)
        channels = 4 + 3 + 1 + sum(len(TYPE_CHANNELS[o.type]) for o in state.objects.values())
        assert 0 < len(calls) <= channels


def fleet(**changes) -> FleetState:
    base = dict(
        id="f",
        type="fleet",
        position=(0.0, 12.0, 0.0),
        rotation=(0.0, 30.0, 0.0),
        scale=0.5,
        opacity=1.0,
        visible=True,
        seeds=(1, 2, 3),
        count=10,
        formation=FormationState("grid", 2.0),
        lift=LiftState(None),
        seed=7,
        jitter=0.2,
        tilt_jitter=5.0,
        wobble=0.1,
        time=3.0,
    )
    base.update(changes)
    return FleetState(**base)


MARS = PlanetState(
    id="mars",
    type="planet",
    position=(0.0, 0.0, 0.0),
    rotation=(0.0, 0.0, 0.0),
    scale=1.0,
    opacity=1.0,
    visible=True,
    texture="mars",
    radius=10.0,
    clouds=False,
)


def test_fleet_matrices_shape_and_determinism():
    m = fleet_instance_matrices(fleet(), {})
    assert m.shape == (10, 4, 4) and m.dtype == np.float32
    np.testing.assert_array_equal(m, fleet_instance_matrices(fleet(), {}))
    np.testing.assert_array_equal(m[:, 3], np.tile([0, 0, 0, 1], (10, 1)))
    # Rotation blocks are the ship scale times an orthonormal matrix.
    rot = m[:, :3, :3] / 0.5
    np.testing.assert_allclose(
        rot @ np.swapaxes(rot, 1, 2), np.tile(np.eye(3), (10, 1, 1)), atol=1e-5
    )
    other = fleet_instance_matrices(fleet(seed=8), {})
    assert not np.allclose(m, other)
    assert fleet(count=5).ship_seeds() == (1, 2, 3, 1, 2)


def test_ship_noses_point_along_the_heading():
    heading = (1.0, 0.5, -2.0)
    still = fleet(rotation=heading_to_euler(heading), jitter=0.0, tilt_jitter=0.0, wobble=0.0)
    m = fleet_instance_matrices(still, {})
    nose = m[:, :3, :3] @ np.array([0.0, 1.0, 0.0])  # procgen ships have their nose on +y
    expected = np.array(heading) / np.linalg.norm(heading) * still.scale
    np.testing.assert_allclose(nose, np.tile(expected, (10, 1)), atol=1e-6)
    assert np.linalg.det(m[0, :3, :3]) > 0  # a rotation, not a mirror: faces keep their winding


def test_fleet_slots_follow_fleet_position_and_rotation():
    still = fleet(jitter=0.0, tilt_jitter=0.0, wobble=0.0)
    m = fleet_instance_matrices(still, {})
    offsets, _ = formation_slots("grid", 10, 2.0, 0.0, 7)
    expected = np.array(still.position) + offsets @ euler_matrix(np.array(still.rotation)).T
    np.testing.assert_allclose(m[:, :3, 3], expected, atol=1e-5)


def test_lift_off_starts_on_surface_and_staggers():
    def distances(progress):
        state = fleet(lift=LiftState("mars", progress, 0.6))
        return np.linalg.norm(fleet_instance_matrices(state, {"mars": MARS})[:, :3, 3], axis=1)

    np.testing.assert_allclose(distances(0.0), 10.0 + 0.25, atol=1e-4)  # radius + half a ship
    flying = np.linalg.norm(fleet_instance_matrices(fleet(), {})[:, :3, 3], axis=1)
    np.testing.assert_allclose(distances(1.0), flying, atol=1e-5)
    middle = distances(0.5)
    assert (middle < flying - 1e-3).any() and (middle > 10.25 + 1e-3).any()  # some up, some not


def test_formation_blend_ends_on_target_and_ring_radius():
    ring = FormationState("ring", 2.0, 8.0)
    offsets, facing = formation_slots("ring", 12, 2.0, 8.0, 1)
    np.testing.assert_allclose(np.linalg.norm(offsets, axis=1), 8.0)
    # Ring ships face the centre: their forward (+z) turned by the facing points inwards.
    forward = euler_matrix(
        np.stack([np.degrees(facing[:, 1]), np.degrees(facing[:, 0]), 0 * facing[:, 0]], 1)
    )[:, :, 2]
    np.testing.assert_allclose(forward, -offsets / 8.0, atol=1e-9)
    half = fleet(formation=FormationState("ring", 2.0, 8.0, 0.5, FormationState("grid", 2.0)))
    done = fleet(formation=ring)
    a, b = (fleet_instance_matrices(f, {}) for f in (half, done))
    assert not np.allclose(a, b)


def test_formation_event_blends_over_time():
    decl = ObjectDecl(
        "f",
        "fleet",
        {"formation": FormationState("grid", 2.0)},
        {"seeds": [1], "count": 6},
    )
    tl = one_scene(Event(0.0, 4.0, "f", "formation", (2.0,), options={"kind": "v"}), objects=[decl])
    assert tl.evaluate(2.0).objects["f"].formation.blend == 0.5
    assert tl.evaluate(4.0).objects["f"].formation == FormationState("v", 2.0, 0.0)


def test_euler_order_x_then_y_then_z():
    def axis(a, deg):
        c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        m = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]]}
        m["z"] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        return np.array(m[a])

    expected = axis("z", 30) @ axis("y", -50) @ axis("x", 70)
    np.testing.assert_allclose(euler_matrix(np.array([70.0, -50.0, 30.0])), expected, atol=1e-12)


def test_heading_turns_forward_towards_direction():
    direction = np.array([1.0, 2.0, -2.0]) / 3.0
    rotation = euler_matrix(np.array(heading_to_euler(tuple(direction))))
    np.testing.assert_allclose(rotation @ [0.0, 0.0, 1.0], direction, atol=1e-12)
