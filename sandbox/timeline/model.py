"""The validated content of scene files, as the timeline consumes it.

`sandbox.files.scenes` builds these from TOML; tests and tools may build them directly. Times
here are absolute seconds (the loader has already added the scene start and resolved bar:beat). What
each kind of object has (fields, channels and their defaults) is its record in
sandbox/timeline/kinds/.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from sandbox.timeline.kinds import GLOBAL_TARGETS, KINDS

# The animatable channels of every target type. An action writes exactly one channel, so an
# action applies to a target exactly when the target's type has that channel.
TYPE_CHANNELS: dict[str, tuple[str, ...]] = {name: tuple(k.channels) for name, k in KINDS.items()}

__all__ = ["GLOBAL_TARGETS", "TYPE_CHANNELS", "Event", "ObjectDecl", "Scene", "channel_default"]


def channel_default(target_type: str, channel: str) -> Any:
    """The value a channel has before anything sets it."""
    return KINDS[target_type].channels[channel]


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
    origin: str = ""  # "path:line" of its [[objects]] table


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
