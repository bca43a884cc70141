"""The event calendar: scenes, their objects' channels, and `Timeline.evaluate(t)`.

Objects belong to their scene; camera, sun and music are global and carry their values across
scene boundaries (a scene file's camera/sun fields are set at the scene's start). Everything is
precomputed at construction, so `evaluate` is a pure function of t whose cost is one bisect and
at most one action call per channel of the playing scene.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from math import sqrt
from typing import Any

from sandbox.core.errors import SceneError
from sandbox.timeline.actions import ACTIONS
from sandbox.timeline.easing import EASINGS
from sandbox.timeline.events import Channel, EventSegment, Segment, SetSegment
from sandbox.timeline.keys import KEY_ACTION, Key, KeyTrack, key_tracks, param_of
from sandbox.timeline.kinds import KINDS
from sandbox.timeline.model import (
    GLOBAL_TARGETS,
    TYPE_CHANNELS,
    Event,
    ObjectDecl,
    Scene,
    channel_default,
)
from sandbox.timeline.state import CameraState, ObjectState, SceneRef, SunState, WorldState


def _segment(event: Event) -> EventSegment:
    spec = ACTIONS.get(event.action)
    if spec is None:
        raise SceneError(f"unknown action {event.action!r}", event.origin)
    curve = EASINGS.get(event.easing)
    if curve is None:
        raise SceneError(f"unknown easing {event.easing!r}", event.origin)
    return EventSegment(event, spec, curve, spec.params.complete(tuple(event.params)))


@dataclass(frozen=True)
class _SceneTracks:
    ref: SceneRef
    objects: tuple[tuple[ObjectDecl, dict[str, Channel]], ...]


class Timeline:
    """All scenes in play order; `evaluate(t)` gives the world at absolute time t."""

    def __init__(self, scenes: Sequence[Scene]):
        if not scenes:
            raise SceneError("a timeline needs at least one scene")
        self.scenes: tuple[Scene, ...] = tuple(scenes)
        self._scene_starts = [s.start for s in self.scenes]
        global_segments: dict[tuple[str, str], list[Segment]] = {}
        tracks = []
        keys: dict[str, list[Key]] = {}
        for index, scene in enumerate(self.scenes):
            by_target: dict[str, list[EventSegment]] = {}
            for event in scene.events:
                if event.action == KEY_ACTION:
                    key = Key(event.start, tuple(event.params), event.easing, event.origin)
                    keys.setdefault(param_of(event.target) or "", []).append(key)
                    continue
                by_target.setdefault(event.target, []).append(_segment(event))
            objects = []
            for decl in scene.objects:
                if decl.type in GLOBAL_TARGETS:
                    for channel, value in decl.initial.items():
                        key = (decl.type, channel)
                        global_segments.setdefault(key, []).append(SetSegment(scene.start, value))
                    continue
                channels = {
                    name: Channel(
                        decl.initial.get(name, channel_default(decl.type, name)),
                        [s for s in by_target.get(decl.id, []) if s.spec.channel == name],
                    )
                    for name in TYPE_CHANNELS[decl.type]
                }
                objects.append((decl, channels))
            for target in GLOBAL_TARGETS:
                for segment in by_target.get(target, []):
                    global_segments.setdefault((target, segment.spec.channel), []).append(segment)
            ref = SceneRef(index, scene.name, scene.start, scene.end)
            tracks.append(_SceneTracks(ref, tuple(objects)))
        self._tracks = tuple(tracks)
        # Animated parameters, by id: one track across every scene (docs/keys.md).
        self.keys: dict[str, KeyTrack] = key_tracks(keys)
        self._globals = {
            (target, name): Channel(
                channel_default(target, name), global_segments.get((target, name), [])
            )
            for target in GLOBAL_TARGETS
            for name in TYPE_CHANNELS[target]
        }

    @property
    def start(self) -> float:
        return self.scenes[0].start

    @property
    def end(self) -> float:
        return self.scenes[-1].end

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def events(self) -> tuple[Event, ...]:
        """Every event of every scene, in play order (for the timeline panel)."""
        return tuple(e for s in self.scenes for e in s.events)

    def param_values(self, t: float) -> dict[str, tuple[float, ...]]:
        """Every animated parameter's value at t, by id (components, as keys write them)."""
        return {param_id: track.value(t) for param_id, track in self.keys.items()}

    def scene_index(self, t: float) -> int:
        """The scene playing at t: the last one started (the first before the intro starts)."""
        return max(bisect_right(self._scene_starts, t) - 1, 0)

    def evaluate(self, t: float) -> WorldState:
        """The world at absolute time t: a pure function of t."""
        t = float(t)
        track = self._tracks[self.scene_index(t)]

        def g(target: str, name: str) -> Any:
            return self._globals[(target, name)].value(t)

        camera = CameraState(
            g("camera", "position"), g("camera", "target"), g("camera", "up"), g("camera", "fov")
        )
        sx, sy, sz = g("sun", "position")
        distance = sqrt(sx * sx + sy * sy + sz * sz)
        direction = (sx / distance, sy / distance, sz / distance) if distance else (0.0, 0.0, 1.0)
        sun = SunState(direction, distance, g("sun", "scale"), g("sun", "opacity"))
        objects = {
            decl.id: _object_state(decl, {n: c.value(t) for n, c in channels.items()}, t, track.ref)
            for decl, channels in track.objects
        }
        return WorldState(t, track.ref, camera, sun, g("music", "start"), objects)


def _object_state(
    decl: ObjectDecl, values: dict[str, Any], t: float, scene: SceneRef
) -> ObjectState:
    state = KINDS[decl.type].state
    assert state is not None, f"{decl.type} is a global kind"
    return state(decl, values, t, scene)
