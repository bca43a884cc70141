"""Bake targets: a framebuffer with one colour texture that a bake pass renders into.

A target is re-created only when its size or format changes; re-baking at the same size reuses
the same texture, so render code that looked a texture up by name keeps a valid object until a
resize. Textures repeat in u and clamp in v (equirectangular sphere maps wrap around the
meridian, not over the poles) and get mipmaps after every bake.
"""

from __future__ import annotations

from collections.abc import Iterable

import moderngl
import numpy as np

from sandbox.gl.context import release_framebuffer

# Texture formats a pass may ask for: name → moderngl dtype of a 4-component texture.
FORMATS = {"rgba8": "f1", "rgba16f": "f2", "rgba32f": "f4"}
QUAD = np.array([-1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0], dtype="f4")


class BakeTarget:
    """One texture and its framebuffer, (re)allocated on demand by `ensure`."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.texture: moderngl.Texture | None = None
        self.framebuffer: moderngl.Framebuffer | None = None
        self.format = "rgba8"
        self.allocations = 0

    @property
    def size(self) -> tuple[int, int]:
        return self.texture.size if self.texture is not None else (0, 0)

    def ensure(self, size: tuple[int, int], fmt: str = "rgba8") -> bool:
        """Make the target `size` (width, height) in `fmt`; True when it had to be re-created."""
        if self.texture is not None and self.texture.size == size and self.format == fmt:
            return False
        self.release()
        texture = self.ctx.texture(size, 4, dtype=FORMATS[fmt])
        texture.repeat_x = True
        texture.repeat_y = False
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        try:
            self.framebuffer = self.ctx.framebuffer(color_attachments=[texture])
        except moderngl.Error:  # e.g. a size the driver cannot attach: no half-made target
            texture.release()
            raise
        self.texture = texture
        self.format = fmt
        self.allocations += 1
        return True

    def render(
        self,
        vao: moderngl.VertexArray,
        inputs: Iterable[tuple[int, moderngl.Texture]] = (),
    ) -> None:
        """Draw `vao` (a fullscreen quad) into the target, then rebuild the mipmaps.

        `inputs` binds (texture unit, texture) pairs for passes that sample other passes. The
        caller's framebuffer and enable flags are restored afterwards (the bake may run in the
        middle of a frame); blending and depth testing are off while baking.
        """
        if self.framebuffer is None or self.texture is None:
            raise RuntimeError("BakeTarget.render before ensure")
        scope = self.ctx.scope(self.framebuffer, enable_only=moderngl.NOTHING)
        try:
            with scope:
                self.framebuffer.viewport = (0, 0, *self.texture.size)
                for unit, texture in inputs:
                    texture.use(location=unit)
                vao.render(moderngl.TRIANGLE_STRIP)
        finally:
            scope.release()
        self.texture.build_mipmaps()

    def read(self) -> np.ndarray:
        """The texture as an image: (height, width, 4) uint8, first row at the top (v = 1)."""
        if self.texture is None:
            raise RuntimeError("BakeTarget.read before ensure")
        if self.format == "rgba8":
            width, height = self.size
            pixels = np.frombuffer(self.texture.read(), dtype=np.uint8)
            return pixels.reshape(height, width, 4)[::-1].copy()
        return (np.clip(self.read_floats(), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)

    def read_floats(self) -> np.ndarray:
        """The texture as (height, width, 4) float32 values, first row at the top (v = 1)."""
        if self.texture is None:
            raise RuntimeError("BakeTarget.read_floats before ensure")
        width, height = self.size
        if self.format == "rgba8":
            return self.read().astype(np.float32) / 255.0
        dtype = np.float16 if self.format == "rgba16f" else np.float32
        values = np.frombuffer(self.texture.read(), dtype=dtype).astype(np.float32)
        return values.reshape(height, width, 4)[::-1].copy()

    def release(self) -> None:
        if self.framebuffer is not None:
            release_framebuffer(self.ctx, self.framebuffer)  # the texture too: its attachment
        elif self.texture is not None:
            self.texture.release()
        self.framebuffer = None
        self.texture = None


def fullscreen_quad(ctx: moderngl.Context) -> moderngl.Buffer:
    """Four `vec2 in_position` corners for a TRIANGLE_STRIP covering the target."""
    return ctx.buffer(QUAD.tobytes())
