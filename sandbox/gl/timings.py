"""Per-pass times of a frame: GPU time from GL timer queries, read back without stalling.

A frame is what runs between two `begin_frame()` calls; the engine begins one at the top of
every `render`. Each `section(name)` of it (a bake pass, sky, sun, planets, ships, clouds,
atmosphere, the panel) gets its CPU time (perf_counter around it: issuing the GL calls) and,
where the driver has timer queries, one GL_TIME_ELAPSED query around it. Sections do not nest
(GL allows one such query at a time).

llvmpipe rasterizes a whole scene (everything between two flushes) tile by tile, so a query
there spans the rasterization of its entire scene, and every pass would report about the same
time; the timer therefore flushes after each section on llvmpipe (`glFlush` starts that scene's
rasterization, it does not wait). A GPU time longer than the time since its section began is
impossible and shown as n/a (llvmpipe reports one for a query whose begin fell in a scene that a
read-back flushed).

The queries of frame k are first looked at when frame k + `lag` begins, and read only once GL
says their results are available (GL_QUERY_RESULT_AVAILABLE): asking for a result before that
would make the CPU wait for the GPU. Frames whose results are still not there `max_pending`
frames later are dropped (their queries deleted, not reused, so that nothing waits on them).
`latest` is the newest frame whose results all arrived. `wait()` is for one-shot commands
(`sandbox still --timings`): it finishes the GPU and reads everything now.
"""

from __future__ import annotations

import ctypes
import time
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Protocol

import moderngl

from sandbox.gl.raw import context_loader, gl_function

LAG = 3  # frames between issuing a frame's queries and first asking whether they are done
MAX_PENDING = 8  # frames whose results may be outstanding before the oldest is dropped
NO_TIMER_QUERIES = "no GPU times: this driver has no timer queries (GL_ARB_timer_query)"

_TIME_ELAPSED = 0x88BF
_QUERY_RESULT = 0x8866
_QUERY_RESULT_AVAILABLE = 0x8867


class QueryApi(Protocol):
    """The GL calls the timer makes (`GLQueries`; tests pass a fake)."""

    def create(self) -> int: ...
    def begin(self, query: int) -> None: ...
    def end(self) -> None: ...
    def available(self, query: int) -> bool: ...
    def result_ns(self, query: int) -> int: ...
    def delete(self, query: int) -> None: ...
    def flush(self) -> None: ...
    def finish(self) -> None: ...


class GLQueries:
    """GL_TIME_ELAPSED queries through the context's own GL entry points (moderngl's loader):
    moderngl's `Query` has no non-blocking way to ask whether a result is there."""

    def __init__(self, load: Callable[[str], int]):
        u, i, pointer = ctypes.c_uint, ctypes.c_int, ctypes.POINTER

        def function(name: str, result: Any, *args: Any) -> Any:
            return gl_function(load, name, result, *args)

        self._gen = function("glGenQueries", None, i, pointer(u))
        self._delete = function("glDeleteQueries", None, i, pointer(u))
        self._begin = function("glBeginQuery", None, u, u)
        self._end = function("glEndQuery", None, u)
        self._get = function("glGetQueryObjectiv", None, u, u, pointer(i))
        self._get64 = function("glGetQueryObjectui64v", None, u, u, pointer(ctypes.c_uint64))
        self.flush = function("glFlush", None)
        self.finish = function("glFinish", None)

    def create(self) -> int:
        query = ctypes.c_uint()
        self._gen(1, ctypes.byref(query))
        return query.value

    def begin(self, query: int) -> None:
        self._begin(_TIME_ELAPSED, query)

    def end(self) -> None:
        self._end(_TIME_ELAPSED)

    def available(self, query: int) -> bool:
        flag = ctypes.c_int()
        self._get(query, _QUERY_RESULT_AVAILABLE, ctypes.byref(flag))
        return bool(flag.value)

    def result_ns(self, query: int) -> int:
        value = ctypes.c_uint64()
        self._get64(query, _QUERY_RESULT, ctypes.byref(value))
        return value.value

    def delete(self, query: int) -> None:
        name = ctypes.c_uint(query)
        self._delete(1, ctypes.byref(name))


