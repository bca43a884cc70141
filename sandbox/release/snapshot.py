"""What the release build consumes: parameter values, the event calendar and the ship seeds.

`build_export()` snapshots a registry and a calendar into an `ExportData`, checking everything
the writers rely on (finite numbers, C-identifier names without collisions, 32-bit seeds). The
release's data parts (sandbox/release/data_*.py), `json_export` and the budget only read
`ExportData`, so all of them describe exactly the same intro.

`scenes` carries what a player needs besides the events to rebuild the calendar: each scene's
span and objects (channel values at the scene's start, static properties), including the
camera and sun values a scene file sets at its start; events name their scene and options.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from sandbox.core.errors import SandboxError
from sandbox.core.params import VECTOR_SIZES, ParamSpec, Registry, Value
from sandbox.timeline.keys import KEY_ACTION
from sandbox.timeline.kinds import GLOBAL_TARGETS
from sandbox.timeline.model import ObjectDecl
from sandbox.timeline.state import FormationState, LiftState

INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1

_NOT_IDENT = re.compile(r"[^A-Za-z0-9]+")


@dataclass(frozen=True)
class ExportEvent:
    """One calendar record: `action` on `target` from `start` to `end` (absolute seconds)."""

    start: float
    end: float
    target: str
    action: str
    params: tuple[float, ...] = ()
    easing: str = "linear"
    options: tuple[tuple[str, str], ...] = ()  # (name, value) sorted by name, e.g. ("kind", "v")
    scene: int = 0  # index into ExportData.scenes: the scene whose objects `target` names


@dataclass(frozen=True)
class ExportKey:
    """One key of an animated parameter (docs/keys.md): absolute time, the value's
    components, and the interpolation onwards (step, linear, smooth, ramp or an easing)."""

    param: str
    time: float
    value: tuple[float, ...]
    interpolation: str = "linear"


@dataclass(frozen=True)
class ExportScene:
    """One scene: name, absolute span and its objects in file order, as the scene loader
    resolved them (`initial`: channel values at the scene's start; for camera and sun only
    the fields the file sets; `props`: static properties)."""

    name: str
    start: float
    end: float
    objects: tuple[ObjectDecl, ...] = ()


@dataclass(frozen=True)
class ExportParam:
    """One parameter as exported: its declaration, its value and its C identifier."""

    spec: ParamSpec
    value: Value
    name: str


@dataclass(frozen=True)
class ExportData:
    """Everything the writers emit, validated and in a fixed order.

    Params are sorted by id; events by start time (stable, so equal starts keep calendar
    order); targets, actions and easings are the sorted distinct names the events use, and an
    event refers to them by index (the C enums).
    """

    params: tuple[ExportParam, ...]
    events: tuple[ExportEvent, ...]
    seeds: tuple[int, ...]
    targets: tuple[str, ...]
    actions: tuple[str, ...]
    easings: tuple[str, ...]
    scenes: tuple[ExportScene, ...] = ()
    keys: tuple[ExportKey, ...] = ()  # by parameter id, then time (stable)


def c_identifier(name: str) -> str:
    """A dotted id as an upper-case C/GLSL identifier: `earth.sea-level` → `EARTH_SEA_LEVEL`.

    Runs of other characters become one underscore (GLSL reserves names with `__`).
    """
    ident = _NOT_IDENT.sub("_", name).strip("_").upper()
    if not ident:
        raise SandboxError(f"{name!r} has no letters or digits to make a C name from")
    return f"N_{ident}" if ident[0].isdigit() else ident


def flat_components(spec: ParamSpec, value: Value) -> tuple[float | int | bool, ...]:
    """A value as its scalar components (one for scalars, N for vectors)."""
    return tuple(value) if spec.type in VECTOR_SIZES else (value,)  # type: ignore[arg-type]


def _check_finite(values: Iterable[float], what: str) -> None:
    for value in values:
        if not math.isfinite(value):
            raise SandboxError(f"{what}: {value!r} is not a finite number")


def _unique_names(names: Iterable[tuple[str, str]], what: str) -> None:
    """Raise when two different source names map to the same identifier."""
    seen: dict[str, str] = {}
    for source, ident in names:
        if seen.setdefault(ident, source) != source:
            raise SandboxError(
                f"{what} {seen[ident]!r} and {source!r} both export as {ident}; rename one"
            )


def build_export(
    registry: Registry,
    events: Sequence[ExportEvent],
    seeds: Sequence[int],
    scenes: Sequence[ExportScene] = (),
    keys: Sequence[ExportKey] = (),
) -> ExportData:
    """Snapshot the registry's current values, the calendar, the seeds and the scenes;
    SandboxError if any of them cannot be written faithfully (non-finite numbers, name
    collisions, seeds > 32 bit, an event naming a scene or object that is not there)."""
    params = []
    for spec in registry:
        value = spec.coerce(registry.values[spec.id])
        name = c_identifier(spec.id)
        if spec.type == "int" and not INT32_MIN <= value <= INT32_MAX:  # type: ignore[operator]
            raise SandboxError(f"parameter {spec.id}: {value} does not fit in a 32-bit int")
        params.append(ExportParam(spec, value, name))
    _unique_names(((p.spec.id, p.name) for p in params), "parameters")

    ordered = tuple(sorted(events, key=lambda e: e.start))
    for index, event in enumerate(ordered):
        what = f"event {index} ({event.target} {event.action} at {event.start})"
        _check_finite((event.start, event.end, *event.params), what)
        if event.end < event.start:
            raise SandboxError(f"{what}: ends at {event.end}, before it starts")
        if scenes:
            _check_event_scene(event, scenes, what)
    for scene in scenes:
        _check_finite((scene.start, scene.end), f"scene {scene.name}")
        for obj in scene.objects:
            _check_finite(_object_numbers(obj), f"scene {scene.name}, object {obj.id}")
    targets = tuple(sorted({e.target for e in ordered}))
    actions = tuple(sorted({e.action for e in ordered}))
    easings = tuple(sorted({e.easing for e in ordered}))
    for what, names in (("targets", targets), ("actions", actions), ("easings", easings)):
        _unique_names(((n, c_identifier(n)) for n in names), what)

    seed_list = []
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise SandboxError(f"ship seed {seed!r} is not a whole number")
        if not INT32_MIN <= seed <= INT32_MAX:
            raise SandboxError(f"ship seed {seed} does not fit in a 32-bit int")
        seed_list.append(seed)
    specs = {p.spec.id: p.spec for p in params}
    for key in keys:
        what = f"key of {key.param} at {key.time:g} s"
        _check_finite((key.time, *key.value), what)
        spec = specs.get(key.param)
        if spec is None or spec.kind != "uniform":
            raise SandboxError(f"{what}: no uniform parameter {key.param} to animate")
        if len(key.value) != len(flat_components(spec, spec.default)):
            raise SandboxError(f"{what}: {len(key.value)} numbers for a {spec.type}")
    ordered_keys = tuple(sorted(keys, key=lambda k: (k.param, k.time)))
    return ExportData(
        tuple(params),
        ordered,
        tuple(seed_list),
        targets,
        actions,
        easings,
        tuple(scenes),
        ordered_keys,
    )


def _check_event_scene(event: ExportEvent, scenes: Sequence[ExportScene], what: str) -> None:
    if not 0 <= event.scene < len(scenes):
        raise SandboxError(f"{what}: scene {event.scene} does not exist")
    scene = scenes[event.scene]
    ids = {o.id for o in scene.objects} | set(GLOBAL_TARGETS)
    if event.target not in ids:
        raise SandboxError(f"{what}: scene {scene.name} has no object {event.target!r}")


def _object_numbers(obj: ObjectDecl) -> list[float]:
    """Every number of an object's initial values and properties (for the finite check)."""
    numbers: list[float] = []
    for value in (*obj.initial.values(), *obj.props.values()):
        if isinstance(value, (FormationState, LiftState)):
            value = tuple(v for v in vars(value).values() if isinstance(v, float))
        items = value if isinstance(value, tuple | list) else (value,)
        numbers.extend(v for v in items if isinstance(v, float))
    return numbers


