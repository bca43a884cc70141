"""Stateless GPU particles: engine exhaust, lift-off dust, missiles and the planet explosion.

Nothing is integrated from frame to frame: `shaders/objects/particles.vert` computes where
particle i of a ship or planet is and what colour it has from the time and that instance's
data, so scrubbing to t draws what playing up to t draws. Each kind is one instanced draw call
whatever the number of ships (instances = ships or exploding planets, six vertices per
particle, no vertex buffer), added on top of the finished scene (ONE, ONE), depth-tested
against it without writing depth.

Per instance (INSTANCE_FLOATS): the model matrix (16, column-major), then (colour variation,
opacity, launch arc, launch or explosion progress), the planet a ship lifts off (centre,
resting radius; radius 0 when flying) and its missiles' target. A kind whose count or
intensity is 0 is not drawn at all.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import moderngl
import numpy as np

from sandbox.core.params import ParamSpec, Registry
from sandbox.render.camera import model_matrix
from sandbox.render.fleets import instance_data
from sandbox.render.frame import Frame, Programs, TextureSource, set_uniforms
from sandbox.render.meshes import GrowingBuffer
from sandbox.timeline.state import FleetState, ObjectState, PlanetState

INSTANCE_FLOATS = 27
INSTANCE_LAYOUT = ("16f 4f 4f 3f/i", "in_model", "in_ship", "in_ground", "in_target")
VERTICES_PER_PARTICLE = 6
FLASH_PARTICLES = 2  # the flash and the glow


@dataclass(frozen=True)
class Kind:
    """One kind of particle: its shader index, what it belongs to, its defaults."""

    name: str
    index: int  # u_kind
    of: str  # "ships" or "planets"
    count: int | None  # particles per instance (None: fixed, FLASH_PARTICLES)
    lifetime: float
    speed: float
    spread: float
    size: tuple[float, float]
    colors: tuple[tuple[float, float, float], ...]
    intensity: float


KINDS = (
    Kind("exhaust", 0, "ships", 24, 0.6, 5.0, 0.8, (0.55, 0.15),
         ((1.0, 0.85, 0.55), (1.0, 0.35, 0.1), (0.25, 0.05, 0.12)), 0.5),
    Kind("dust", 1, "ships", 64, 1.6, 2.5, 1.0, (1.0, 3.5),
         ((0.75, 0.5, 0.32), (0.45, 0.26, 0.15), (0.12, 0.06, 0.04)), 0.5),
    Kind("missiles", 2, "ships", 40, 0.35, 0.0, 0.25, (0.22, 0.08),
         ((1.0, 0.95, 0.8), (1.0, 0.5, 0.2), (0.35, 0.1, 0.3)), 1.2),
    Kind("debris", 3, "planets", 5000, 0.85, 8.0, 0.4, (0.05, 0.025),
         ((1.0, 0.75, 0.4), (0.9, 0.28, 0.05), (0.25, 0.04, 0.02)), 0.45),
    Kind("shockwave", 4, "planets", 3000, 0.5, 4.5, 0.12, (0.04, 0.1),
         ((0.8, 0.9, 1.0), (0.4, 0.55, 1.0), (0.3, 0.1, 0.5)), 0.3),
    Kind("flash", 5, "planets", None, 0.12, 0.0, 0.0, (1.5, 6.0),
         ((1.0, 0.97, 0.9), (1.0, 0.45, 0.12), (0.3, 0.05, 0.03)), 1.5),
)  # fmt: skip
COLOR_NAMES = ("color_birth", "color_mid", "color_death")


def kind_params(kind: Kind) -> list[ParamSpec]:
    """The panel's knobs of one kind, ids `<kind>.<knob>`."""
    k = kind.name
    specs = []
    if kind.count is not None:
        specs.append(ParamSpec(f"{k}.count", "int", kind.count, 0, 20000, "Particles each"))
    specs += [
        ParamSpec(f"{k}.lifetime", "float", kind.lifetime, 0.01, 10.0, "Lifetime"),
        ParamSpec(f"{k}.speed", "float", kind.speed, 0.0, 40.0, "Speed"),
        ParamSpec(f"{k}.spread", "float", kind.spread, 0.0, 10.0, "Spread"),
        ParamSpec(f"{k}.size_birth", "float", kind.size[0], 0.0, 20.0, "Size at birth"),
        ParamSpec(f"{k}.size_death", "float", kind.size[1], 0.0, 20.0, "Size at death"),
    ]
    for name, colour in zip(COLOR_NAMES, kind.colors, strict=True):
        label = f"Colour at {name.split('_')[1]}"
        specs.append(ParamSpec(f"{k}.{name}", "color", colour, 0.0, 1.0, label))
    specs.append(ParamSpec(f"{k}.intensity", "float", kind.intensity, 0.0, 20.0, "Intensity"))
    return specs


PARTICLE_PARAMS = [spec for kind in KINDS for spec in kind_params(kind)]


def ship_instances(fleets: list[FleetState], objects: Mapping[str, ObjectState]) -> np.ndarray:
    """(ships, INSTANCE_FLOATS) float32 of every ship of `fleets`, in fleet then ship order."""
    parts = []
    for fleet in fleets:
        if fleet.count <= 0 or not fleet.seeds:
            continue
        ships = instance_data(fleet, objects)
        data = np.zeros((fleet.count, INSTANCE_FLOATS), dtype=np.float32)
        data[:, :18] = ships
        data[:, 18] = fleet.launch.arc
        data[:, 19] = fleet.launch.progress
        planet = objects.get(fleet.lift.planet) if fleet.lift.planet else None
        if isinstance(planet, PlanetState):
            # The radius ships rest at (formations._lifted): above the ground by half a ship.
            data[:, 20:23] = planet.position
            data[:, 23] = planet.radius * planet.scale + 0.5 * fleet.scale
        data[:, 24:27] = fleet.launch.target
        parts.append(data)
    if not parts:
        return np.zeros((0, INSTANCE_FLOATS), dtype=np.float32)
    return np.concatenate(parts) if len(parts) > 1 else parts[0]


