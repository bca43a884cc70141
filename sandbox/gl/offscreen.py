"""An offscreen target (colour + depth, multisampled) that reads back as an RGB numpy image."""

from __future__ import annotations

import moderngl
import numpy as np

from sandbox.gl.context import release_framebuffer

DEFAULT_SAMPLES = 4


class Offscreen:
    """Render into `use()`, then `read()` the resolved image top-to-bottom as (H, W, 3) uint8."""

    def __init__(
        self, ctx: moderngl.Context, size: tuple[int, int], samples: int = DEFAULT_SAMPLES
    ):
        self.ctx = ctx
        self.size = size
        samples = min(samples, ctx.max_samples)
        self._msaa = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer(size, 4, samples=samples)],
            depth_attachment=ctx.depth_renderbuffer(size, samples=samples),
        )
        self._resolved = ctx.framebuffer(color_attachments=[ctx.renderbuffer(size, 4)])

    @property
    def framebuffer(self) -> moderngl.Framebuffer:
        return self._msaa

    def use(self) -> None:
        self._msaa.use()

    def read(self) -> np.ndarray:
        self.ctx.copy_framebuffer(self._resolved, self._msaa)
        data = self._resolved.read(components=3, alignment=1)
        image = np.frombuffer(data, dtype=np.uint8).reshape(self.size[1], self.size[0], 3)
        return np.ascontiguousarray(image[::-1])

    def release(self) -> None:
        release_framebuffer(self.ctx, self._msaa)
        release_framebuffer(self.ctx, self._resolved)
