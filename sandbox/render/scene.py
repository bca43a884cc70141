"""The scene renderer: a WorldState in, a frame in the bound framebuffer out.

Before the frame: the sun's shadow map (planets and ships seen from the sun, depth only:
sandbox/render/shadows.py). Draw order: skydome (far plane, no depth) → sun (additive,
depth-tested, no depth writes) → planets (opaque, Phong, shadowed) → ships (instanced,
shadowed) → cloud shells (alpha-blended, no depth writes) → atmosphere shells (additive, no
depth writes) → particles (additive, depth-tested, no depth writes: sandbox/render/particles.py)
→ lens flare (additive, no depth test, dimmed by the scene's depth around the sun:
sandbox/render/flare.py).
Everything drawn is a function of the WorldState and the registry's values: the same world
gives the same pixels. Each step is a section of the renderer's `timer` (shadows, sky, sun,
planets, ships, clouds, atmosphere, particles, flare), for the stats' per-pass times.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import moderngl
from pyglm import glm

from sandbox.audio.midi import Song
from sandbox.audio.music_clock import MUSIC_PARAMS, MusicClock, MusicValues
from sandbox.core.errors import Problem
from sandbox.core.params import SANDBOX_OWNER, ParamSpec, Registry
from sandbox.core.project import Project
from sandbox.gl.timings import FrameTimer
from sandbox.procgen.ships import SHIP_PARAMS
from sandbox.render.camera import projection_matrix, view_matrix
from sandbox.render.flare import FLARE_PARAMS, FlareRenderer
from sandbox.render.fleets import FleetRenderer
from sandbox.render.frame import FAR, NEAR, Frame, Programs, TextureMap, TextureSource
from sandbox.render.particles import PARTICLE_PARAMS, ParticleRenderer
from sandbox.render.planets import PLANET_PARAMS, PlanetRenderer
from sandbox.render.post import PostChain
from sandbox.render.shader_objects import ShaderObjectRenderer
from sandbox.render.shadows import SHADOW_PARAMS, ShadowRenderer
from sandbox.render.sky import SKY_PARAMS, SkyRenderer
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.state import (
    CameraState,
    FleetState,
    PlanetState,
    ShaderState,
    SkydomeState,
    WorldState,
)

LIGHT_PARAMS = [
    ParamSpec("light.color", "color", (1.0, 0.96, 0.9), 0.0, 1.0, "Sunlight colour"),
    ParamSpec("light.intensity", "float", 1.1, 0.0, 8.0, "Sunlight intensity"),
    ParamSpec("light.ambient", "color", (0.05, 0.05, 0.06), 0.0, 1.0, "Ambient light"),
]


@dataclass
class RenderStats:
    """What the last frame drew."""

    draw_calls: int = 0
    instances: int = 0  # ships
    triangles: int = 0  # ship triangles (planets: a fixed 2 × 128 × 256 each)


class SceneRenderer:
    """Draws planets, clouds, fleets, skydome and sun from a WorldState."""

    def __init__(
        self,
        ctx: moderngl.Context,
        project: Project,
        registry: Registry,
        textures: TextureMap | Callable[[], TextureMap],
        timer: FrameTimer | None = None,
    ):
        self.ctx = ctx
        self.timer = timer or FrameTimer()
        self.project = project
        self.registry = registry
        registry.claim(SANDBOX_OWNER, self.param_specs())
        self.programs = Programs(ctx, project.root, registry)
        self.textures = TextureSource(ctx, textures)
        self.sky = SkyRenderer(ctx, self.programs, registry, self.textures)
        self.planets = PlanetRenderer(ctx, self.programs, registry, self.textures)
        self.fleets = FleetRenderer(ctx, self.programs, registry)
        self.particles = ParticleRenderer(ctx, self.programs, registry, self.textures)
        self.flare = FlareRenderer(ctx, self.programs, registry)
        self.shadows = ShadowRenderer(ctx, self.programs, registry)
        self.shaders = ShaderObjectRenderer(ctx, self.programs, self.textures, self.fleets,
                                            project.root)  # fmt: skip
        self.post = PostChain(ctx, self.programs, self.shaders)
        self.song: Song | None = None
        self._music: MusicClock | None = None
        self.draw_calls = 0
        self.stats = RenderStats()

    @staticmethod
    def param_specs() -> list[ParamSpec]:
        """Every parameter the renderer reads: the ship generator's plus its own."""
        return [
            *SHIP_PARAMS, *PLANET_PARAMS, *SKY_PARAMS, *LIGHT_PARAMS, *PARTICLE_PARAMS,
            *FLARE_PARAMS, *SHADOW_PARAMS, *MUSIC_PARAMS,
        ]  # fmt: skip

    def sync_objects(self, timeline: Timeline, texture_names: Iterable[str]) -> bool:
        """Program slots for the shader objects of `timeline` (see ShaderObjectRenderer)."""
        decls = [decl for scene in timeline.scenes for decl in scene.objects]
        return self.shaders.sync(decls, texture_names)

    def music_at(self, t: float) -> MusicValues:
        """The music uniforms at t (zero without a song)."""
        decay = float(self.registry.values["music.envelope_decay"])
        if self._music is None or (self._music.song, self._music.decay) != (self.song, decay):
            self._music = MusicClock(self.song, decay)
        return self._music.at(t)

    def reload_all(self) -> None:
        """Compile every program slot (a failing one keeps its last good program)."""
        self.programs.reload_all()

    def files_changed(self, paths: set[Path]) -> bool:
        """Rebuild the slots that read any of `paths`; True if any was rebuilt (or tried)."""
        return self.programs.files_changed(paths)

    def problems(self) -> list[Problem]:
        return self.shaders.problems() + self.programs.problems() + self.fleets.problems

    def warnings(self) -> list[Problem]:
        return self.programs.warnings()

    def frame(self, world: WorldState, size: tuple[int, int], camera: CameraState | None) -> Frame:
        """Matrices and light of one frame."""
        cam = camera or world.camera
        values = self.registry.values
        intensity = float(values["light.intensity"])
        return Frame(
            view=view_matrix(cam.position, cam.target, cam.up),
            proj=projection_matrix(cam.fov, size[0] / max(size[1], 1), NEAR, FAR),
            camera_pos=tuple(cam.position),
            light_dir=tuple(glm.normalize(glm.vec3(*world.sun.direction))),
            light_color=tuple(c * intensity for c in values["light.color"]),
            ambient_light=tuple(values["light.ambient"]),
            time=world.time,
            resolution=size,
            music=self.music_at(world.time),
        )

    def render(
        self, world: WorldState, size: tuple[int, int], camera: CameraState | None = None
    ) -> RenderStats:
        """Clear and draw `world` into the bound framebuffer (viewport = size)."""
        ctx = self.ctx
        self.programs.start_frame()  # a save's next stale program, one a frame
        frame = self.frame(world, size, camera)
        visible = [o for o in world.objects.values() if o.visible]
        domes = [o for o in visible if isinstance(o, SkydomeState)]
        planets = [o for o in visible if isinstance(o, PlanetState)]
        fleets = [o for o in visible if isinstance(o, FleetState)]
        shaders = [o for o in visible if isinstance(o, ShaderState) and o.layer == "scene"]
        backgrounds = [o for o in shaders if _group(o) == "background"]
        solids = [o for o in shaders if _group(o) == "opaque"]
        blended = [o for o in shaders if _group(o) == "blended"]
        passes = [o for o in world.objects.values() if isinstance(o, ShaderState)
                  and o.layer == "post" and o.visible]  # fmt: skip
        out = ctx.fbo or ctx.detect_framebuffer()
        fbo = self.post.begin(size) if passes else out
        receivers = [name for name in self.shaders.slots if name in self.programs.slots]
        with self.timer.section("shadows"):  # the sun's depth map first: render/shadows.py
            self.shadows.render(
                frame, fbo, self.programs,
                lambda caster: self.planets.draw_planets(caster, planets, "planet_caster"),
                lambda caster: self.fleets.draw(caster, fleets, world.objects, "ship_caster")
                + self.shaders.draw(caster, solids, caster=True),
                receivers,
            )  # fmt: skip
        ctx.viewport = (0, 0, *size)
        fbo.depth_mask = True  # glClear honours the depth mask
        ctx.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        calls = 0
        timed = self.timer.section

        ctx.enable_only(moderngl.NOTHING)
        fbo.depth_mask = False
        with timed("sky"):
            for dome in domes:
                calls += self.sky.draw_dome(frame, dome)
            calls += self.shaders.draw(frame, backgrounds)
            ctx.enable_only(moderngl.NOTHING)

        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        with timed("sun"):
            calls += self.sky.draw_sun(frame, world.sun)

        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        fbo.depth_mask = True
        with timed("planets"):
            calls += self.planets.draw_planets(frame, planets)
        with timed("ships"):
            calls += self.fleets.draw(frame, fleets, world.objects)
        with timed("objects"):  # opaque shader objects: sandbox/render/shader_objects.py
            calls += self.shaders.draw(frame, solids)
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        fbo.depth_mask = True

        fbo.depth_mask = False
        with timed("clouds"):
            calls += self.planets.draw_clouds(frame, planets)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        with timed("atmosphere"):
            calls += self.planets.draw_atmospheres(frame, planets)
        with timed("particles"):  # still additive, depth-tested, no depth writes
            calls += self.particles.draw(frame, fleets, world.objects)
        with timed("blended"):  # alpha and additive shader objects, in scene-file order
            calls += self.shaders.draw(frame, blended)
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        fbo.depth_mask = False
        with timed("flare"):  # additive, over everything: sandbox/render/flare.py
            calls += self.flare.draw(frame, world.sun, fbo, size)
        fbo.depth_mask = True
        if passes:
            with timed("post"):  # sandbox/render/post.py: the last pass writes `out`
                calls += self.post.finish(frame, passes, out)
        ctx.enable_only(moderngl.DEPTH_TEST)

        self.draw_calls = calls
        self.stats = RenderStats(calls, self.fleets.instances, self.fleets.triangles)
        return self.stats

    def release(self) -> None:
        parts = (self.sky, self.planets, self.fleets, self.particles, self.flare, self.shadows,
                 self.shaders, self.post)  # fmt: skip
        parts += (self.programs, self.textures)
        for part in parts:
            part.release()


def _group(obj: ShaderState) -> str:
    """Where a scene-layer shader object is drawn: "background" (fullscreen and opaque: after
    the skydome), "opaque" (with the planets and ships, depth written) or "blended" (alpha or
    add: after the atmospheres and particles, before the flare)."""
    if obj.blend != "opaque":
        return "blended"
    return "background" if obj.mesh == "fullscreen" else "opaque"
