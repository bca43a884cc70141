"""GL test fixtures: one headless EGL context per session, checked for GL errors per test."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator

import moderngl
import pytest

from sandbox.gl.context import headless_context, release_framebuffer

Size = tuple[int, int]


@pytest.fixture(scope="session")
def gl_session_context() -> Iterator[moderngl.Context]:
    ctx = headless_context()
    yield ctx
    ctx.release()


@pytest.fixture
def ctx(gl_session_context: moderngl.Context) -> Iterator[moderngl.Context]:
    """The session's EGL context; fails a test that leaves a GL error behind."""
    ctx = gl_session_context
    pending = ctx.error  # reading it clears it, so it is not blamed on this test
    if pending != "GL_NO_ERROR":
        # Left by a test that drew without this fixture (the release's checks make contexts of
        # their own; seen once after tests/gl/test_release_minified.py in the full suite, not
        # alone): said, not charged to this test, whose own errors the check below catches.
        warnings.warn(
            f"{pending} was pending before the test (left by an earlier one)", stacklevel=1
        )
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
