"""The actions events can perform: one registry, name → channel, parameter schema, function.

Adding an action is one decorated function here: `@action(name, channel, ParamSchema(...))`.
Validation (`sandbox.files.scenes`) reads the schema and options from the registry, so a new action
is checked and documented with no other change. An action function gets the channel's value at
the event's start, the event's numbers, the eased progress e ∈ [0, 1] and the event itself, and
returns the channel's value: a pure function, so the timeline can evaluate any instant directly.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from math import atan2, cos, hypot, radians, sin
from typing import Any

import numpy as np

from sandbox.procgen.bezier import bezier
from sandbox.timeline.formations import FORMATION_KINDS
from sandbox.timeline.model import Event
from sandbox.timeline.state import FormationState, LaunchState, LiftState, Vec3

ActionFn = Callable[[Any, tuple[float, ...], float, Event], Any]


@dataclass(frozen=True)
class ParamSchema:
    """How many numbers an action takes: named ones (trailing ones may have defaults), or
    repeated groups of `repeat` numbers (at least `min_groups`), e.g. a list of points."""

    names: tuple[str, ...] = ()
    defaults: tuple[float, ...] = ()
    repeat: int = 0
    min_groups: int = 1
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    def accepts(self, count: int) -> bool:
        if self.repeat:
            return count % self.repeat == 0 and count // self.repeat >= self.min_groups
        return len(self.names) - len(self.defaults) <= count <= len(self.names)

    def complete(self, params: tuple[float, ...]) -> tuple[float, ...]:
        """`params` with the defaults of the missing trailing names filled in."""
        if self.repeat:
            return params
        missing = len(self.names) - len(params)
        return params + self.defaults[len(self.defaults) - missing :] if missing else params

    def describe(self) -> str:
        if self.repeat:
            return f"{self.min_groups} or more groups of {self.repeat} numbers"
        if not self.names:
            return "no numbers"
        required = len(self.names) - len(self.defaults)
        count = f"{required}" if not self.defaults else f"{required} to {len(self.names)}"
        return f"{count} numbers ({', '.join(self.names)})"


@dataclass(frozen=True)
class OptionSpec:
    """A string field an action takes besides its numbers; `default` None means required."""

    choices: tuple[str, ...]
    default: str | None = None


@dataclass(frozen=True)
class ActionSpec:
    name: str
    channel: str
    params: ParamSchema
    apply: ActionFn
    options: Mapping[str, OptionSpec] = field(default_factory=dict)
    doc: str = ""


ACTIONS: dict[str, ActionSpec] = {}


def action(
    name: str,
    channel: str,
    params: ParamSchema,
    options: Mapping[str, OptionSpec] | None = None,
) -> Callable[[ActionFn], ActionFn]:
    """Register the decorated function as action `name` writing `channel`."""

    def register(fn: ActionFn) -> ActionFn:
        doc = (fn.__doc__ or "").strip().splitlines()[0] if fn.__doc__ else ""
        ACTIONS[name] = ActionSpec(name, channel, params, fn, dict(options or {}), doc)
        return fn

    return register


def mix(a: Any, b: Any, e: float) -> Any:
    """a·(1−e) + b·e for floats or tuples: exactly a at e = 0 and exactly b at e = 1."""
    if isinstance(a, tuple):
        return tuple(x * (1.0 - e) + y * e for x, y in zip(a, b, strict=True))
    return a * (1.0 - e) + b * e


_XYZ = ParamSchema(("x", "y", "z"))


@action("move_to", "position", _XYZ)
def move_to(start: Vec3, params: tuple[float, ...], e: float, event: Event) -> Vec3:
    """Move in a straight line to the point (x, y, z)."""
    return mix(start, params, e)


@action("rotate_to", "rotation", ParamSchema(("rx", "ry", "rz")))
def rotate_to(start: Vec3, params: tuple[float, ...], e: float, event: Event) -> Vec3:
    """Turn to the Euler angles (degrees; about x, then y, then z)."""
    return mix(start, params, e)


@action("scale_to", "scale", ParamSchema(("scale",), ranges={"scale": (0.0, 1e6)}))
def scale_to(start: float, params: tuple[float, ...], e: float, event: Event) -> float:
    """Grow or shrink to a uniform scale (the sun: its size)."""
    return mix(start, params[0], e)


@action("fade", "opacity", ParamSchema(("opacity",), ranges={"opacity": (0.0, 1.0)}))
def fade(start: float, params: tuple[float, ...], e: float, event: Event) -> float:
    """Fade to an opacity in [0, 1]; at 0 the object is not drawn."""
    return mix(start, params[0], e)


@action(
    "orbit",
    "position",
    ParamSchema(("cx", "cy", "cz", "radius", "sweep"), ranges={"radius": (0.0, 1e6)}),
)
def orbit(start: Vec3, params: tuple[float, ...], e: float, event: Event) -> Vec3:
    """Circle about the vertical axis through (cx, cy, cz) by `sweep` degrees, from where the
    target is, easing its distance from the axis to `radius`; its height stays."""
    cx, _, cz, radius, sweep = params
    dx, dz = start[0] - cx, start[2] - cz
    r = hypot(dx, dz) * (1.0 - e) + radius * e
    angle = atan2(dz, dx) + radians(sweep) * e
    return (cx + r * cos(angle), start[1], cz + r * sin(angle))


@action(
    "follow_path",
    "position",
    ParamSchema(repeat=3),
    {"curve": OptionSpec(("catmull_rom", "bezier"), "catmull_rom")},
)
def follow_path(start: Vec3, params: tuple[float, ...], e: float, event: Event) -> Vec3:
    """Travel from where the target is along a curve: through the points (Catmull–Rom) or
    with them as Bézier control points, ending at the last one."""
    points = np.array([start, *(params[i : i + 3] for i in range(0, len(params), 3))])
    if e <= 0.0:
        return start
    if e >= 1.0:
        return tuple(float(v) for v in points[-1])
    if event.options.get("curve") == "bezier":
        value = bezier(points, np.array([e]))[0]
    else:
        value = _catmull_rom(points, e)
    return (float(value[0]), float(value[1]), float(value[2]))


def _catmull_rom(points: np.ndarray, e: float) -> np.ndarray:
    spans = len(points) - 1
    s = e * spans
    i = min(int(s), spans - 1)
    u = s - i
    p0, p1 = points[max(i - 1, 0)], points[i]
    p2, p3 = points[i + 1], points[min(i + 2, spans)]
    return 0.5 * (
        2 * p1
        + (p2 - p0) * u
        + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u
        + (3 * p1 - p0 - 3 * p2 + p3) * u**3
    )


@action("look_at", "target", _XYZ)
def look_at(start: Vec3, params: tuple[float, ...], e: float, event: Event) -> Vec3:
    """Swing the camera's aim to the point (x, y, z)."""
    return mix(start, params, e)


