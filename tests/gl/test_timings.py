"""Per-pass timings on the real driver: every pass of a frame timed, the ring in a frame loop,
`sandbox still --timings`, and the message where a driver has no timer queries."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import moderngl
import pytest

import sandbox.gl.timings as timings
from sandbox.cli import main
from sandbox.core.project import new_project, open_project
from sandbox.engine.engine import Engine
from sandbox.gl.offscreen import Offscreen
from sandbox.gl.timings import LAG, NO_TIMER_QUERIES

pytestmark = pytest.mark.gl

# The scene passes issue 13 names, in draw order (the renderer may time more between them).
SCENE_PASSES = ["sky", "sun", "planets", "ships", "clouds", "atmosphere"]
SIZE = (160, 90)
FAST = [f"{name}.resolution=64" for name in ("earth", "mars", "clouds", "sky", "sun", "milkyway")]


@pytest.fixture(scope="module")
def project(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return new_project(tmp_path_factory.mktemp("timings") / "intro").root


@pytest.fixture
def engine(ctx: moderngl.Context, project: Path) -> Iterator[Engine]:
    engine = Engine(ctx, open_project(project), overrides=FAST)
    engine.load()
    target = Offscreen(ctx, SIZE)
    target.use()
    yield engine
    engine.release()
    target.release()


def test_first_frame_times_every_bake_and_scene_pass(engine: Engine) -> None:
    assert engine.timings.gpu, "llvmpipe has GL_ARB_timer_query"
    engine.render(45.0, SIZE)
    timing = engine.timings.wait()
    assert timing is not None
    names = [s.name for s in timing.sections]
    bakes = [f"bake {n}" for n in engine.bakes.names]
    assert names[: len(bakes)] == bakes
    assert [n for n in names if n in SCENE_PASSES] == SCENE_PASSES
    assert all(s.cpu_ms >= 0 for s in timing.sections)
    scene = [s for s in timing.sections if s.name in SCENE_PASSES]
    assert all(s.gpu_ms is not None and s.gpu_ms >= 0 for s in scene)
    assert timing.cpu_ms >= sum(s.cpu_ms for s in timing.sections)


def test_the_ring_publishes_frames_lag_behind_in_a_frame_loop(engine: Engine) -> None:
    frames = 2 * LAG + 2
    for _ in range(frames):
        engine.render(45.0, SIZE)
    latest = engine.timings.latest
    assert latest is not None and latest.frame <= frames - LAG  # open frame: number `frames`
    names = [s.name for s in latest.sections]
    assert [n for n in names if n in SCENE_PASSES] == SCENE_PASSES
    assert not any(n.startswith("bake ") for n in names)  # nothing baked after frame 1
    assert "bake earth" in engine.timings.last_seen


def test_still_timings_prints_every_pass(project: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "frame.png"
    args = ["still", str(project), "--time", "30", "--size", "160x90", "--out", str(out)]
    assert main([*args, *(f"--set={s}" for s in FAST), "--timings"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].split() == ["pass", "GPU", "ms", "CPU", "ms"]
    rows = [line.rsplit(None, 2) for line in lines[2:]]  # pass, GPU ms, CPU ms
    names = [row[0] for row in rows]
    bakes = ["bake clouds", "bake earth", "bake mars", "bake milkyway", "bake stars"]
    assert names[:7] == [*bakes, "bake sky", "bake sun"] and names[-1] == "frame"
    assert [n for n in names if n in SCENE_PASSES] == SCENE_PASSES
    assert all(row[1] != "n/a" and float(row[1]) >= 0 for row in rows if row[0] in SCENE_PASSES)


def test_still_timings_says_when_the_driver_has_no_timer_queries(
    project: Path, tmp_path: Path, capsys, monkeypatch
) -> None:
    monkeypatch.setattr(timings, "timer_queries", lambda ctx: NO_TIMER_QUERIES)
    out = tmp_path / "frame.png"
    args = ["still", str(project), "--size", "160x90", "--out", str(out), "--timings"]
    assert main([*args, *(f"--set={s}" for s in FAST)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == NO_TIMER_QUERIES
    rows = [line.rsplit(None, 2) for line in lines[3:]]
    assert {"bake earth", *SCENE_PASSES, "frame"} <= {row[0] for row in rows}
    assert all(row[1] == "n/a" for row in rows)  # GPU column: never a zero
    assert all(float(row[2]) >= 0 for row in rows)  # CPU times still there
