"""Keys in the engine: an animated parameter draws, at every time, exactly the frame that the
same value set by hand draws; refused keys are problems and leave the tuned value alone."""

from pathlib import Path

import numpy as np
import pytest

from sandbox.core.project import new_project
from sandbox.engine.engine import Engine
from sandbox.gl.offscreen import Offscreen
from tests.keys_support import without_keys

pytestmark = pytest.mark.gl

SIZE = (96, 54)
PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")
SMALL = [f"{name}.resolution=64" for name in PASSES]
KEYS = """
[[events]]
start = 2.0
target = "param:grade.exposure"
action = "key"
params = [0.5]
easing = "smooth"

[[events]]
start = 6.0
target = "param:grade.exposure"
action = "key"
params = [2.5]

[[events]]
start = 4.0
target = "param:bloom.tint"
action = "key"
params = [0.2, 0.4, 1.0]
"""


@pytest.fixture
def engine(ctx, tmp_path) -> Engine:
    project = new_project(tmp_path / "intro")
    without_keys(project.root, "grade.exposure")
    scene = project.scenes / "01_sunrise.toml"
    scene.write_text(scene.read_text() + KEYS)
    engine = Engine(ctx, project, overrides=SMALL)
    engine.load()
    yield engine
    engine.release()


def frame(engine: Engine, t: float) -> np.ndarray:
    target = Offscreen(engine.ctx, SIZE, samples=1)
    target.use()
    engine.render(t, SIZE)
    pixels = target.read()
    target.release()
    return pixels


def test_animated_frames_equal_the_values_set_by_hand(engine, ctx, tmp_path):
    assert engine.problems() == []
    tuned = engine.registry.get("grade.exposure")
    frames = {t: frame(engine, t) for t in (1.0, 4.0, 9.0)}
    assert engine.registry.get("grade.exposure") == tuned  # the keys never touch the tuning
    plain_project = new_project(tmp_path / "plain")
    without_keys(plain_project.root, "grade.exposure")
    plain = Engine(ctx, plain_project, overrides=SMALL)  # no keys
    plain.load()
    expected = {1.0: 0.5, 4.0: 1.5, 9.0: 2.5}  # held, smooth halfway, held after the last key
    for t, exposure in expected.items():
        assert engine.animated_values(t)["grade.exposure"] == pytest.approx(exposure)
        plain.registry.set("grade.exposure", engine.animated_values(t)["grade.exposure"])
        plain.registry.set("bloom.tint", (0.2, 0.4, 1.0))
        assert np.array_equal(frames[t], frame(plain, t)), t
    plain.registry.set("bloom.tint", plain.registry.spec("bloom.tint").default)
    assert not np.array_equal(frames[9.0], frame(plain, 9.0))  # the tint's key shows
    plain.release()
    assert frames[9.0].mean() > frames[1.0].mean() + 5  # and the exposure did move


def test_refused_keys_are_problems_and_draw_the_tuned_value(engine, tmp_path):
    scene = engine.project.scenes / "01_sunrise.toml"
    text = scene.read_text().replace("params = [0.2, 0.4, 1.0]", "params = [0.2]")
    engine.scene_session.set_text(scene, text)
    assert engine.load_scenes()
    found = [str(p) for p in engine.problems()]
    assert any("bloom.tint is a color: a key takes 3 numbers, got 1" in p for p in found), found
    line = text.splitlines().index("params = [0.2]") - 3  # its [[events]] line
    assert any(p.startswith(f"{Path(scene)}:{line}:") for p in found), found
    assert "bloom.tint" not in engine.animated_values(5.0)
    assert "grade.exposure" in engine.animated_values(5.0)
