"""What the world looks like at one instant: frozen dataclasses, compared by value.

`Timeline.evaluate(t)` returns a `WorldState`; renderers read it and never write it. Angles are
Euler degrees applied about x, then y, then z (the thesis's model matrix); lengths are in the
scene files' units (planet radii of a few units).
"""

from __future__ import annotations

from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class FormationState:
    """A fleet's formation, possibly mid-way from `previous` to this one (`blend` < 1).

    `radius` 0 means "derived from spacing" (ring: circumference = count · spacing).
    """

    kind: str
    spacing: float
    radius: float = 0.0
    blend: float = 1.0
    previous: FormationState | None = None

    def settled(self) -> FormationState:
        """This formation without its history once the blend is complete."""
        if self.blend >= 1.0 and self.previous is not None:
            return FormationState(self.kind, self.spacing, self.radius)
        return self


@dataclass(frozen=True)
class LiftState:
    """How far a fleet has risen off `planet` (None: it is flying); 1 means every ship is up.

    `stagger` ∈ [0, 0.95] is the share of the lift spent waiting for the last ship to start.
    """

    planet: str | None
    progress: float = 1.0
    stagger: float = 0.0


@dataclass(frozen=True)
class LaunchState:
    """A fleet's missiles, `progress` ∈ [0, 1] of the way from each ship to `target`
    (0: not launched, 1: arrived); `arc` bends each flight forward of its ship, as a share of
    the distance flown."""

    progress: float = 0.0
    target: Vec3 = (0.0, 0.0, 0.0)
    arc: float = 0.0


@dataclass(frozen=True)
class SceneRef:
    """Which scene is playing: its index in play order, name and absolute span."""

    index: int
    name: str
    start: float
    end: float


@dataclass(frozen=True)
class CameraState:
    position: Vec3
    target: Vec3
    up: Vec3
    fov: float  # vertical field of view, degrees


@dataclass(frozen=True)
class SunState:
    direction: Vec3  # unit vector from the scene origin towards the sun
    distance: float
    size: float
    opacity: float


@dataclass(frozen=True, kw_only=True)
class ObjectState:
    """Common to every scene object; per-type fields live in the subclasses."""

    id: str
    type: str
    position: Vec3
    rotation: Vec3
    scale: float
    opacity: float
    visible: bool


@dataclass(frozen=True, kw_only=True)
class PlanetState(ObjectState):
    texture: str
    radius: float
    clouds: bool
    spin: float = 0.0  # degrees per second about its own y axis (already in `rotation`)
    explosion: float = 0.0  # how far its explosion has gone, [0, 1]; 0: intact


@dataclass(frozen=True, kw_only=True)
class FleetState(ObjectState):
    seeds: tuple[int, ...]  # ship mesh seeds; ship i uses seeds[i % len(seeds)]
    count: int
    formation: FormationState
    lift: LiftState
    seed: int  # drives per-ship jitter, scatter and lift-off order
    jitter: float  # static random offset per ship, units
    tilt_jitter: float  # static random tilt per ship, degrees
    wobble: float  # slow bobbing amplitude, units
    time: float  # absolute time, for the wobble
    launch: LaunchState = LaunchState()

    def ship_seeds(self) -> tuple[int, ...]:
        """The mesh seed of every ship, in instance order."""
        return tuple(self.seeds[i % len(self.seeds)] for i in range(self.count))


@dataclass(frozen=True, kw_only=True)
class SkydomeState(ObjectState):
    radius: float


@dataclass(frozen=True, kw_only=True)
class ShaderState(ObjectState):
    """A shader object (sandbox/timeline/kinds/shader.py): its program on a standard mesh."""

    program: str  # shaders/<program>.frag (+ .vert)
    mesh: str  # fullscreen | quad | sphere | ship | points
    count: int  # instances (points: vertices)
    blend: str  # opaque | alpha | add
    layer: str  # scene | post
    channels: tuple[str, ...]  # iChannel0..: baked textures by name, or "scene" (post only)
    seed: int | None  # the ship generator's seed of mesh "ship"; u_seed
    segments: int  # sphere detail: stacks (slices are twice as many)
    time: float
    origin: str = ""  # "path:line" of its scene-file table


@dataclass(frozen=True)
class WorldState:
    time: float
    scene: SceneRef
    camera: CameraState
    sun: SunState
    music_start: float | None  # absolute time the music starts at; None until it does
    objects: dict[str, ObjectState]
