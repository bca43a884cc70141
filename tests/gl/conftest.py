"""GL test fixtures: one headless EGL context per session, checked for GL errors per test."""

from __future__ import annotations

from collections.abc import Iterator

import moderngl
import pytest

from sandbox.gl.context import headless_context


@pytest.fixture(scope="session")
def gl_session_context() -> Iterator[moderngl.Context]:
    ctx = headless_context()
    yield ctx
    ctx.release()


@pytest.fixture
def ctx(gl_session_context: moderngl.Context) -> Iterator[moderngl.Context]:
    """The session's EGL context; fails a test that leaves a GL error behind."""
    ctx = gl_session_context
    assert ctx.error == "GL_NO_ERROR", "a GL error was pending before the test"
    yield ctx
    assert ctx.error == "GL_NO_ERROR"
    # Reset what a test may have switched on, so no test depends on the one before it.
    ctx.enable_only(moderngl.NOTHING)
    ctx.blend_func = moderngl.DEFAULT_BLENDING
    ctx.depth_func = "<"
