"""Planets: a noise-displaced, Phong-shaded UV sphere per planet, and Earth's cloud shell.

Parameters per planet material (`mars.*`, `earth.*`): relief = amplitude of the one
low-frequency Perlin sample (in planet radii) at relief_freq (per radius); detail = amplitude of
the first of three high-frequency samples at detail_freq, the next two at 2× and 4× the
frequency with 1/2 and 1/4 of the amplitude (fixed octave ratios); relief_seed picks the noise;
ambient/diffuse/specular/shininess are the Phong material (ka, kd, ks, n); atmosphere is the
colour of the light its atmosphere scatters (black: none). A planet's material is the one named
by its id, else by its texture, else Mars's. The cloud shell (`clouds.*`) is an undeformed
sphere clouds.height times the planet, alpha-blended, turning clouds.spin degrees per second on
top of the planet's rotation.
The atmosphere is a shell ATMOSPHERE_SHELL times the planet: the planet shader hazes the ground
under it, and the shell's back faces, added on top, glow where the view ray misses the planet.
"""

from __future__ import annotations

import moderngl
from pyglm import glm

from sandbox.core.params import ParamSpec, Registry
from sandbox.procgen.sphere import uv_sphere
from sandbox.render.camera import model_matrix
from sandbox.render.frame import Frame, Programs, TextureSource, set_uniforms
from sandbox.render.meshes import GpuMesh
from sandbox.timeline.state import PlanetState

STACKS, SLICES = 128, 256  # dense enough for the high-frequency relief to read
MATERIALS = ("mars", "earth")

_MATERIAL_DEFAULTS = {
    # relief, relief_freq, detail, detail_freq, seed, ka, kd, ks, shininess, atmosphere
    "mars": (0.02, 1.6, 0.005, 7.0, 11, 1.0, 1.0, 0.04, 8.0, (0.30, 0.16, 0.08)),
    "earth": (0.006, 1.6, 0.002, 7.0, 23, 1.0, 1.0, 0.35, 30.0, (0.30, 0.55, 1.00)),
}


def _material_params(name: str) -> list[ParamSpec]:
    relief, relief_freq, detail, detail_freq, seed, ka, kd, ks, n, atmosphere = _MATERIAL_DEFAULTS[
        name
    ]
    title = name.capitalize()
    return [
        ParamSpec(f"{name}.relief", "float", relief, 0.0, 0.2,
                  f"{title} relief (low-frequency amplitude)", uniform="u_relief"),
        ParamSpec(f"{name}.relief_freq", "float", relief_freq, 0.1, 8.0,
                  f"{title} relief frequency", uniform="u_relief_freq"),
        ParamSpec(f"{name}.detail", "float", detail, 0.0, 0.1,
                  f"{title} detail (high-frequency amplitude)", uniform="u_detail"),
        ParamSpec(f"{name}.detail_freq", "float", detail_freq, 1.0, 40.0,
                  f"{title} detail frequency (then ×2, ×4)", uniform="u_detail_freq"),
        ParamSpec(f"{name}.relief_seed", "int", seed, 0, 99999, f"{title} relief seed",
                  uniform="u_relief_seed"),
        ParamSpec(f"{name}.ambient", "float", ka, 0.0, 4.0, f"{title} ambient (ka)",
                  uniform="u_ambient"),
        ParamSpec(f"{name}.diffuse", "float", kd, 0.0, 4.0, f"{title} diffuse (kd)",
                  uniform="u_diffuse"),
        ParamSpec(f"{name}.specular", "float", ks, 0.0, 4.0, f"{title} specular (ks)",
                  uniform="u_specular"),
        ParamSpec(f"{name}.shininess", "float", n, 1.0, 256.0, f"{title} shininess (n)",
                  uniform="u_shininess"),
        ParamSpec(f"{name}.atmosphere", "color", atmosphere, 0.0, 1.0,
                  f"{title} atmosphere rim", uniform="u_atmosphere"),
    ]  # fmt: skip


CLOUD_PARAMS = [
    ParamSpec("clouds.opacity", "float", 0.85, 0.0, 1.0, "Cloud opacity"),
    ParamSpec("clouds.height", "float", 1.02, 1.0, 1.2, "Cloud shell scale"),
    ParamSpec("clouds.spin", "float", 1.5, -30.0, 30.0, "Cloud spin (degrees/s)"),
]
PLANET_PARAMS = [spec for name in MATERIALS for spec in _material_params(name)] + CLOUD_PARAMS
# Atmosphere shell radius and optical depth scale, in planet radii: a haze that is faint over
# the disc seen from space and thick along the ground towards the horizon.
ATMOSPHERE_SHELL = 1.04
ATMOSPHERE_DEPTH = 0.35
_ATMOSPHERE = {"u_shell": ATMOSPHERE_SHELL, "u_depth": ATMOSPHERE_DEPTH}
_ATMOSPHERE_SETS = {"u_center", "u_radius", "u_shell", "u_atmosphere"}
# Clouds are lit but not shiny.
_CLOUD_MATERIAL = {"u_ambient": 1.0, "u_diffuse": 1.0, "u_specular": 0.0, "u_shininess": 1.0}