def exploding(objects: Mapping[str, ObjectState]) -> list[PlanetState]:
    """Planets whose explosion is under way (faded out or not), in scene order."""
    return [o for o in objects.values() if isinstance(o, PlanetState) and 0 < o.explosion < 1]


def planet_instances(planets: list[PlanetState]) -> np.ndarray:
    """(planets, INSTANCE_FLOATS) float32: model matrix, full opacity, explosion progress."""
    data = np.zeros((len(planets), INSTANCE_FLOATS), dtype=np.float32)
    for row, planet in zip(data, planets, strict=True):
        scale = planet.radius * planet.scale  # as the planet renderer's model
        model = model_matrix(planet.position, planet.rotation, scale)
        row[:16] = np.frombuffer(model.to_bytes(), dtype=np.float32)
        row[17] = 1.0
        row[19] = planet.explosion
    return data


class ParticleRenderer:
    """Draws every particle kind of one frame: one draw call per kind that has instances."""

    def __init__(
        self, ctx: moderngl.Context, programs: Programs, registry: Registry, textures: TextureSource
    ):
        self.ctx = ctx
        self.programs = programs
        self.registry = registry
        self.textures = textures
        sets = {"u_kind", "u_lifetime", "u_speed", "u_spread", "u_size", "u_intensity",
                "u_texture", *(f"u_{name}" for name in COLOR_NAMES)}  # fmt: skip
        programs.add("particles", "particles", sets=sets)
        self._buffers = {"ships": GrowingBuffer(ctx), "planets": GrowingBuffer(ctx)}
        self._vaos: dict[str, tuple[int, moderngl.VertexArray]] = {}
        self.particles = 0  # particles and draw calls of the last frame (stats, tests)
        self.calls = 0

    def _vao(self, of: str, generation: int, program: moderngl.Program) -> moderngl.VertexArray:
        cached = self._vaos.get(of)
        if cached is not None and cached[0] == generation:
            return cached[1]
        if cached is not None:
            cached[1].release()
        binding = (self._buffers[of].buffer, *INSTANCE_LAYOUT)
        vao = self.ctx.vertex_array(program, [binding], skip_errors=True)
        self._vaos[of] = (generation, vao)
        return vao

    def kind_uniforms(self, kind: Kind) -> dict:
        values = self.registry.values
        k = kind.name
        uniforms = {
            "u_kind": kind.index,
            "u_lifetime": float(values[f"{k}.lifetime"]),
            "u_speed": float(values[f"{k}.speed"]),
            "u_spread": float(values[f"{k}.spread"]),
            "u_size": (float(values[f"{k}.size_birth"]), float(values[f"{k}.size_death"])),
            "u_intensity": float(values[f"{k}.intensity"]),
        }
        for name in COLOR_NAMES:
            uniforms[f"u_{name}"] = tuple(values[f"{k}.{name}"])
        return uniforms

    def count(self, kind: Kind) -> int:
        if kind.count is None:
            return FLASH_PARTICLES
        return int(self.registry.values[f"{kind.name}.count"])

    def draw(
        self, frame: Frame, fleets: list[FleetState], objects: Mapping[str, ObjectState]
    ) -> int:
        """Exhaust and dust of `fleets` (visible ones), their missiles, and the explosions of
        any planet of `objects`; returns the number of draw calls."""
        self.particles = self.calls = 0
        program, _, generation, is_error = self.programs.use("particles")
        if is_error:
            return 0  # the slot's error is in the panel; a stand-in would hide the scene
        blasts = exploding(objects)
        instances = {"ships": ship_instances(fleets, objects), "planets": planet_instances(blasts)}
        launching = any(0 < f.launch.progress < 1 for f in fleets)
        landed = any(f.lift.planet is not None for f in fleets)
        wanted = {"exhaust": True, "dust": landed, "missiles": launching}
        set_uniforms(program, {**frame.uniforms, "u_time": frame.time, "u_texture": 0})
        written: set[str] = set()
        calls = 0
        for kind in KINDS:
            data = instances[kind.of]
            count = self.count(kind)
            if not len(data) or count <= 0 or not wanted.get(kind.name, True):
                continue
            if float(self.registry.values[f"{kind.name}.intensity"]) <= 0.0:
                continue
            if kind.of not in written:
                self._buffers[kind.of].write(data)
                written.add(kind.of)
            set_uniforms(program, {**self.kind_uniforms(kind), "u_count": count})
            if kind.name == "debris":  # one draw: every planet's debris has the first one's
                self.textures.get(blasts[0].texture).use(0)
            vao = self._vao(kind.of, generation, program)
            vao.render(moderngl.TRIANGLES, vertices=VERTICES_PER_PARTICLE * count,
                       instances=len(data))  # fmt: skip
            self.particles += count * len(data)
            calls += 1
        self.calls = calls
        return calls

    def release(self) -> None:
        for _, vao in self._vaos.values():
            vao.release()
        for buffer in self._buffers.values():
            buffer.release()
