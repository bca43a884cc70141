"""The shape of an object kind record (see sandbox/timeline/kinds/__init__.py)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from sandbox.timeline.state import ObjectState, SceneRef


class Declared(Protocol):
    """An object as a scene file declared it (sandbox.timeline.model.ObjectDecl)."""

    id: str
    type: str
    initial: Mapping[str, Any]
    props: Mapping[str, Any]
    origin: str


@dataclass(frozen=True)
class Field:
    """One field of an object table: its kind, default (None: absent), range or choices."""

    kind: str  # number | int | bool | string | vec3 | ints | strings
    default: Any = None
    required: bool = False
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    nonzero: bool = False
    max_items: int | None = None  # for ints and strings lists


@dataclass(frozen=True)
class CField:
    """One static property in the player's object row (TimelineObject) and state.

    `c_type`: double | int | bool | string, or an enum over the property's choices (`enum`),
    `seeds` (a list of ints, stored in the shared seed table as first/count), `program` (a
    shader program, written as its index in render_programs) or `textures` (baked texture
    names, or "scene" for the frame so far, written as bake-pass indices).
    The value is `props[prop]`, else `default`.
    """

    name: str
    c_type: str
    default: Any = None
    prop: str = ""  # the property's name when it differs from the C field's
    choices: tuple[str, ...] = ()  # enum: the C constants, in order
    size: int = 0  # textures: how many the row holds

    @property
    def key(self) -> str:
        return self.prop or self.name


StateBuilder = Callable[[Declared, dict[str, Any], float, SceneRef], ObjectState]
Declarer = Callable[[str, dict[str, Any]], tuple[dict[str, Any], dict[str, Any]]]


@dataclass(frozen=True)
class ObjectKind:
    """Everything about one kind of scene object.

    `declare(id, checked fields)` gives (channel starting values, static properties);
    `state(decl, channel values at t, t, scene)` the object's state (local kinds only: the
    calendar reads global kinds' channels itself). `exclusive`: two fields a table may not
    both give. `default_id`: the id may be left out (it is the kind's name). `check(fields)`:
    (field, message) for each rule across fields the checked values break. `declarable`:
    False for a kind no scene file may declare (the music).
    """

    name: str
    fields: Mapping[str, Field]
    channels: Mapping[str, Any]
    declare: Declarer
    state: StateBuilder | None = None
    is_global: bool = False
    exclusive: tuple[str, str] | None = None
    default_id: bool = False
    c_row: tuple[CField, ...] = field(default=())
    check: Callable[[dict[str, Any]], list[tuple[str, str]]] | None = None
    declarable: bool = True


COMMON_FIELDS = {
    "position": Field("vec3"),
    "rotation": Field("vec3"),
    "scale": Field("number", low=0.0),
    "opacity": Field("number", low=0.0, high=1.0),
}
# The channels every local kind has, with their values before anything sets them.
COMMON_CHANNELS = {
    "position": (0.0, 0.0, 0.0),
    "rotation": (0.0, 0.0, 0.0),
    "scale": 1.0,
    "opacity": 1.0,
}


def common_initial(values: Mapping[str, Any]) -> dict[str, Any]:
    """The common channels a scene file gave (position, rotation, scale, opacity)."""
    return {k: values[k] for k in COMMON_CHANNELS if values.get(k) is not None}


def common_state(decl: Declared, values: Mapping[str, Any]) -> dict[str, Any]:
    """The ObjectState fields every local kind has, from its channel values at t."""
    opacity = values["opacity"]
    return {
        "id": decl.id,
        "type": decl.type,
        "position": values.get("position", (0.0, 0.0, 0.0)),
        "rotation": values.get("rotation", (0.0, 0.0, 0.0)),
        "scale": values.get("scale", 1.0),
        "opacity": opacity,
        "visible": opacity > 0.0,
    }