def material_of(planet: PlanetState) -> str:
    """Which material group a planet reads: its id, else its texture name, else Mars."""
    return material_for(planet.id, planet.texture)


def material_for(object_id: str, texture: str | None) -> str:
    """The material group of the planet `object_id` with `texture` (material_of); the release
    writes its index into the planet's row, so the player carries no object ids."""
    for key in (object_id, texture):
        if key in MATERIALS:
            return key
    return MATERIALS[0]


class PlanetRenderer:
    """Draws every visible planet, then (separately, after opaque objects) their clouds."""

    def __init__(
        self, ctx: moderngl.Context, programs: Programs, registry: Registry, textures: TextureSource
    ):
        self.ctx = ctx
        self.programs = programs
        self.registry = registry
        self.textures = textures
        material = {s.uniform for s in PLANET_PARAMS if s.uniform} | {"u_texture", *_ATMOSPHERE}
        programs.add("planet", "planet", sets=material)
        programs.add("clouds", "planet", {"CLOUDS": "1"}, sets=material)
        programs.add("atmosphere", "atmosphere", sets=_ATMOSPHERE_SETS)
        self.sphere = GpuMesh(ctx, uv_sphere(STACKS, SLICES))
        self._uniforms = {
            name: [(s.uniform, s.id) for s in PLANET_PARAMS if s.group == name and s.uniform]
            for name in MATERIALS
        }

    def model(self, planet: PlanetState) -> glm.mat4:
        return model_matrix(planet.position, planet.rotation, planet.radius * planet.scale)

    def draw_planets(self, frame: Frame, planets: list[PlanetState], slot: str = "planet") -> int:
        """Opaque planets (blended while fading); returns the number of draw calls. `slot`:
        another program over the same vertices (the shadow map's "planet_caster")."""
        if not planets:
            return 0
        program, key, generation, _ = self.programs.use(slot)
        vao = self.sphere.vao(key, generation, program)
        set_uniforms(program, {**frame.uniforms, **_ATMOSPHERE, "u_texture": 0})
        values = self.registry.values
        for planet in planets:
            group = self._uniforms[material_of(planet)]
            uniforms = {uniform: values[param] for uniform, param in group}
            uniforms["u_model"] = self.model(planet).to_bytes()
            uniforms["u_opacity"] = min(planet.opacity, 1.0)
            set_uniforms(program, uniforms)
            self.textures.get(planet.texture).use(0)
            self.programs.drawing(key, vao)
            vao.render()
        return len(planets)

    def draw_clouds(self, frame: Frame, planets: list[PlanetState]) -> int:
        """Cloud shells of the planets that have them, alpha-blended, no depth writes."""
        cloudy = [p for p in planets if p.clouds]
        opacity = float(self.registry.values["clouds.opacity"])
        if not cloudy or opacity <= 0.0:
            return 0
        program, key, generation, _ = self.programs.use("clouds")
        vao = self.sphere.vao(key, generation, program)
        set_uniforms(program, {**frame.uniforms, **_CLOUD_MATERIAL, "u_texture": 0})
        height = float(self.registry.values["clouds.height"])
        spin = float(self.registry.values["clouds.spin"]) * frame.time
        self.textures.get("clouds").use(0)
        for planet in cloudy:
            model = self.model(planet)
            model = glm.rotate(model, glm.radians(spin), glm.vec3(0, 1, 0))
            model = glm.scale(model, glm.vec3(height))
            set_uniforms(
                program,
                {"u_model": model.to_bytes(), "u_opacity": opacity * min(planet.opacity, 1.0)},
            )
            self.programs.drawing(key, vao)
            vao.render()
        return len(cloudy)

    def draw_atmospheres(self, frame: Frame, planets: list[PlanetState]) -> int:
        """The glowing shells of planets with an atmosphere colour: back faces, added on top.

        The caller sets additive blending, depth test and no depth writes.
        """
        values = self.registry.values
        lit = [p for p in planets if max(values[f"{material_of(p)}.atmosphere"]) > 0.0]
        if not lit:
            return 0
        program, key, generation, _ = self.programs.use("atmosphere")
        vao = self.sphere.vao(key, generation, program)
        set_uniforms(program, {**frame.uniforms, "u_depth": ATMOSPHERE_DEPTH})
        self.ctx.cull_face = "front"  # the far side of the shell: seen from inside and out
        for planet in lit:
            radius = planet.radius * planet.scale
            model = glm.scale(self.model(planet), glm.vec3(ATMOSPHERE_SHELL))
            set_uniforms(
                program,
                {
                    "u_model": model.to_bytes(),
                    "u_center": tuple(planet.position),
                    "u_radius": radius,
                    "u_shell": radius * ATMOSPHERE_SHELL,
                    "u_atmosphere": tuple(values[f"{material_of(planet)}.atmosphere"]),
                    "u_opacity": min(planet.opacity, 1.0),
                },
            )
            self.programs.drawing(key, vao)
            vao.render()
        self.ctx.cull_face = "back"
        return len(lit)

    def release(self) -> None:
        self.sphere.release()
