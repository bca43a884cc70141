"""Lens flare: a glare on the sun and a chain of ghosts through the screen's centre.

Drawn last, added on top of the finished frame (ONE, ONE) without depth test. How much of the
sun is hidden comes from the scene's depth: the depth of the bound framebuffer (multisampled or
not) is blitted (GL_NEAREST, one sample per pixel: the blit resolves a multisampled one) into a
depth texture, which the flare's vertex shader samples at FLARE_SAMPLES points over the sun's
disc. Planets and ships in front dim the flare; nothing is read back to the CPU, so there is no
stall, and the frame stays a function of the world alone. The player's render/flare.c does the
same blit and the same draw.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable

import moderngl

from sandbox.core.params import ParamSpec, Registry
from sandbox.render.frame import SUN_DISTANCE, Frame, Programs, set_uniforms
from sandbox.render.sky import sun_placement
from sandbox.timeline.state import SunState

# The number of ghosts is the draw's instance count (the glare is instance 0); the rest of the
# flare's look is the @param lines of flare.vert and flare.frag.
FLARE_PARAMS = [ParamSpec("flare.ghosts", "int", 6, 0, 16, "Ghost count")]

_READ_FRAMEBUFFER, _DRAW_FRAMEBUFFER, _FRAMEBUFFER = 0x8CA8, 0x8CA9, 0x8D40
_DEPTH_BUFFER_BIT, _NEAREST = 0x100, 0x2600
DEPTH_UNIT = 5  # texture unit of the depth copy (the object programs use 0..)


class DepthCopy:
    """A single-sample depth texture the size of the frame, filled by a framebuffer blit.

    moderngl's copy_framebuffer insists on matching colour attachments, so the blit goes
    through the context's own GL entry points (as sandbox/gl/timings.py does for queries).
    """

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        load: Callable[[str], int] = ctx.mglo._context.load_opengl_function
        u, i = ctypes.c_uint, ctypes.c_int
        self._bind = ctypes.CFUNCTYPE(None, u, u)(load("glBindFramebuffer"))
        self._blit = ctypes.CFUNCTYPE(None, i, i, i, i, i, i, i, i, u, u)(load("glBlitFramebuffer"))
        self.texture: moderngl.Texture | None = None
        self._fbo: moderngl.Framebuffer | None = None

    def copy(self, source: moderngl.Framebuffer, size: tuple[int, int]) -> moderngl.Texture:
        """The depth of `source` over (0, 0, size); `source` is bound again afterwards."""
        if self.texture is None or self.texture.size != size:
            self.release()
            self.texture = self.ctx.depth_texture(size)
            self.texture.compare_func = ""  # read depth values, not a shadow comparison
            self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self.texture.repeat_x = self.texture.repeat_y = False
            self._fbo = self.ctx.framebuffer(depth_attachment=self.texture)
        assert self._fbo is not None
        w, h = size
        self._bind(_READ_FRAMEBUFFER, source.glo)
        self._bind(_DRAW_FRAMEBUFFER, self._fbo.glo)
        self._blit(0, 0, w, h, 0, 0, w, h, _DEPTH_BUFFER_BIT, _NEAREST)
        self._bind(_FRAMEBUFFER, source.glo)
        return self.texture

    def release(self) -> None:
        if self._fbo is not None:
            self._fbo.release()
        if self.texture is not None:
            self.texture.release()
        self._fbo = self.texture = None


class FlareRenderer:
    """The flare's program, its empty vertex array and the depth copy it samples."""

    def __init__(self, ctx: moderngl.Context, programs: Programs, registry: Registry):
        self.ctx = ctx
        self.programs = programs
        self.registry = registry
        programs.add("flare", "flare", sets={"u_center", "u_radius"})
        self.depth = DepthCopy(ctx)
        self._vao: tuple[str, int, moderngl.VertexArray] | None = None

    def draw(
        self, frame: Frame, sun: SunState, target: moderngl.Framebuffer, size: tuple[int, int]
    ) -> int:
        """Glare and ghosts over `target` (bound); the caller sets additive blending."""
        values = self.registry.values
        if sun.opacity <= 0.0 or sun.size <= 0.0:
            return 0
        if values.get("flare.glare", 0.0) <= 0.0 and values.get("flare.ghost_strength", 0.0) <= 0.0:
            return 0  # off (or its @param lines gone): no depth copy either
        program, key, generation, is_error = self.programs.use("flare")
        if is_error:
            return 0  # the stand-in reads geometry the flare does not have
        depth = self.depth.copy(target, size)
        if self._vao is None or self._vao[:2] != (key, generation):
            if self._vao is not None:
                self._vao[2].release()
            self._vao = (key, generation, self.ctx.vertex_array(program, []))
        centre, _ = sun_placement(sun, frame.camera_pos, 1.0)
        set_uniforms(
            program,
            {
                **frame.uniforms,
                "u_center": centre,
                "u_radius": SUN_DISTANCE * sun.size / max(sun.distance, 1e-3),
                "u_opacity": min(sun.opacity, 1.0),
                "u_depth": DEPTH_UNIT,
            },
        )
        depth.use(DEPTH_UNIT)
        self.ctx.disable(moderngl.DEPTH_TEST)
        self._vao[2].render(
            moderngl.TRIANGLE_STRIP, vertices=4, instances=1 + int(values["flare.ghosts"])
        )
        return 1

    def release(self) -> None:
        if self._vao is not None:
            self._vao[2].release()
            self._vao = None
        self.depth.release()
