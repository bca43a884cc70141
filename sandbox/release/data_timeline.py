"""The timeline part of the release's C data (declared in the player's data/timeline.h).

Written from `inputs.export` (ExportData), the same snapshot `sandbox export` writes: the
scenes, their objects with every channel's starting value (defaults filled in here, from the
timeline's own `channel_default`), the camera/sun values each scene file sets, and the events
with their schema defaults filled in. Names become the C enum constants of the player's
timeline headers (`ACTION_` + the action's name upper-cased, ...), so an action, easing,
formation or option value that C does not implement fails to compile, naming it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from sandbox.core.errors import SandboxError
from sandbox.release.c_constants import check_limit
from sandbox.release.c_kinds import enum_constant
from sandbox.release.c_literal import c_double, c_string
from sandbox.release.data_params import param_order
from sandbox.release.part import DataPart
from sandbox.release.snapshot import ExportData, ExportEvent, c_identifier
from sandbox.render.planets import MATERIALS, material_for
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.keys import curve_of
from sandbox.timeline.kinds import GLOBAL_TARGETS, KINDS, CField
from sandbox.timeline.kinds.base import COMMON_CHANNELS
from sandbox.timeline.kinds.shader import SCENE_CHANNEL
from sandbox.timeline.model import TYPE_CHANNELS, ObjectDecl, channel_default
from sandbox.timeline.state import FormationState, LiftState

# The C enum each option of an action is written as (e.g. kind = "v" → FORMATION_V).
OPTION_ENUMS = {"kind": "FORMATION", "curve": "CURVE"}
TARGETS = {"camera": "TARGET_CAMERA", "sun": "TARGET_SUN", "music": "TARGET_MUSIC"}
_NO_FORMATION = FormationState("grid", 0.0)  # the formation columns of kinds without one
DOUBLE_BYTES, INT_BYTES = 8, 4
MAX_OBJECTS = 64  # WorldState's capacity (MAX_OBJECTS in the player's timeline/state.h)


def face_name(initializer: str) -> str:
    """A row's name (a scene's, an object's id) for `--state` alone: data/timeline.h's FACE_NAME
    keeps it only in the checked build (INTRO_FACES), so the shipped file carries no names."""
    return f"FACE_NAME({initializer})"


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


@dataclass(frozen=True)
class Names:
    """How a row names what the render part holds: programs and bake passes, by index."""

    programs: tuple[str, ...] = ()  # render_programs' slot names, in order
    textures: tuple[str, ...] = ()  # bake_passes' names, in order
    slot_of: Callable[[ObjectDecl], str] | None = None  # the slot drawing a shader object

    def program(self, obj: ObjectDecl, program: str) -> int:
        name = self.slot_of(obj) if self.slot_of else program
        if name not in self.programs:
            raise SandboxError(f"object {obj.id}: the release has no program {program}")
        return self.programs.index(name)

    def texture(self, obj: ObjectDecl, name: str) -> str:
        if name == SCENE_CHANNEL:
            return "TEXTURE_SCENE"
        if name not in self.textures:
            raise SandboxError(f"object {obj.id}: no baked texture {name!r}")
        return str(self.textures.index(name))


def part(inputs) -> DataPart:
    """Scenes, objects, camera/sun sets and defaults, events, keys, params and seeds."""
    engine = inputs.engine
    renderer = engine.renderer
    names = Names(
        tuple(renderer.programs.slots), tuple(engine.bakes.names), renderer.shaders.slot_for
    )
    return timeline_part(inputs.export, names)


def timeline_part(data: ExportData, names: Names = Names()) -> DataPart:
    if not data.scenes:
        raise SandboxError("the export has no scenes: the release needs the whole calendar")
    check_limit("MAX_SCENES", len(data.scenes), "scenes")
    check_limit("MAX_SEEDS", len(set(data.seeds)), "distinct ship seeds")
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
        row = f"{{{d(scene.start)}, {d(scene.end)}, {len(objects)}, {len(local)}"
        scenes.append(row + f" {face_name(c_string(scene.name))}}}")
        for obj in local:
            objects.append(_object_row(obj, ids, seeds, names))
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
    keys = _key_rows(data, params)
    source = (
        array("TimelineScene", "timeline_scenes", scenes)
        + array("TimelineObject", "timeline_objects", objects)
        + array("TimelineSet", "timeline_sets", sets)
        + array("TimelineSet", "timeline_defaults", defaults)
        + array("TimelineEvent", "timeline_events", events)
        + array("TimelineKey", "timeline_keys", keys)
        + f"const double timeline_params[] = {{{','.join(d(p) for p in params) or '0'}}};\n"
        + f"const int timeline_seeds[] = {{{','.join(str(s) for s in seeds) or '0'}}};\n"
    )
    size = (  # the shipped build's rows: no names (face_name)
        len(scenes) * (2 * DOUBLE_BYTES + 2 * INT_BYTES)
        + len(objects) * (18 * DOUBLE_BYTES + 9 * INT_BYTES)
        + (len(sets) + len(defaults)) * (3 * DOUBLE_BYTES + 3 * INT_BYTES)
        + len(events) * (2 * DOUBLE_BYTES + 9 * INT_BYTES)
        + len(keys) * (DOUBLE_BYTES + 4 * INT_BYTES)
        + len(params) * DOUBLE_BYTES
        + len(seeds) * INT_BYTES
    )
    return DataPart("timeline", source, size)


def _object_row(obj: ObjectDecl, ids: dict[str, int], seeds: list[int], names: Names) -> str:
    channels = KINDS[obj.type].channels

    def initial(channel: str) -> Any:  # a kind without the channel: the common default
        default = channels[channel] if channel in channels else COMMON_CHANNELS[channel]
        return obj.initial.get(channel, default)

    formation: FormationState = initial("formation") if "formation" in channels else _NO_FORMATION
    lift: LiftState = initial("lift") if "lift" in channels else LiftState(None)
    if formation.previous is not None:
        raise SandboxError(f"object {obj.id}: a scene cannot start mid-way between formations")
    planet = ids[lift.planet] if lift.planet is not None else -1
    fields = [
        f".type = {enum('OBJECT', obj.type)}",
        f".position = {vec(initial('position'))}",
        f".rotation = {vec(initial('rotation'))}",
        f".scale = {d(initial('scale'))}",
        f".opacity = {d(initial('opacity'))}",
        f".formation = {enum('FORMATION', formation.kind)}",
        f".spacing = {d(formation.spacing)}",
        f".formation_radius = {d(formation.radius)}",
        f".lift_planet = {planet}",
        f".lift_progress = {d(lift.progress)}",
        f".lift_stagger = {d(lift.stagger)}",
    ]
    if obj.type == "planet":
        material = material_for(obj.id, obj.props.get("texture"))
        fields.append(f".material = {MATERIALS.index(material)}")
    props = [_prop(field, obj, seeds, names) for field in KINDS[obj.type].c_row]
    face = face_name(f".id = {c_string(obj.id)}")
    return "{" + ", ".join(fields) + ", .props = {" + ", ".join(props) + "} " + face + "}"


def _prop(field: CField, obj: ObjectDecl, seeds: list[int], names: Names) -> str:
    """One property of a row as a designated initializer (its kind's record gives its type)."""
    value = obj.props.get(field.key)
    if value is None:
        value = field.default
    if field.c_type == "seeds":
        first = len(seeds)
        seeds.extend(int(s) for s in value or ())
        return f".first_seed = {first}, .seed_count = {len(seeds) - first}"
    if field.c_type == "textures":
        items = [names.texture(obj, n) for n in value or ()]
        padded = (items + ["TEXTURE_NONE"] * field.size)[: field.size]
        return f".{field.name} = {{{', '.join(map(str, padded))}}}"
    if field.c_type == "program":
        return f".{field.name} = {names.program(obj, value)}"
    if field.c_type == "enum":
        return f".{field.name} = {enum_constant(field.name, value)}"
    if field.c_type == "string":
        return f".{field.name} = {c_string(value) if value is not None else '0'}"
    if field.c_type in ("int", "bool"):
        return f".{field.name} = {int(value or 0)}"
    return f".{field.name} = {d(value or 0.0)}"


def _set_row(scene: int, target: str, channel: str, value: Any) -> str:
    values = value if isinstance(value, tuple) else (value,)
    padded = (*values, 0.0, 0.0, 0.0)[:3]
    return f"{{{scene}, {TARGETS[target]}, {enum('CHANNEL', channel)}, {vec(padded)}}}"


def _key_rows(data: ExportData, params: list[float]) -> list[str]:
    """The keys, by parameter (its place in intro_params[]) then time, their values appended
    to `params`; an interpolation as its easing's constant (Rocket's smooth and ramp are
    smoothstep and in_quad) or KEY_STEP."""
    _, order = param_order(data.params)
    place = {p.spec.id: i for i, p in enumerate(order)}
    rows = []
    for key in sorted(data.keys, key=lambda k: (place[k.param], k.time)):
        curve = curve_of(key.interpolation)
        easing = "KEY_STEP" if curve is None else enum("EASING", curve.__name__)
        row = f"{{{d(key.time)}, {place[key.param]}, {easing}, {len(params)}, {len(key.value)}}}"
        rows.append(row)
        params.extend(key.value)
    return rows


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
