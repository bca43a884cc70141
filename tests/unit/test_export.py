"""Export data: the snapshot `build_export` checks, the timeline adapters, the JSON document.

(`intro_data.c`, what `sandbox export` writes for the player, is compiled and run in
tests/player/test_export_data.py.)"""

import json
import math

import pytest

from sandbox.core.errors import SandboxError
from sandbox.core.params import ParamSpec, Registry
from sandbox.release.json_export import export_json
from sandbox.release.snapshot import ExportEvent, build_export, c_identifier


def registry() -> Registry:
    reg = Registry()
    reg.declare_all(
        [
            ParamSpec("earth.fraction", "float", 0.45, 0.0, 1.0, kind="bake", uniform="u_fraction"),
            ParamSpec("earth.octaves", "int", 5, 1, 10, kind="bake"),
            ParamSpec("earth.sea", "color", (0.05, 0.15, 0.4), kind="bake"),
            ParamSpec("earth.caps", "bool", True),
            ParamSpec("mars.offset", "vec2", (-1.5, 2.0)),
            ParamSpec("sun.tint", "vec4", (1.0, 0.9, 0.7, 0.5)),
            ParamSpec("sun.tiny", "float", 1.2345678e-7),
            ParamSpec("sun.huge", "float", -3.0e12),
            ParamSpec("ship.count", "int", -7),
            ParamSpec("camera.flag", "bool", False),
        ]
    )
    reg.set("earth.fraction", 0.3333333)
    return reg


EVENTS = [
    ExportEvent(8.0, 70.0, "music", "start"),
    ExportEvent(0.0, 8.5, "camera", "move", (1.0, -2.0, 3.25), "in_out_sine"),
    ExportEvent(2.0, 6.0, "fleet-1", "formation", (1.0, 2.0, 3.0, 4.0, 5.0), "linear"),
    ExportEvent(2.0, 9.0, "mars", "rotate", (0.0, 90.0), "smoothstep"),
    ExportEvent(3.0, 4.0, "camera", "fov", (7.0, 8.0, 9.0, 10.5)),
]
SEEDS = [1, 42, 2**31 - 1, -(2**31)]


def test_identifiers():
    assert c_identifier("earth.fraction") == "EARTH_FRACTION"
    assert c_identifier("fleet-1") == "FLEET_1"
    assert c_identifier("a..b__c") == "A_B_C"  # GLSL reserves names with "__"
    assert c_identifier("3d") == "N_3D"
    with pytest.raises(SandboxError):
        c_identifier("--")


def test_events_sorted_and_enumerated():
    data = build_export(registry(), EVENTS, SEEDS)
    assert [e.start for e in data.events] == sorted(e.start for e in EVENTS)
    # Equal starts keep calendar order.
    same = [e for e in data.events if e.start == 2.0]
    assert [e.target for e in same] == ["fleet-1", "mars"]
    assert data.targets == ("camera", "fleet-1", "mars", "music")


def test_bad_inputs_are_sandbox_errors():
    reg = registry()
    with pytest.raises(SandboxError, match="before it starts"):
        build_export(reg, [ExportEvent(5.0, 4.0, "camera", "move")], [])
    with pytest.raises(SandboxError, match="finite"):
        build_export(reg, [ExportEvent(0.0, 1.0, "camera", "move", (math.nan,))], [])
    with pytest.raises(SandboxError, match="32-bit"):
        build_export(reg, [], [2**31])
    with pytest.raises(SandboxError, match="both export as CAMERA_MOVE"):
        build_export(reg, [ExportEvent(0, 1, "camera-move", "a"),
                           ExportEvent(0, 1, "camera.move", "a")], [])  # fmt: skip
    clash = Registry()
    clash.declare_all([ParamSpec("a.b_c", "float", 0.0), ParamSpec("a_b.c", "float", 1.0)])
    with pytest.raises(SandboxError, match="A_B_C"):
        build_export(clash, [], [])


def test_json_holds_everything():
    reg = registry()
    data = build_export(reg, EVENTS, SEEDS)
    doc = json.loads(export_json(data, "x.toml"))
    assert doc["format"] == "intro-sandbox-export" and doc["source"] == "x.toml"
    for spec in reg:
        entry = doc["params"][spec.id]
        value = reg.values[spec.id]
        assert entry["value"] == (list(value) if isinstance(value, tuple) else value)
        assert entry["type"] == spec.type and entry["kind"] == spec.kind
    assert doc["ship_seeds"] == SEEDS
    assert [e["start"] for e in doc["events"]] == [e.start for e in data.events]
    assert doc["events"][-1]["params"] == list(data.events[-1].params)


def test_timeline_adapter():
    from sandbox.release.snapshot import events_from_timeline, seeds_from_timeline
    from sandbox.timeline.calendar import Timeline
    from sandbox.timeline.model import Event, ObjectDecl, Scene

    fleet = ObjectDecl("fleet1", "fleet", props={"seeds": [3, 7], "count": 4})
    scenes = [
        Scene("a", 0.0, 10.0, (fleet,), (Event(1.0, 2.0, "fleet1", "move_to", (1.0, 2.0, 3.0)),)),
        Scene("b", 10.0, 20.0, (), (Event(12.0, 15.0, "camera", "fov_to", (40.0,), "smoothstep"),)),
    ]
    timeline = Timeline(scenes)
    events = events_from_timeline(timeline)
    assert events == [
        ExportEvent(1.0, 2.0, "fleet1", "move_to", (1.0, 2.0, 3.0)),
        ExportEvent(12.0, 15.0, "camera", "fov_to", (40.0,), "smoothstep", scene=1),
    ]
    assert seeds_from_timeline(timeline) == [3, 7]


def test_scenes_and_options_travel_with_the_calendar():
    from sandbox.release.json_export import export_dict
    from sandbox.release.snapshot import (
        ExportScene,
        events_from_timeline,
        scenes_from_timeline,
    )
    from sandbox.timeline.calendar import Timeline
    from sandbox.timeline.model import Event, ObjectDecl, Scene
    from sandbox.timeline.state import FormationState

    fleet = ObjectDecl(
        "f", "fleet", {"formation": FormationState("ring", 2.0)}, {"seeds": [3], "count": 4}
    )
    camera = ObjectDecl("camera", "camera", {"fov": 40.0})
    shape = Event(1.0, 2.0, "f", "formation", (1.5,), options={"kind": "v"})
    timeline = Timeline([Scene("a", 0.0, 10.0, (camera, fleet), (shape,))])
    scenes = scenes_from_timeline(timeline)
    assert scenes == [
        ExportScene("a", 0.0, 10.0, (ObjectDecl("camera", "camera", {"fov": 40.0}),
                                     ObjectDecl("f", "fleet", fleet.initial, fleet.props)))
    ]  # fmt: skip
    data = build_export(Registry(), events_from_timeline(timeline), [3], scenes)
    assert data.events[0].options == (("kind", "v"),) and data.scenes == tuple(scenes)
    doc = export_dict(data)
    assert doc["events"][0]["options"] == {"kind": "v"}
    assert doc["scenes"][0]["objects"][1]["initial"]["formation"]["kind"] == "ring"
    with pytest.raises(SandboxError, match="has no object 'g'"):
        build_export(Registry(), [ExportEvent(1.0, 2.0, "g", "fade", (0.0,))], [], scenes)
    broken = ExportScene("a", 0.0, 10.0, (ObjectDecl("camera", "camera", {"fov": math.inf}),))
    with pytest.raises(SandboxError, match="object camera"):
        build_export(Registry(), [], [], [broken])
