"""GL test fixtures: one headless EGL context per session, checked for GL errors per test."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import moderngl
import pytest

from sandbox.gl.context import headless_context, release_framebuffer

Size = tuple[int, int]


# A context made elsewhere in the process (the release's checks, an engine of a test's own) is
# current once made and stays current even after it is released (EGL keeps a released current
# context alive until another is made current): the session's context would then get GL calls
# meant for it in that one, which has none of its objects (GL_INVALID_OPERATION, "cannot create
# buffer"). So it is made current for each module's fixtures and again for each test. Only made
# current, never `with`: glcontext's __exit__ leaves no context current, not the one before.


def make_current(ctx: moderngl.Context) -> moderngl.Context:
    """Make `ctx` the thread's current context (what moderngl's `with ctx:` does on entry)."""
    ctx.__enter__()
    return ctx


@pytest.fixture(scope="session")
def _gl_context() -> Iterator[moderngl.Context]:
    ctx = headless_context()
    yield ctx
    ctx.release()


@pytest.fixture(scope="module")
def gl_session_context(_gl_context: moderngl.Context) -> moderngl.Context:
    """The session's EGL context, current while the module's fixtures are made."""
    return make_current(_gl_context)


@pytest.fixture
def ctx(gl_session_context: moderngl.Context) -> Iterator[moderngl.Context]:
    """The session's EGL context, current for the test; fails a test that leaves a GL error."""
    ctx = make_current(gl_session_context)
    assert ctx.error == "GL_NO_ERROR", "a GL error was pending before the test"
    yield ctx
    assert ctx.error == "GL_NO_ERROR"
    # Reset what a test may have switched on, so no test depends on the one before it.
    ctx.enable_only(moderngl.NOTHING)
    ctx.blend_func = moderngl.DEFAULT_BLENDING
    ctx.depth_func = "<"


@pytest.fixture
def make_target(
    ctx: moderngl.Context,
) -> Iterator[Callable[[tuple[int, int]], moderngl.Framebuffer]]:
    """Colour + depth framebuffers of a given size, all released after the test."""
    made: list[moderngl.Framebuffer] = []

    def make(size: Size) -> moderngl.Framebuffer:
        made.append(ctx.framebuffer([ctx.renderbuffer(size)], ctx.depth_renderbuffer(size)))
        return made[-1]

    yield make
    for fbo in made:
        release_framebuffer(ctx, fbo)
