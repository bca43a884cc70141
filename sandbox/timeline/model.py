"""The validated content of scene files, as the timeline consumes it.

`sandbox.scenes` builds these from TOML; tests and tools may build them directly. Times here are
absolute seconds (the loader has already added the scene start and resolved bar:beat).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from sandbox.timeline.state import FormationState, LaunchState, LiftState

# The animatable channels of every target type. An action writes exactly one channel, so an
# action applies to a target exactly when the target's type has that channel.
TYPE_CHANNELS: dict[str, tuple[str, ...]] = {
    "planet": ("position", "rotation", "scale", "opacity", "explosion"),
    "fleet": ("position", "rotation", "scale", "opacity", "formation", "lift", "launch"),
    "skydome": ("rotation", "opacity"),
    "camera": ("position", "target", "up", "fov"),
    "sun": ("position", "scale", "opacity"),
    "music": ("start",),
}

# Targets that exist in every scene and carry their values from one scene to the next.
GLOBAL_TARGETS: tuple[str, ...] = ("camera", "sun", "music")

CHANNEL_DEFAULTS: dict[str, Any] = {
    "position": (0.0, 0.0, 0.0),
    "rotation": (0.0, 0.0, 0.0),
    "scale": 1.0,
    "opacity": 1.0,
    "target": (0.0, 0.0, -1.0),
    "up": (0.0, 1.0, 0.0),
    "fov": 60.0,
    "formation": FormationState("grid", 2.0),
    "lift": LiftState(None),
    "launch": LaunchState(),
    "explosion": 0.0,
    "start": None,
}

# Per-target defaults that differ from CHANNEL_DEFAULTS.
TARGET_DEFAULTS: dict[str, dict[str, Any]] = {
    "camera": {"position": (0.0, 0.0, 10.0)},
    "sun": {"position": (0.0, 20.0, -100.0), "scale": 4.0},
}


def channel_default(target_type: str, channel: str) -> Any:
    """The value a channel has before anything sets it."""
    return TARGET_DEFAULTS.get(target_type, {}).get(channel, CHANNEL_DEFAULTS[channel])


@dataclass(frozen=True)
class Event:
    """One calendar record: from `start` to `end` (absolute s), `action` on `target`."""

    start: float
    end: float
    target: str
    action: str
    params: tuple[float, ...] = ()
    easing: str = "linear"
    options: Mapping[str, str] = field(default_factory=dict)
    origin: str = ""  # "path:line" of the event, for messages and the timeline panel


@dataclass(frozen=True)
class ObjectDecl:
    """An object of a scene: its channels' starting values and its static properties.

    For camera and sun, `initial` holds only the fields the scene file gave: the others keep
    the value they had at the end of the previous scene.
    """

    id: str
    type: str
    initial: Mapping[str, Any] = field(default_factory=dict)
    props: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Scene:
    """One scene file: name, absolute span, objects and events (absolute times)."""

    name: str
    start: float
    end: float
    objects: tuple[ObjectDecl, ...] = ()
    events: tuple[Event, ...] = ()
    path: str = ""
    line: int = 0  # line of the scene's start in its file, for cross-file messages