def timer_queries(ctx: moderngl.Context) -> GLQueries | str:
    """The context's timer queries, or why there are none (a sentence for the stats)."""
    if ctx.version_code < 330 and "GL_ARB_timer_query" not in ctx.extensions:
        return NO_TIMER_QUERIES
    load = context_loader(ctx)
    if load is None:
        return "no GPU times: the GL loader is not reachable"
    try:
        return GLQueries(load)
    except LookupError as exc:
        return f"no GPU times: the driver has no {exc.args[0]}"


@dataclass(frozen=True)
class SectionTime:
    """One pass of a frame: CPU ms, and GPU ms (None where the driver cannot say)."""

    name: str
    cpu_ms: float
    gpu_ms: float | None


@dataclass
class FrameTiming:
    """The sections of one frame, in the order they ran, and the frame's CPU time: from
    `begin_frame` to the end of its last section (the work, not the wait for the display)."""

    frame: int
    sections: list[SectionTime] = field(default_factory=list)
    cpu_ms: float = 0.0


@dataclass(frozen=True)
class _Section:
    name: str
    started: float
    ended: float
    query: int | None


@dataclass
class _OpenFrame:
    frame: int
    started: float
    ended: float
    sections: list[_Section] = field(default_factory=list)


class FrameTimer:
    """Times the sections of every frame; see the module docstring.

    A timer whose `begin_frame` is never called measures nothing (what render code gets
    when no engine times it). `missing` says why GPU times are absent (None when present).
    """

    def __init__(
        self,
        queries: QueryApi | None = None,
        missing: str | None = None,
        lag: int = LAG,
        max_pending: int = MAX_PENDING,
        clock: Callable[[], float] = time.perf_counter,
        flush_sections: bool = False,
    ):
        self._queries = queries
        self.missing = missing if queries is None else None
        self.flush_sections = flush_sections
        self.lag = lag
        self.max_pending = max_pending
        self._clock = clock
        self._frame = 0
        self._open: _OpenFrame | None = None
        self._active = False
        self._pending: deque[_OpenFrame] = deque()
        self._free: list[int] = []
        self.latest: FrameTiming | None = None
        self.last_seen: dict[str, SectionTime] = {}  # every section's latest (bakes are rare)
        self.dropped = 0  # frames whose GPU results never arrived in time

    @classmethod
    def for_context(cls, ctx: moderngl.Context) -> FrameTimer:
        """A timer with the context's timer queries, or CPU times and the reason why not."""
        queries = timer_queries(ctx)
        if isinstance(queries, str):
            return cls(missing=queries)
        return cls(queries, flush_sections="llvmpipe" in ctx.info.get("GL_RENDERER", ""))

    @property
    def gpu(self) -> bool:
        return self._queries is not None

    def begin_frame(self) -> None:
        """Close the open frame (its queries join the ring), collect what is ready, open the
        next."""
        self._close()
        self._frame += 1
        self._collect()
        now = self._clock()
        self._open = _OpenFrame(self._frame, now, now)

    @contextmanager
    def section(self, name: str) -> Iterator[None]:
        """Time the GL work issued inside the `with` block as pass `name` of the open frame."""
        frame = self._open
        if frame is None:
            yield
            return
        if self._active:
            raise RuntimeError(f"timer section {name!r} inside another: sections do not nest")
        self._active = True
        query = None
        if self._queries is not None:
            query = self._free.pop() if self._free else self._queries.create()
            self._queries.begin(query)
        started = self._clock()
        try:
            yield
        finally:
            ended = self._clock()
            if query is not None:
                self._queries.end()  # type: ignore[union-attr]
                if self.flush_sections:
                    self._queries.flush()  # type: ignore[union-attr]
            self._active = False
            frame.sections.append(_Section(name, started, ended, query))
            frame.ended = ended

    def wait(self) -> FrameTiming | None:
        """Close the open frame and read every outstanding result, waiting for the GPU (for
        one-shot commands, never per frame); returns the newest frame."""
        self._close()
        if self._queries is not None and self._pending:
            self._queries.finish()  # every result is available after it
        while self._pending:
            self._publish(self._pending.popleft())
        return self.latest

    def release(self) -> None:
        """Delete every query (pending results are dropped)."""
        self._close()
        if self._queries is not None:
            for query in [*self._free, *(q for f in self._pending for q in _queries_of(f))]:
                self._queries.delete(query)
        self._free.clear()
        self._pending.clear()

    def _close(self) -> None:
        if self._open is not None:
            self._pending.append(self._open)
            self._open = None

    def _collect(self) -> None:
        """Publish, oldest first, the frames at least `lag` old whose results are all there."""
        while self._pending and self._frame - self._pending[0].frame >= self.lag:
            frame = self._pending[0]
            if not self._ready(frame):
                if len(self._pending) <= self.max_pending:
                    return  # later frames finish later: look again next frame
                self._drop(self._pending.popleft())
                continue
            self._publish(self._pending.popleft())

    def _ready(self, frame: _OpenFrame) -> bool:
        queries = self._queries
        return queries is None or all(queries.available(q) for q in _queries_of(frame))

    def _publish(self, frame: _OpenFrame) -> None:
        now = self._clock()
        sections = []
        for section in frame.sections:
            gpu_ms = None
            if section.query is not None:
                gpu_ms = self._queries.result_ns(section.query) / 1e6  # type: ignore[union-attr]
                self._free.append(section.query)
                if gpu_ms > (now - section.started) * 1000.0:
                    gpu_ms = None  # more than has passed since it began: the driver erred
            cpu_ms = (section.ended - section.started) * 1000.0
            sections.append(SectionTime(section.name, cpu_ms, gpu_ms))
            self.last_seen[section.name] = sections[-1]
        self.latest = FrameTiming(frame.frame, sections, (frame.ended - frame.started) * 1000.0)

    def _drop(self, frame: _OpenFrame) -> None:
        self.dropped += 1
        for query in _queries_of(frame):
            self._queries.delete(query)  # type: ignore[union-attr]


