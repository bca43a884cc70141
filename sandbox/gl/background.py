"""Background builds: compile and link a program on a worker thread, so that the GL thread's own
build of the same text is served by the driver's shader cache instead of stalling a frame.

Why not a shared context whose program the GL thread adopts: moderngl 5.13 cannot wrap a program
linked elsewhere; it holds the GIL through `ctx.program` (so a moderngl context on a worker
would stop the frame loop just the same); and glcontext's EGL "share" mode needs a current
surface, which a headless context has not. Mesa's llvmpipe links on the calling thread even
with GL_KHR_parallel_shader_compile. What works: the worker builds the program with raw GL calls
(ctypes lets go of the GIL in each) in a context of its own, on the same driver, draws it once
with each draw state the view drew the slot's last good program with (sandbox.gl.draw_state:
llvmpipe compiles a shader variant per state at the first draw), and deletes it; the driver's
shader cache (Mesa's keys on the source text and the linking state, llvmpipe's variants on the
shader and the state) then has all of it, and `ctx.program` of the same text on the GL thread,
and its first draws, take milliseconds.

The worker's context shares nothing with the view's, so every GL object and all GL state of
the view stays on the GL thread. A job never fails the build: a broken text fails again in
`ctx.program` on the GL thread, which gives the error at file:line as before.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import queue
import sys
import threading
import time
from collections.abc import Mapping
from typing import Any

from sandbox.gl.draw_state import DrawState, replay
from sandbox.gl.raw import gl_function

# moderngl strips these two stages' text before compiling them; the shader cache keys on the
# exact text, so the worker compiles what moderngl will.
_STRIPPED = ("vertex_shader", "fragment_shader")
_KINDS = {
    "vertex_shader": 0x8B31,
    "fragment_shader": 0x8B30,
    "geometry_shader": 0x8DD9,
}
_LINK_STATUS, _RENDERER = 0x8B82, 0x1F01
GL_VERSION = 330
# The worker's nice value (Linux), set at each job: it gives way to the frame loop, which on a
# software renderer keeps every core busy; a later swap rather than slower frames meanwhile.
WORKER_NICE = 10
# How long the worker waits for the draw states after a link (the GL thread gives them a frame
# after the save; a frame loop that stopped gives none).
STATES_WAIT_S = 30.0
# Mesa's switches that turn its shader cache off: the background build would then buy nothing.
_CACHE_OFF = ("MESA_SHADER_CACHE_DISABLE", "MESA_GLSL_CACHE_DISABLE")


class Job:
    """One program built in the background; `done` is set when the worker is through with it
    (built, failed, or skipped because the worker has no context).

    After the link the worker waits for `give_states`: the states the view drew the slot's
    last good program with (sandbox.gl.draw_state), which it draws the new program with once,
    so that the driver's per-state shader variants are compiled there too."""

    def __init__(self, stages: Mapping[str, str]):
        self.stages = {
            stage: text.strip() if stage in _STRIPPED else text for stage, text in stages.items()
        }
        self.done = threading.Event()
        self.linked = False  # whether the driver linked it (a broken text does not)
        self.seconds = 0.0  # the worker's compile and link
        self.replayed = 0  # draw states the worker drew it with (without a GL error)
        self.states: tuple[DrawState, ...] = ()
        self._given = threading.Event()

    def give_states(self, states: tuple[DrawState, ...]) -> None:
        """Hand the worker the states to draw with (once; later calls change nothing)."""
        if not self._given.is_set():
            self.states = states
            self._given.set()

    def wait_for_states(self) -> tuple[DrawState, ...]:
        """On the worker: the states given, or none after STATES_WAIT_S."""
        return self.states if self._given.wait(STATES_WAIT_S) else ()


