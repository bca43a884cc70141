"""The post-processing chain: the scene's `layer = "post"` shader objects, in scene-file order.

When the playing scene has post objects, the scene is drawn into a floating-point target
(rgba16f, multisampled like the offscreen targets: gl/offscreen.py), resolved into a
mipmapped texture and a depth texture; then each post object is a fullscreen pass reading the
frame so far as `u_scene` (mipmaps built, so `textureLod` gives cheap wide blurs) and the
scene's depth as `u_depth` (window depth in [0, 1]; u_near and u_far linearise it), writing
the next frame; the last one writes the target the caller had bound. Post passes draw without
depth test or blending; a Shadertoy-style pass reads the frame as `iChannelK` where its
`channels` name "scene". Without post objects nothing of this runs: the scene is drawn where
it always was. The player's render/post.c does the same.
"""

from __future__ import annotations

import moderngl

from sandbox.gl.offscreen import DEFAULT_SAMPLES
from sandbox.render.flare import DepthCopy
from sandbox.render.frame import Frame, Programs, set_uniforms
from sandbox.render.shader_objects import ShaderObjectRenderer
from sandbox.timeline.kinds.shader import SCENE_CHANNEL
from sandbox.timeline.state import ShaderState

SCENE_FORMAT = "f2"  # rgba16f: bright sun and glows stay above 1 for the bloom to find


class PostChain:
    """The scene target, the ping-pong textures and the passes of one frame."""

    def __init__(self, ctx: moderngl.Context, programs: Programs, objects: ShaderObjectRenderer):
        self.ctx = ctx
        self.programs = programs
        self.objects = objects
        self.depth = DepthCopy(ctx)
        self.size: tuple[int, int] | None = None
        self._msaa: moderngl.Framebuffer | None = None
        self._frames: list[tuple[moderngl.Texture, moderngl.Framebuffer]] = []
        self._copier: tuple[moderngl.Program, moderngl.VertexArray] | None = None
        self.calls = 0

    def begin(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """The framebuffer to draw the scene into (made or resized to `size`), bound."""
        if self.size != size:
            self._release_targets()
            ctx = self.ctx
            samples = min(DEFAULT_SAMPLES, ctx.max_samples)
            self._msaa = ctx.framebuffer(
                color_attachments=[ctx.renderbuffer(size, 4, samples=samples, dtype=SCENE_FORMAT)],
                depth_attachment=ctx.depth_renderbuffer(size, samples=samples),
            )
            for _ in range(2):
                texture = ctx.texture(size, 4, dtype=SCENE_FORMAT)
                texture.repeat_x = texture.repeat_y = False
                texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
                self._frames.append((texture, ctx.framebuffer(color_attachments=[texture])))
            self.size = size
        assert self._msaa is not None
        self._msaa.use()
        return self._msaa

    def finish(self, frame: Frame, passes: list[ShaderState], target: moderngl.Framebuffer) -> int:
        """Resolve the scene, run `passes`, the last into `target` (bound afterwards)."""
        assert self._msaa is not None and self.size is not None
        ctx = self.ctx
        size = self.size
        source, source_fbo = self._frames[0]
        ctx.copy_framebuffer(source_fbo, self._msaa)
        depth = self.depth.copy(self._msaa, size)
        ctx.enable_only(moderngl.NOTHING)
        ctx.viewport = (0, 0, *size)
        named = [(obj, self.objects.slot_for(obj)) for obj in passes]
        runnable = [(obj, name) for obj, name in named if self._runnable(name)]
        for index, (obj, name) in enumerate(runnable):
            last = index == len(runnable) - 1
            free = self._frames[1] if source is self._frames[0][0] else self._frames[0]
            output = target if last else free[1]
            program, key, generation, _ = self.programs.use(name)
            source.build_mipmaps()
            output.use()
            set_uniforms(program, ShaderObjectRenderer.uniforms(frame, obj))
            textures = {"u_scene": source, "u_depth": depth, SCENE_CHANNEL: source}
            self.objects.bind_samplers(program, obj.channels, frame, textures)
            self.objects.fullscreen_vao(key, generation, program).render(moderngl.TRIANGLE_STRIP)
            if not last:
                source = free[0]
        if not runnable:  # every pass is broken (the console says why): the scene as it is
            target.use()
            self._copy(source)
        target.use()
        self.calls = max(len(runnable), 1)
        return self.calls

    def _runnable(self, name: str) -> bool:
        """Whether slot `name` exists and has a program (a broken pass is skipped)."""
        return name in self.programs.slots and self.programs.slots[name].program is not None

    def _copy(self, texture: moderngl.Texture) -> None:
        if self._copier is None:
            program = self.ctx.program(vertex_shader=_COPY_VERTEX, fragment_shader=_COPY_FRAGMENT)
            self._copier = (program, self.objects.fullscreen_vao("post:copy", 1, program))
        program, vao = self._copier
        texture.use(0)
        set_uniforms(program, {"u_scene": 0})
        vao.render(moderngl.TRIANGLE_STRIP)

    def _release_targets(self) -> None:
        if self._msaa is not None:
            for attachment in (*self._msaa.color_attachments, self._msaa.depth_attachment):
                attachment.release()
            self._msaa.release()
        for texture, fbo in self._frames:
            fbo.release()
            texture.release()
        self._frames.clear()
        self._msaa = None
        self.size = None

    def release(self) -> None:
        self._release_targets()
        self.depth.release()
        if self._copier is not None:
            self._copier[0].release()


# The frame so far, unchanged: what the target shows when every post pass is broken.
_COPY_VERTEX = """#version 330 core
in vec2 in_position;
out vec2 v_uv;
void main() { v_uv = in_position * 0.5 + 0.5; gl_Position = vec4(in_position, 0.0, 1.0); }"""
_COPY_FRAGMENT = """#version 330 core
in vec2 v_uv;
uniform sampler2D u_scene;
out vec4 f_color;
void main() { f_color = vec4(texture(u_scene, v_uv).rgb, 1.0); }"""
