"""Shader objects in the scene (timeline/kinds/shader.py): a person's program on a standard mesh.

Each distinct (program, vertex shader) of the timeline's shader objects is a program slot:
`shaders/<program>.frag`, and `shaders/<program>.vert` when there is one, else the mesh's
default (`lib/fullscreen.vert` for fullscreen, `lib/points.vert` for points, `lib/object.vert`
otherwise). A Shadertoy-style fragment shader is wrapped (sandbox/gl/shadertoy.py). Opaque
objects on a solid mesh also get a shadow-caster slot (SHADOW_CASTER defined), drawn into the
sun's depth map with the planets and ships.

Meshes, with their fixed attribute names: fullscreen (`in_position` vec2 over [-1, 1]²),
quad (`in_position`, `in_normal`, `in_uv` over [-1, 1]² facing +z), sphere (a UV sphere of
radius 1, `segments` stacks and twice as many slices), ship (the generated ship of `seed`:
`in_position`, `in_normal`, `in_part`), points (`count` vertices and no attributes:
gl_VertexID). `count` instances are drawn (gl_InstanceID), except for points.

Every program gets the standard uniforms (Frame.uniforms: u_view, u_proj, u_camera_pos,
u_light_dir, u_light_color, u_ambient_light, u_time, u_resolution, u_beat, u_bar,
u_channel[16], u_near, u_far) and u_model (position, rotation, scale), u_opacity, u_count,
u_seed, the shadow map's uniforms (lib/shadow.glsl), Shadertoy's inputs, and its samplers:
`u_tex_<name>` the baked texture <name>, `iChannel0..3` the object's `channels`.

GL state by blend mode: opaque draws with depth writes, alpha-blended while it fades;
alpha blends (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) and add adds (ONE, ONE), both depth-tested
without depth writes. A fullscreen object is drawn without depth test; sphere and ship cull
back faces. The scene renderer decides where each group goes in the draw order.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from sandbox.core.errors import Problem
from sandbox.gl.shadertoy import FRAME_RATE, SAMPLE_RATE, expand_stage
from sandbox.gl.textures import fullscreen_quad
from sandbox.procgen.mesh import unit_quad
from sandbox.procgen.sphere import uv_sphere
from sandbox.render.camera import model_matrix
from sandbox.render.fleets import FleetRenderer
from sandbox.render.frame import Frame, Programs, TextureSource, set_uniforms
from sandbox.render.meshes import GpuMesh
from sandbox.timeline.kinds.shader import SCENE_CHANNEL, slot_name
from sandbox.timeline.model import ObjectDecl
from sandbox.timeline.state import ShaderState

GL_SAMPLER_2D = 0x8B5E
FIRST_TEXTURE_UNIT = 8  # after the depth copy (5, flare.py) and the shadow maps (6, 7: shadows.py)
TEXTURE_PREFIX = "u_tex_"
DEFAULT_VERTEX = {"fullscreen": "lib/fullscreen.vert", "points": "lib/points.vert"}
OBJECT_VERTEX = "lib/object.vert"
SOLID_MESHES = ("quad", "sphere", "ship")  # what casts a shadow
CASTER = ":caster"
# What the draw code writes besides the standard uniforms (a @param on them is refused).
SETS = frozenset({"u_model", "u_opacity", "u_count", "u_seed", "u_scene", "u_depth"})


@dataclass(frozen=True)
class ProgramFiles:
    """The files of one shader-object slot."""

    vertex: Path
    fragment: Path


class ShaderObjectRenderer:
    """The slots, meshes and draws of every shader object of the timeline."""

    def __init__(
        self,
        ctx: moderngl.Context,
        programs: Programs,
        textures: TextureSource,
        fleets: FleetRenderer,
        root: Path,
    ):
        self.ctx = ctx
        self.programs = programs
        self.textures = textures
        self.fleets = fleets
        self.shaders = root / "shaders"
        self._files: dict[str, ProgramFiles] = {}  # slot → files
        self._casters: set[str] = set()  # slots that have a caster slot
        self._problems: list[Problem] = []
        self._fullscreen = fullscreen_quad(ctx)
        self._quad = GpuMesh(ctx, unit_quad())
        self._spheres: dict[int, GpuMesh] = {}
        self._vaos: dict[tuple, tuple[int, moderngl.VertexArray]] = {}
        self.calls = 0

    # -- slots ----------------------------------------------------------------------------
    def slot_for(self, decl: ObjectDecl | ShaderState) -> str:
        """The program slot that draws a shader object."""
        program, mesh = self._program_and_mesh(decl)
        own = (self.shaders / f"{program}.vert").is_file()
        return slot_name(program, None if own else mesh_vertex(mesh))

    def sync(self, decls: Iterable[ObjectDecl], texture_names: Iterable[str]) -> bool:
        """Make slots for every shader object of `decls` (the timeline's), drop the others;
        True when a slot was added or removed. `texture_names`: the bake passes, which the
        objects' channels may name."""
        known = set(texture_names)
        wanted: dict[str, tuple[ProgramFiles, bool]] = {}
        self._problems = []
        for decl in decls:
            if decl.type != "shader":
                continue
            program, mesh = self._program_and_mesh(decl)
            fragment = self.shaders / f"{program}.frag"
            if not fragment.is_file():
                path, _, line = decl.origin.rpartition(":")
                self._problems.append(Problem(path, int(line) if line.isdigit() else 0,
                                              f"program {program}: no file "
                                              f"shaders/{program}.frag"))  # fmt: skip
            own = self.shaders / f"{program}.vert"
            vertex = own if own.is_file() else self.shaders / mesh_vertex_file(mesh)
            name = self.slot_for(decl)
            casts = decl.props["blend"] == "opaque" and mesh in SOLID_MESHES
            files = ProgramFiles(vertex, fragment)
            if name in wanted:
                casts = casts or wanted[name][1]
            wanted[name] = (files, casts)
            self._check_channels(decl, known)
        changed = False
        for name in set(self._files) - set(wanted):
            self._remove(name)
            changed = True
        for name, (files, casts) in wanted.items():
            if self._files.get(name) != files:
                self._remove(name)
                self.programs.add_files(name, files.vertex, files.fragment, sets=SETS,
                                        expander=expand_stage)  # fmt: skip
                self._files[name] = files
                self.programs.reload(name)
                changed = True
            if casts and name not in self._casters:
                caster = name + CASTER
                self.programs.add_files(caster, files.vertex, files.fragment,
                                        {"SHADOW_CASTER": "1"}, SETS, expand_stage)  # fmt: skip
                self.programs.reload(caster)
                self._casters.add(name)
                changed = True
        return changed

    def _remove(self, name: str) -> None:
        if name in self._files:
            self.programs.remove(name)
            del self._files[name]
        if name in self._casters:
            self.programs.remove(name + CASTER)
            self._casters.discard(name)

    def _program_and_mesh(self, decl: ObjectDecl | ShaderState) -> tuple[str, str]:
        if isinstance(decl, ShaderState):
            return decl.program, decl.mesh
        return decl.props["program"], decl.props["mesh"]

    def _check_channels(self, decl: ObjectDecl, known: set[str]) -> None:
        for name in decl.props["channels"]:
            if name != SCENE_CHANNEL and name not in known:
                path, _, line = decl.origin.rpartition(":")
                self._problems.append(Problem(path, int(line) if line.isdigit() else 0,
                                              f"channels: no baked texture {name!r} "
                                              "(shaders/textures/<name>.glsl)"))  # fmt: skip

    def problems(self) -> list[Problem]:
        return list(self._problems)

    @property
    def slots(self) -> dict[str, ProgramFiles]:
        return dict(self._files)

    # -- drawing --------------------------------------------------------------------------
    def draw(self, frame: Frame, objects: Iterable[ShaderState], caster: bool = False) -> int:
        """Draw `objects` in order (their GL state set by blend mode and mesh); `caster`: into
        the shadow map, with the caster slots of those that cast. Returns the draw calls."""
        calls = 0
        for obj in objects:
            name = self.slot_for(obj)
            if caster:
                if name not in self._casters:
                    continue
                name += CASTER
            if name not in self.programs.slots:
                continue  # its scene was saved, the slot follows at the next sync
            program, key, generation, is_error = self.programs.use(name)
            if is_error and obj.mesh in ("fullscreen", "points"):
                continue  # the stand-in reads a vec3 mesh: the error is in the console
            if not caster:
                self._state(obj)
            set_uniforms(program, self.uniforms(frame, obj))
            self.bind_samplers(program, obj.channels, frame)
            self._render(obj, key, generation, program)
            calls += 1
        self.calls = calls
        return calls

    @staticmethod
    def uniforms(frame: Frame, obj: ShaderState) -> dict:
        """The uniforms of one object's draw (besides its samplers and @param values)."""
        width, height = frame.resolution
        return {
            **frame.uniforms,
            "u_model": model_matrix(obj.position, obj.rotation, obj.scale).to_bytes(),
            "u_opacity": min(obj.opacity, 1.0),
            "u_count": obj.count,
            "u_seed": obj.seed or 0,
            "iResolution": (float(width), float(height), 1.0),
            "iTime": frame.time,
            "iTimeDelta": 1.0 / FRAME_RATE,
            "iFrame": math.floor(frame.time * FRAME_RATE),
            "iMouse": (0.0, 0.0, 0.0, 0.0),
            "iDate": (0.0, 0.0, 0.0, 0.0),
            "iSampleRate": SAMPLE_RATE,
        }

    def bind_samplers(
        self,
        program: moderngl.Program,
        channels: tuple[str, ...],
        frame: Frame,
        extra: Mapping[str, moderngl.Texture] | None = None,
    ) -> None:
        """Bind every sampler2D the program reads: `extra` by name (a post pass's u_scene and
        u_depth, and "scene" among its channels), u_tex_<name>, iChannel0..3; units from
        FIRST_TEXTURE_UNIT in name order."""
        extra = extra or {}
        resolutions = np.zeros((4, 3), dtype=np.float32)
        unit = FIRST_TEXTURE_UNIT
        for name in sorted(program):
            member = program[name]
            if not isinstance(member, moderngl.Uniform) or member.gl_type != GL_SAMPLER_2D:
                continue
            texture = self._sampler_texture(name, channels, extra)
            if texture is None:
                continue
            if name.startswith("iChannel"):
                resolutions[int(name[-1])] = (*texture.size, 1.0)
            texture.use(unit)
            member.value = unit
            unit += 1
        set_uniforms(program, {"iChannelResolution": resolutions.reshape(-1)})

    def _sampler_texture(
        self, name: str, channels: tuple[str, ...], extra: Mapping[str, moderngl.Texture]
    ) -> moderngl.Texture | None:
        if name in extra:
            return extra[name]
        if name.startswith(TEXTURE_PREFIX):
            return self.textures.get(name[len(TEXTURE_PREFIX) :])
        if name.startswith("iChannel") and name[-1].isdigit():
            index = int(name[-1])
            if index < len(channels):
                channel = channels[index]
                return (
                    extra.get(channel) if channel == SCENE_CHANNEL else self.textures.get(channel)
                )
        return None

    def _state(self, obj: ShaderState) -> None:
        ctx = self.ctx
        flags = moderngl.BLEND
        if obj.mesh != "fullscreen":
            flags |= moderngl.DEPTH_TEST
        if obj.mesh in ("sphere", "ship"):
            flags |= moderngl.CULL_FACE
        if obj.mesh == "points":
            flags |= moderngl.PROGRAM_POINT_SIZE
        ctx.enable_only(flags)
        additive = obj.blend == "add"
        ctx.blend_func = (moderngl.ONE, moderngl.ONE) if additive else moderngl.DEFAULT_BLENDING
        fbo = ctx.fbo
        if fbo is not None:
            fbo.depth_mask = obj.blend == "opaque" and obj.mesh != "fullscreen"

    def _render(self, obj: ShaderState, key: str, generation: int, program) -> None:
        if obj.mesh == "fullscreen":
            vao = self.fullscreen_vao(key, generation, program)
            self.programs.drawing(key, vao, moderngl.TRIANGLE_STRIP)
            vao.render(moderngl.TRIANGLE_STRIP)
        elif obj.mesh == "points":
            vao = self._vao(key, generation, program, "points")
            self.programs.drawing(key, vao, moderngl.POINTS)
            vao.render(moderngl.POINTS, vertices=obj.count)
        else:
            mesh = self._mesh(obj)
            if mesh is not None:
                vao = mesh.vao(key, generation, program)
                self.programs.drawing(key, vao)
                vao.render(instances=obj.count)

    def _mesh(self, obj: ShaderState) -> GpuMesh | None:
        if obj.mesh == "quad":
            return self._quad
        if obj.mesh == "sphere":
            if obj.segments not in self._spheres:
                stacks = obj.segments
                self._spheres[stacks] = GpuMesh(self.ctx, uv_sphere(stacks, 2 * stacks))
            return self._spheres[obj.segments]
        batch = self.fleets.batch(obj.seed or 0)
        return batch.mesh if batch is not None else None

    def fullscreen_vao(self, key: str, generation: int, program) -> moderngl.VertexArray:
        """The fullscreen mesh's vertex array for a program (post passes draw with it)."""
        return self._vao(key, generation, program, "fullscreen")

    def _vao(self, key: str, generation: int, program, kind: str) -> moderngl.VertexArray:
        cached = self._vaos.get((key, kind))
        if cached is not None and cached[0] == generation:
            return cached[1]
        if cached is not None:
            cached[1].release()
        layout = [(self._fullscreen, "2f", "in_position")] if kind == "fullscreen" else []
        vao = self.ctx.vertex_array(program, layout, skip_errors=True)
        self._vaos[(key, kind)] = (generation, vao)
        return vao

    def release(self) -> None:
        for _, vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        for mesh in (self._quad, *self._spheres.values()):
            mesh.release()
        self._spheres.clear()
        self._fullscreen.release()


def mesh_vertex(mesh: str) -> str:
    """The stem of a mesh's default vertex shader (the slot name's suffix)."""
    return Path(mesh_vertex_file(mesh)).stem


def mesh_vertex_file(mesh: str) -> str:
    """A mesh's default vertex shader, relative to shaders/."""
    return DEFAULT_VERTEX.get(mesh, OBJECT_VERTEX)
