"""The frame timer's query ring on a fake GL: results arrive `lag` frames later or when the GPU
is done, never read before they are available; late frames dropped; no timer queries said."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from sandbox.gl.timings import (
    NO_TIMER_QUERIES,
    FrameTimer,
    format_timings,
    timer_queries,
    timings_table,
)


class FakeQueries:
    """A GPU that finishes a query `latency` frames after it ended; fails the test if a
    result is asked for before `available` said yes (that would stall a real GPU)."""

    def __init__(self, latency: float, result_ns: int = 2_000_000):
        self.latency = latency
        self.frame = 0  # the test advances it with the timer's frames
        self.value = result_ns
        self.created = 0
        self.deleted: list[int] = []
        self.flushes = 0
        self._ended: dict[int, int] = {}
        self._confirmed: set[int] = set()
        self._active: int | None = None

    def create(self) -> int:
        self.created += 1
        return self.created

    def begin(self, query: int) -> None:
        assert self._active is None
        self._active = query
        self._confirmed.discard(query)

    def end(self) -> None:
        assert self._active is not None
        self._ended[self._active] = self.frame
        self._active = None

    def available(self, query: int) -> bool:
        done = self.frame - self._ended[query] >= self.latency
        if done:
            self._confirmed.add(query)
        return done

    def result_ns(self, query: int) -> int:
        assert query in self._confirmed, "result read before it was available: a stall"
        return self.value

    def delete(self, query: int) -> None:
        self.deleted.append(query)

    def flush(self) -> None:
        self.flushes += 1

    def finish(self) -> None:
        self._confirmed.update(self._ended)  # the GPU is done with everything


class FakeClock:
    """10 ms pass at every reading, so real GPU times fit in the time that passed."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        self.now += 0.01
        return self.now


def timer_on(fake: FakeQueries, **options: object) -> FrameTimer:
    return FrameTimer(fake, clock=FakeClock(), **options)  # type: ignore[arg-type]


def run_frames(timer: FrameTimer, fake: FakeQueries, count: int) -> list[int | None]:
    """`count` frames of two sections each; the newest published frame after each begin."""
    seen = []
    for _ in range(count):
        fake.frame += 1
        timer.begin_frame()
        seen.append(timer.latest.frame if timer.latest else None)
        with timer.section("sky"):
            pass
        with timer.section("planets"):
            pass
    return seen


def test_results_arrive_lag_frames_later() -> None:
    fake = FakeQueries(latency=1)
    timer = timer_on(fake, lag=3)
    assert run_frames(timer, fake, 6) == [None, None, None, 1, 2, 3]
    assert [(s.name, s.gpu_ms) for s in timer.latest.sections] == [("sky", 2.0), ("planets", 2.0)]


def test_a_slow_gpu_delays_results_without_a_stall() -> None:
    fake = FakeQueries(latency=5)  # slower than the lag: the ring waits, it never blocks
    timer = timer_on(fake, lag=3, max_pending=8)
    assert run_frames(timer, fake, 8) == [None] * 5 + [1, 2, 3]
    assert timer.dropped == 0


def test_frames_whose_results_never_come_are_dropped() -> None:
    fake = FakeQueries(latency=float("inf"))
    timer = timer_on(fake, lag=2, max_pending=4)
    run_frames(timer, fake, 20)
    assert timer.latest is None
    assert timer.dropped == 20 - 1 - 4  # all but the open frame and the pending ones
    assert len(fake.deleted) == 2 * timer.dropped  # deleted, not reused while outstanding
    timer.release()
    assert sorted(fake.deleted) == list(range(1, fake.created + 1))


def test_queries_are_reused_once_read() -> None:
    fake = FakeQueries(latency=1)
    timer = timer_on(fake, lag=2)
    run_frames(timer, fake, 50)
    assert fake.created <= 2 * 4  # two sections × the frames in flight, not × 50
    timer.release()
    assert sorted(fake.deleted) == list(range(1, fake.created + 1))


def test_wait_reads_the_open_frame() -> None:
    fake = FakeQueries(latency=0)
    timer = timer_on(fake, lag=3)
    run_frames(timer, fake, 1)
    timing = timer.wait()
    assert timing is not None and timing.frame == 1
    assert [row[0] for row in timings_table(timing)] == ["pass", "sky", "planets", "frame"]


def test_sections_do_not_nest() -> None:
    timer = timer_on(FakeQueries(latency=0))
    timer.begin_frame()
    with (
        timer.section("sky"),
        pytest.raises(RuntimeError, match="do not nest"),
        timer.section("sun"),
    ):
        pass


def test_a_timer_never_begun_measures_nothing() -> None:
    fake = FakeQueries(latency=0)
    timer = timer_on(fake)
    with timer.section("sky"):
        pass
    assert fake.created == 0 and timer.wait() is None


def test_an_impossible_gpu_time_is_not_shown() -> None:
    fake = FakeQueries(latency=0, result_ns=10**18)  # llvmpipe's lost begin: ~uptime
    timer = timer_on(fake)
    run_frames(timer, fake, 1)
    timing = timer.wait()
    assert timing is not None and [s.gpu_ms for s in timing.sections] == [None, None]
    assert timings_table(timing)[-1][1] == "n/a"


def test_flush_after_each_section_where_asked() -> None:
    fake = FakeQueries(latency=0)
    run_frames(timer_on(fake, flush_sections=True), fake, 3)
    assert fake.flushes == 6


def test_no_timer_queries_is_said_not_zeros() -> None:
    old_gl = SimpleNamespace(version_code=320, extensions=set())
    assert timer_queries(old_gl) == NO_TIMER_QUERIES  # type: ignore[arg-type]
    timer = FrameTimer(missing=NO_TIMER_QUERIES)
    timer.begin_frame()
    with timer.section("sky"):
        pass
    text = format_timings(timer.wait(), timer.missing)
    lines = text.splitlines()
    assert lines[0] == NO_TIMER_QUERIES
    assert [line.split()[1] for line in lines[2:]] == ["n/a", "n/a"]  # sky, frame
