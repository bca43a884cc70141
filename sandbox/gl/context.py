"""GL contexts: a headless EGL context for offline work and tests.

The window's context comes from moderngl-window; both are plain `moderngl.Context` objects, so
everything downstream has one rendering code path.
"""

from __future__ import annotations

import moderngl

from sandbox.core.errors import SandboxError

GL_VERSION = 330


def headless_context() -> moderngl.Context:
    """A standalone OpenGL 3.3 core context on EGL (works with no display, e.g. Mesa llvmpipe)."""
    try:
        return moderngl.create_context(standalone=True, backend="egl", require=GL_VERSION)
    except Exception as exc:  # moderngl raises bare Exception subclasses from its loaders
        raise SandboxError(
            f"cannot create a headless EGL OpenGL {GL_VERSION / 100:.1f} context: {exc} "
            "(Mesa's libegl1 and libgl1-mesa-dri provide one)"
        ) from None


def renderer_name(ctx: moderngl.Context) -> str:
    return f"{ctx.info.get('GL_RENDERER', '?')} ({ctx.info.get('GL_VERSION', '?')})"


def release_framebuffer(ctx: moderngl.Context, fbo: moderngl.Framebuffer) -> None:
    """Release a framebuffer and its attachments without leaving a deleted one bound.

    moderngl rebinds the current framebuffer after creating a new one; if the current one was
    released, that rebinding fails with GL_INVALID_OPERATION. Bind the default one (0) first.
    """
    if ctx.fbo is fbo:
        ctx.detect_framebuffer(0).use()
    for attachment in (*fbo.color_attachments, fbo.depth_attachment):
        if attachment is not None:
            attachment.release()
    fbo.release()