def _queries_of(frame: _OpenFrame) -> list[int]:
    return [s.query for s in frame.sections if s.query is not None]


def timings_table(timing: FrameTiming | None) -> list[list[str]]:
    """Rows of the timings table (header first): pass, GPU ms, CPU ms; a last row `frame`
    with the passes' GPU sum and the frame's CPU time. A GPU time the driver cannot give is
    `n/a`, never a zero."""
    rows = [["pass", "GPU ms", "CPU ms"]]
    if timing is None:
        return rows
    rows += [section_row(section) for section in timing.sections]
    gpu = [s.gpu_ms for s in timing.sections]
    total = None if None in gpu or not gpu else sum(gpu)  # type: ignore[arg-type]
    rows.append(["frame", _ms(total), _ms(timing.cpu_ms)])
    return rows


def section_row(section: SectionTime, suffix: str = "") -> list[str]:
    """One row of the timings table: pass (with `suffix`), GPU ms, CPU ms."""
    return [section.name + suffix, _ms(section.gpu_ms), _ms(section.cpu_ms)]


def _ms(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"


def format_timings(timing: FrameTiming | None, missing: str | None = None) -> str:
    """The timings table as aligned text (for the terminal), the reason first when the
    driver gives no GPU times."""
    rows = timings_table(timing)
    widths = [max(len(row[c]) for row in rows) for c in range(3)]
    lines = [missing] if missing else []
    for row in rows:
        lines.append(
            f"{row[0]:<{widths[0]}}  {row[1]:>{widths[1]}}  {row[2]:>{widths[2]}}".rstrip()
        )
    return "\n".join(lines)