class BackgroundBuilder:
    """A worker thread with a GL context of its own, building `Job`s in order.

    `start` returns at once; the context is made on the worker. Where it cannot be made (no
    EGL, another driver than the view's), `failure` says why, every job is done unbuilt, and
    the caller builds on the GL thread as before (with one console line: `describe_failure`).
    """

    def __init__(self, renderer: str):
        self.renderer = renderer  # the view's GL_RENDERER: the worker must be on the same driver
        self.failure: str | None = cache_off_reason()
        self._jobs: queue.Queue[Job | None] = queue.Queue()
        self._thread = threading.Thread(target=self._run, name="background-gl", daemon=True)
        self._closed = False
        self._current: Job | None = None
        if self.failure is None:
            self._thread.start()

    def submit(self, stages: Mapping[str, str]) -> Job:
        """Queue a build of `stages` (moderngl stage name → text)."""
        job = Job(stages)
        if self.failure is not None or self._closed:
            job.done.set()
        else:
            self._jobs.put(job)
        return job

    def close(self) -> None:
        """Stop the worker after the job it is on; its context goes with it."""
        if self._closed:
            return
        self._closed = True
        if self._thread.is_alive():
            current = self._current
            if current is not None:
                current.give_states(())  # it may be waiting for them
            self._jobs.put(None)
            self._thread.join()

    def _run(self) -> None:
        try:
            context, gl = self._open()
        except Exception as exc:  # glcontext raises bare Exceptions; say it, build on the frame
            self.failure = f"no GL context for background builds ({exc})"
            self._drain()
            return
        try:
            while (job := self._jobs.get()) is not None:
                _set_nice(WORKER_NICE)
                self._current = job
                try:
                    gl.build(job, closing=lambda: self._closed)
                finally:
                    self._current = None
                    job.done.set()
        finally:
            context.__exit__(None, None, None)
            context.release()
            self._drain()

    def _open(self) -> tuple[Any, _RawGL]:
        """The worker's context, current on this thread, on the view's driver."""
        context = _backend()(mode="standalone", glversion=GL_VERSION)
        gl = _RawGL(context.load_opengl_function)
        renderer = gl.renderer()
        if renderer != self.renderer:
            context.__exit__(None, None, None)
            context.release()
            raise RuntimeError(f"it is on {renderer!r}, the view on {self.renderer!r}")
        return context, gl

    def _drain(self) -> None:
        """Mark every job still queued as done (unbuilt), now and for good."""
        self._closed = True
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                return
            if job is not None:
                job.done.set()


def _set_nice(value: int) -> None:
    """This thread's nice value where the system has one per thread; lowering it back needs a
    privilege a user may lack, and then it stays (only the bench changes it between saves)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(PermissionError):
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), value)


def cache_off_reason() -> str | None:
    """Why a background build cannot help here: the driver's shader cache switched off."""
    for name in _CACHE_OFF:
        if os.environ.get(name, "").strip().lower() in ("1", "true", "yes"):
            return f"the driver's shader cache is off ({name})"
    return None


def describe_failure(reason: str) -> str:
    """The console line for a view that builds on the frame instead."""
    return f"live view: programs are built on the frame, a save may stall the view: {reason}"


def _backend() -> Any:
    import glcontext  # moderngl's own context library

    if sys.platform.startswith("linux"):
        return glcontext.get_backend_by_name("egl")  # no window, no X connection on the worker
    return glcontext.default_backend()


class _RawGL:
    """The GL calls of one build, through the worker context's loader."""

    def __init__(self, load: Any):
        u, i, pointer = ctypes.c_uint, ctypes.c_int, ctypes.POINTER
        self.create_shader = gl_function(load, "glCreateShader", u, u)
        self.source = gl_function(
            load, "glShaderSource", None, u, i, pointer(ctypes.c_char_p), pointer(i)
        )
        self.compile = gl_function(load, "glCompileShader", None, u)
        self.create_program = gl_function(load, "glCreateProgram", u)
        self.attach = gl_function(load, "glAttachShader", None, u, u)
        self.link = gl_function(load, "glLinkProgram", None, u)
        self.get_program = gl_function(load, "glGetProgramiv", None, u, u, pointer(i))
        self.delete_shader = gl_function(load, "glDeleteShader", None, u)
        self.delete_program = gl_function(load, "glDeleteProgram", None, u)
        self.get_string = gl_function(load, "glGetString", ctypes.c_char_p, u)
        self.load = load

    def renderer(self) -> str:
        return (self.get_string(_RENDERER) or b"?").decode()

    def build(self, job: Job, closing: Any) -> None:
        """Compile, attach and link the job's stages, draw them with the states the GL thread
        gives, then delete it all."""
        started = time.perf_counter()
        program = self.create_program()
        shaders = []
        try:
            for stage, text in job.stages.items():
                shader = self.create_shader(_KINDS[stage])
                shaders.append(shader)
                buffer = ctypes.c_char_p(text.encode())
                self.source(shader, 1, ctypes.byref(buffer), None)
                self.compile(shader)
                self.attach(program, shader)
            self.link(program)
            status = ctypes.c_int()
            self.get_program(program, _LINK_STATUS, ctypes.byref(status))
            job.linked = bool(status.value)
            job.seconds = time.perf_counter() - started
            if job.linked:
                states = job.wait_for_states()
                if states and not closing():
                    job.replayed = replay(self.load, program, states)
        finally:
            for shader in shaders:
                self.delete_shader(shader)
            self.delete_program(program)