def events_from_timeline(timeline: Any) -> list[ExportEvent]:
    """Every event of a `sandbox.timeline.Timeline`'s scenes (absolute times) as ExportEvents.

    Options (strings, e.g. a formation kind) travel sorted by name; `scene` is the index of
    the event's scene."""
    return [
        ExportEvent(
            e.start,
            e.end,
            e.target,
            e.action,
            tuple(e.params),
            e.easing,
            tuple(sorted(e.options.items())),
            index,
        )
        for index, scene in enumerate(timeline.scenes)
        for e in scene.events
        if e.action != KEY_ACTION  # keys travel as ExportKeys
    ]


def keys_from_timeline(timeline: Any, animated: Iterable[str]) -> list[ExportKey]:
    """The keys of the parameters in `animated` (those the engine moves: `Engine.animated`)."""
    return [
        ExportKey(param_id, k.time, k.value, k.interpolation)
        for param_id in animated
        for k in timeline.keys[param_id].keys
    ]


def scenes_from_timeline(timeline: Any) -> list[ExportScene]:
    """Every scene of a `sandbox.timeline.Timeline` with its objects, in play order."""
    return [
        ExportScene(
            scene.name,
            scene.start,
            scene.end,
            scene.objects,
        )
        for scene in timeline.scenes
    ]


def seeds_from_timeline(timeline: Any) -> list[int]:
    """The ship seeds of every fleet in play order: each fleet's `seeds` list, scene by scene."""
    return [
        int(seed)
        for scene in timeline.scenes
        for decl in scene.objects
        if decl.type == "fleet"
        for seed in decl.props.get("seeds", ())
    ]
