"""The intro's view in the live window: an offscreen target at the size it is shown at.

The intro renders into it every frame; the panel draws its colour texture into the free area of
the dock space (or the whole window with the panels hidden). It follows that area's size in
framebuffer pixels, so the picture is drawn 1:1 (sharp at any content scale), and F12 saves
exactly what was rendered. At a preview scale below 1 (the transport's choice, R) the target is
that share of the area and is drawn stretched over it, filtered.
"""

from __future__ import annotations

import moderngl
from PIL import Image

from sandbox.gl.context import release_framebuffer


class ViewTarget:
    """Colour texture + depth; `resize` before rendering, `use` to draw into it."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.framebuffer: moderngl.Framebuffer | None = None

    @property
    def size(self) -> tuple[int, int]:
        return self.framebuffer.size if self.framebuffer is not None else (0, 0)

    @property
    def texture(self) -> moderngl.Texture:
        assert self.framebuffer is not None, "resize the view before using it"
        return self.framebuffer.color_attachments[0]  # type: ignore[return-value]

    def resize(self, size: tuple[int, int], stretched: bool = False) -> None:
        """Make the target `size` (a new one only when the size changed); `stretched`: it is
        shown larger than it is (a preview scale), so it is filtered, not drawn in blocks."""
        if size != self.size:
            self.release()
            colour = self.ctx.texture(size, 4)
            depth = self.ctx.depth_renderbuffer(size)
            self.framebuffer = self.ctx.framebuffer([colour], depth)
        smooth = moderngl.LINEAR if stretched else moderngl.NEAREST  # 1:1 is sharp unfiltered
        self.texture.filter = (smooth, smooth)

    def use(self) -> None:
        assert self.framebuffer is not None, "resize the view before using it"
        self.framebuffer.use()

    def image(self) -> Image.Image:
        """What the target holds, top row first."""
        assert self.framebuffer is not None, "resize the view before using it"
        data = self.framebuffer.read(components=3, alignment=1)
        return Image.frombytes("RGB", self.size, data).transpose(Image.Transpose.FLIP_TOP_BOTTOM)

    def release(self) -> None:
        if self.framebuffer is not None:
            release_framebuffer(self.ctx, self.framebuffer)
            self.framebuffer = None
