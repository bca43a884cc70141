"""The timeline part of the release's C data (declared in the player's data_timeline.h).

Written from `inputs.export` (ExportData), the same snapshot `sandbox export` writes: the
scenes, their objects with every channel's starting value (defaults filled in here, from the
timeline's own `channel_default`), the camera/sun values each scene file sets, and the events
with their schema defaults filled in. Names become the C enum constants of the player's
timeline headers (`ACTION_` + the action's name upper-cased, ...), so an action, easing,
formation or option value that C does not implement fails to compile, naming it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from sandbox.errors import SandboxError
from sandbox.export import ExportData, ExportEvent, ExportObject, c_identifier
from sandbox.release.c_literal import c_double, c_string
from sandbox.release.part import DataPart
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.model import GLOBAL_TARGETS, TYPE_CHANNELS, channel_default
from sandbox.timeline.state import FormationState, LiftState

# The C enum each option of an action is written as (e.g. kind = "v" → FORMATION_V).
OPTION_ENUMS = {"kind": "FORMATION", "curve": "CURVE"}
TARGETS = {"camera": "TARGET_CAMERA", "sun": "TARGET_SUN", "music": "TARGET_MUSIC"}
# Properties the calendar reads with a default (sandbox.timeline.calendar._object_state).
PROP_DEFAULTS: dict[str, Any] = {
    "spin": 0.0,
    "clouds": False,
    "seed": 1,
    "jitter": 0.0,
    "tilt_jitter": 0.0,
    "wobble": 0.0,
}
RADIUS_DEFAULTS = {"planet": 1.0, "skydome": 500.0, "fleet": 0.0}
DOUBLE_BYTES, INT_BYTES = 8, 4
MAX_OBJECTS = 64  # WorldState's capacity (MAX_OBJECTS in the player's timeline_state.h)


def enum(prefix: str, name: str) -> str:
    """The C constant for a Python name: enum("ACTION", "move_to") → ACTION_MOVE_TO."""
    return f"{prefix}_{c_identifier(name)}"


def d(value: float) -> str:
    """A double literal that round-trips exactly."""
    return c_double(value)


def vec(values: Iterable[float]) -> str:
    return "{" + ",".join(d(v) for v in values) + "}"


def array(c_type: str, name: str, rows: Sequence[str]) -> str:
    """`const c_type names[] = {rows}; const int name_count`: C has no empty arrays, so an
    empty one holds a single zero element and a count of 0."""
    body = ",\n".join(f"  {row}" for row in rows) if rows else "  {0}"
    count = f"{name.removesuffix('s')}_count"
    return f"const {c_type} {name}[] = {{\n{body}\n}};\nconst int {count} = {len(rows)};\n"


def part(inputs) -> DataPart:
    """Scenes, objects, camera/sun sets and defaults, events, params and seeds of the calendar."""
    return timeline_part(inputs.export)


def timeline_part(data: ExportData) -> DataPart:
    if not data.scenes:
        raise SandboxError("the export has no scenes: the release needs the whole calendar")
    scenes, objects, sets, seeds = [], [], [], []
    object_index: list[dict[str, int]] = []  # per scene: object id → index in timeline_objects
    for scene_index, scene in enumerate(data.scenes):
        local = [o for o in scene.objects if o.type not in GLOBAL_TARGETS]
        if len(local) > MAX_OBJECTS:
            raise SandboxError(
                f"scene {scene.name} has {len(local)} objects; the player holds {MAX_OBJECTS}"
            )
        ids = {o.id: i for i, o in enumerate(local)}
        object_index.append({o.id: len(objects) + i for i, o in enumerate(local)})
        row = f"{{{c_string(scene.name)}, {d(scene.start)}, {d(scene.end)}, {len(objects)}, "
        scenes.append(row + f"{len(local)}}}")
        for obj in local:
            objects.append(_object_row(obj, ids, seeds))
        for obj in scene.objects:
            if obj.type in GLOBAL_TARGETS:
                sets.extend(_set_row(scene_index, obj.type, k, v) for k, v in obj.initial.items())
    defaults = [
        _set_row(-1, target, channel, channel_default(target, channel))
        for target in GLOBAL_TARGETS
        for channel in TYPE_CHANNELS[target]
        if channel_default(target, channel) is not None
    ]
    params: list[float] = []
    events = [_event_row(e, object_index, params) for e in data.events]
    source = (
        array("TimelineScene", "timeline_scenes", scenes)
        + array("TimelineObject", "timeline_objects", objects)
        + array("TimelineSet", "timeline_sets", sets)
        + array("TimelineSet", "timeline_defaults", defaults)
        + array("TimelineEvent", "timeline_events", events)
        + f"const double timeline_params[] = {{{','.join(d(p) for p in params) or '0'}}};\n"
        + f"const int timeline_seeds[] = {{{','.join(str(s) for s in seeds) or '0'}}};\n"
    )
    size = (
        len(scenes) * (3 * DOUBLE_BYTES + 2 * INT_BYTES)
        + len(objects) * (19 * DOUBLE_BYTES + 9 * INT_BYTES)
        + (len(sets) + len(defaults)) * (3 * DOUBLE_BYTES + 3 * INT_BYTES)
        + len(events) * (2 * DOUBLE_BYTES + 9 * INT_BYTES)
        + len(params) * DOUBLE_BYTES
        + len(seeds) * INT_BYTES
    )
    return DataPart("timeline", source, size)


def _object_row(obj: ExportObject, ids: dict[str, int], seeds: list[int]) -> str:
    def initial(channel: str) -> Any:
        return obj.initial.get(channel, channel_default(obj.type, channel))

    formation: FormationState = initial("formation")
    lift: LiftState = initial("lift")
    if formation.previous is not None:
        raise SandboxError(f"object {obj.id}: a scene cannot start mid-way between formations")
    props = {**PROP_DEFAULTS, **obj.props}
    planet = ids[lift.planet] if lift.planet is not None else -1
    fleet_seeds = [int(s) for s in props.get("seeds", ())]
    first_seed = len(seeds)
    seeds.extend(fleet_seeds)
    fields = [
        c_string(obj.id),
        enum("OBJECT", obj.type),
        vec(initial("position")),
        vec(initial("rotation")),
        d(initial("scale")),
        d(initial("opacity")),
        enum("FORMATION", formation.kind),
        d(formation.spacing),
        d(formation.radius),
        str(planet),
        d(lift.progress),
        d(lift.stagger),
        c_string(props["texture"]) if "texture" in props else "0",
        d(props.get("radius", RADIUS_DEFAULTS[obj.type])),
        d(props["spin"]),
        str(int(props["clouds"])),
        str(first_seed),
        str(len(fleet_seeds)),
        str(int(props.get("count", 0))),
        str(int(props["seed"])),
        d(props["jitter"]),
        d(props["tilt_jitter"]),
        d(props["wobble"]),
    ]
    return "{" + ", ".join(fields) + "}"


def _set_row(scene: int, target: str, channel: str, value: Any) -> str:
    values = value if isinstance(value, tuple) else (value,)
    padded = (*values, 0.0, 0.0, 0.0)[:3]
    return f"{{{scene}, {TARGETS[target]}, {enum('CHANNEL', channel)}, {vec(padded)}}}"


def _event_row(event: ExportEvent, object_index: list[dict[str, int]], params: list[float]) -> str:
    spec = ACTIONS.get(event.action)
    if spec is None:
        raise SandboxError(f"event at {event.start:g} s: unknown action {event.action!r}")
    target = TARGETS.get(event.target) or str(object_index[event.scene][event.target])
    options = dict(event.options)
    option = "0"
    for name, choice in spec.options.items():
        if name not in OPTION_ENUMS:
            raise SandboxError(f"action {spec.name}: option {name!r} has no C enum")
        option = enum(OPTION_ENUMS[name], options.get(name, choice.default or ""))
    values = spec.params.complete(tuple(event.params))
    fields = [
        d(event.start),
        d(event.end),
        str(event.scene),
        target,
        enum("CHANNEL", spec.channel),
        enum("ACTION", event.action),
        enum("EASING", event.easing),
        option,
        str(len(params)),
        str(len(values)),
    ]
    params.extend(values)
    return "{" + ", ".join(fields) + "}"