@action("up_to", "up", _XYZ)
def up_to(start: Vec3, params: tuple[float, ...], e: float, event: Event) -> Vec3:
    """Roll the camera: change its up vector to (x, y, z)."""
    return mix(start, params, e)


@action("fov_to", "fov", ParamSchema(("degrees",), ranges={"degrees": (1.0, 179.0)}))
def fov_to(start: float, params: tuple[float, ...], e: float, event: Event) -> float:
    """Zoom: change the camera's vertical field of view (degrees)."""
    return mix(start, params[0], e)


@action(
    "formation",
    "formation",
    ParamSchema(("spacing", "radius"), (0.0,), ranges={"spacing": (0, 1e6), "radius": (0, 1e6)}),
    {"kind": OptionSpec(FORMATION_KINDS)},
)
def formation(
    start: FormationState, params: tuple[float, ...], e: float, event: Event
) -> FormationState:
    """Re-form the fleet as `kind` (grid, v, ring, sphere, scatter) with this spacing;
    radius 0 derives ring/sphere/scatter size from the spacing."""
    target = FormationState(event.options["kind"], params[0], params[1], e, start)
    return target.settled()


@action("lift_off", "lift", ParamSchema(("stagger",), (0.5,), ranges={"stagger": (0.0, 0.95)}))
def lift_off(start: LiftState, params: tuple[float, ...], e: float, event: Event) -> LiftState:
    """Ships rise from the planet the fleet is landed on to their formation slots, one after
    another: `stagger` ∈ [0, 0.95] is the share of the event spent waiting for the last."""
    return LiftState(start.planet, mix(start.progress, 1.0, e), params[0])


@action(
    "launch",
    "launch",
    ParamSchema(("x", "y", "z", "arc"), (0.3,), ranges={"arc": (0.0, 4.0)}),
)
def launch(start: LaunchState, params: tuple[float, ...], e: float, event: Event) -> LaunchState:
    """Every ship fires a missile at the point (x, y, z), arriving at the event's end; `arc`
    bends each flight forward of its ship (a share of the distance, default 0.3)."""
    x, y, z, arc = params
    return LaunchState(e, (x, y, z), arc)


@action("explode", "explosion", ParamSchema())
def explode(start: float, params: tuple[float, ...], e: float, event: Event) -> float:
    """The planet explodes over the event: a flash, a shockwave ring, its crust flying apart
    as debris and a glow fading out by the event's end (fade the planet itself out with
    `fade`)."""
    return e


@action("start_music", "start", ParamSchema())
def start_music(start: float | None, params: tuple[float, ...], e: float, event: Event) -> float:
    """Start the music at the event's start time."""
    return event.start
