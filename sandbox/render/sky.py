"""The skydome (stars and Milky Way) and the sun billboard.

The dome is a sphere around the camera drawn first at the far plane with no depth test or
writes: the camera never leaves it and nothing is ever clipped by it. It samples the `sky`
texture by direction. The sun is a camera-facing quad at SUN_DISTANCE towards
`world.sun.direction` from the camera (at "infinity", like the stars, so it does not drift
against them), as wide as the sun's size seen from its distance times `sun.billboard_size`,
added on top with the sun texture's alpha; depth-tested, so planets in front hide it.
"""

from __future__ import annotations

import moderngl
from pyglm import glm

from sandbox.core.params import ParamSpec, Registry
from sandbox.procgen.mesh import unit_quad
from sandbox.procgen.sphere import skydome
from sandbox.render.camera import model_matrix
from sandbox.render.frame import SUN_DISTANCE, Frame, Programs, TextureSource, set_uniforms
from sandbox.render.meshes import GpuMesh
from sandbox.timeline.state import SkydomeState, SunState

SKY_PARAMS = [
    ParamSpec("sun.billboard_size", "float", 2.5, 0.05, 10.0, "Sun billboard size"),
    ParamSpec("sun.intensity", "float", 1.5, 0.0, 8.0, "Sun brightness"),
]


def sun_placement(sun: SunState, camera_pos: tuple[float, float, float], size_factor: float):
    """(centre, half-width) of the sun quad: same apparent size, moved out to SUN_DISTANCE."""
    direction = glm.normalize(glm.vec3(*sun.direction))
    centre = glm.vec3(*camera_pos) + direction * SUN_DISTANCE
    half = SUN_DISTANCE * sun.size * size_factor / max(sun.distance, 1e-3)
    return tuple(centre), float(half)


class SkyRenderer:
    """Draws the dome and the sun."""

    def __init__(
        self, ctx: moderngl.Context, programs: Programs, registry: Registry, textures: TextureSource
    ):
        self.ctx = ctx
        self.programs = programs
        self.registry = registry
        self.textures = textures
        programs.add("sky", "sky", sets={"u_texture"})
        programs.add("sun", "sun", sets={"u_center", "u_size", "u_intensity", "u_texture"})
        # Sampled by direction, so a coarse sphere is enough: it only has to cover the view.
        self.dome = GpuMesh(ctx, skydome(16, 32, 1.0), ("positions",))
        self.quad = GpuMesh(ctx, unit_quad(), ("positions",))

    def draw_dome(self, frame: Frame, dome: SkydomeState) -> int:
        program, key, generation, _ = self.programs.use("sky")
        set_uniforms(
            program,
            {
                **frame.uniforms,
                "u_model": model_matrix((0, 0, 0), dome.rotation).to_bytes(),
                "u_opacity": min(dome.opacity, 1.0),
                "u_texture": 0,
            },
        )
        self.textures.get("sky").use(0)
        vao = self.dome.vao(key, generation, program)
        self.programs.drawing(key, vao)
        vao.render()
        return 1

    def draw_sun(self, frame: Frame, sun: SunState) -> int:
        if sun.opacity <= 0.0 or sun.size <= 0.0:
            return 0
        program, key, generation, _ = self.programs.use("sun")
        factor = float(self.registry.values["sun.billboard_size"])
        centre, half = sun_placement(sun, frame.camera_pos, factor)
        set_uniforms(
            program,
            {
                **frame.uniforms,
                # The magenta stand-in reads u_model: put it where the sun would be.
                "u_model": model_matrix(centre, (0, 0, 0), half).to_bytes(),
                "u_center": centre,
                "u_size": half,
                "u_opacity": min(sun.opacity, 1.0),
                "u_intensity": float(self.registry.values["sun.intensity"]),
                "u_texture": 0,
            },
        )
        self.textures.get("sun").use(0)
        vao = self.quad.vao(key, generation, program)
        self.programs.drawing(key, vao)
        vao.render()
        return 1

    def release(self) -> None:
        self.dome.release()
        self.quad.release()
