"""The engine as every face uses it: seeking is pure, scene files hot-reload, bad ones keep the
last good scene. Rendered headlessly on a copy of the bundled intro at small sizes."""

import random
import re
from pathlib import Path

import numpy as np
import pytest

from sandbox.core.project import new_project
from sandbox.engine.engine import Engine
from sandbox.gl.offscreen import Offscreen

pytestmark = pytest.mark.gl

SIZE = (96, 54)
PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")
SMALL = [f"{name}.resolution=64" for name in PASSES]


@pytest.fixture
def engine(ctx, tmp_path) -> Engine:
    project = new_project(tmp_path / "intro")
    engine = Engine(ctx, project, overrides=SMALL)
    engine.load()
    yield engine
    engine.release()


def frame(engine: Engine, target: Offscreen, t: float) -> np.ndarray:
    target.use()
    engine.render(t, SIZE)
    return target.read()


def test_random_seeks_draw_the_same_frames_as_linear_play(engine):
    target = Offscreen(engine.ctx, SIZE, samples=1)
    times = [0.5 + 3.1 * i for i in range(24)]  # every scene, past scene changes and music start
    linear = {t: frame(engine, target, t) for t in times}
    shuffled = times[:]
    random.Random(7).shuffle(shuffled)
    for t in shuffled:
        assert np.array_equal(frame(engine, target, t), linear[t]), f"seek to {t} s differs"
    assert len({linear[t].tobytes() for t in times}) > 20, "the frames must differ over time"
    target.release()


def _scene_file(engine: Engine, index: int) -> Path:
    return sorted(engine.project.scenes.glob("*.toml"))[index]


def test_scene_file_hot_reload_changes_what_is_drawn(engine):
    target = Offscreen(engine.ctx, SIZE, samples=1)
    scene = engine.timeline.scenes[2]
    t = 0.5 * (scene.start + scene.end)
    path = _scene_file(engine, 2)
    before = frame(engine, target, t)
    original = path.read_text()
    text, count = re.subn(r"(?m)^fov = [0-9.]+$", "fov = 20.0", original, count=1)
    assert count == 1, "the scene's camera declares a fov"
    path.write_text(text)
    assert "scenes" in engine.files_changed({path})
    zoomed = frame(engine, target, t)
    assert np.abs(zoomed.astype(int) - before.astype(int)).mean() > 2, "a narrower fov must show"

    path.write_text(re.sub(r"(?m)^\[scene\]$", "[scene", text, count=1))  # broken TOML
    engine.files_changed({path})
    problems = [p for p in engine.problems() if p.path == str(path)]
    assert problems and problems[0].line > 0 and "TOML" in problems[0].message
    assert np.array_equal(frame(engine, target, t), zoomed), "the last good scene keeps running"

    path.write_text(original)
    engine.files_changed({path})
    assert engine.problems() == []
    assert np.array_equal(frame(engine, target, t), before)
    target.release()


def test_a_scene_file_deleted_while_loaded(engine):
    target = Offscreen(engine.ctx, SIZE, samples=1)
    last = _scene_file(engine, 3)
    text = last.read_text()
    last.unlink()
    engine.files_changed({last})
    assert len(engine.timeline.scenes) == 3 and engine.duration == pytest.approx(55.0)
    assert frame(engine, target, 30.0).std() > 3, "the remaining scenes still draw"
    last.write_text(text)
    engine.files_changed({last})
    assert len(engine.timeline.scenes) == 4
    target.release()


def test_shader_folder_renamed_away_and_back(engine):
    target = Offscreen(engine.ctx, SIZE, samples=1)
    t = 30.0
    before = frame(engine, target, t)
    lib = engine.project.shaders / "lib"
    away = engine.project.root / "lib-away"
    files = sorted(lib.glob("*"))
    lib.rename(away)
    engine.files_changed(set(files))
    engine.reload_everything()  # F5 while the folder is gone: everything fails to build
    during = frame(engine, target, t)
    assert any("lib" in p.path for p in engine.problems())
    assert np.array_equal(during, before), "the last good programs and textures keep drawing"
    away.rename(lib)
    engine.files_changed(set(files))
    after = frame(engine, target, t)  # bake passes rebuild at the top of the next frame
    while engine.renderer.programs.queued:  # the object programs, one a frame
        after = frame(engine, target, t)
    assert engine.problems() == []
    assert np.array_equal(after, before)
    target.release()
