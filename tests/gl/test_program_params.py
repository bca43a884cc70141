"""`// @param` in object programs: declared from any shader file a program reads, a slider in the
registry that changes the picture, re-read on save (add, rename, re-range), and every `@param`
that cannot be honoured reported at its file:line."""

from __future__ import annotations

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
SHIP_TIME = 14.0  # ships over Mars, lit by the rising sun
RIM = 'uniform float u_rim; // @param 0..4 = 0.0 "Rim light"\n'
RIM_USE = "    colour += u_rim * pow(1.0 - max(dot(N, V), 0.0), 2.0) * vec3(1.0);\n"


def add_rim(ship_frag: Path, declaration: str = RIM) -> None:
    """A rim-light term in ship.frag driven by one annotated uniform."""
    text = ship_frag.read_text()
    text = text.replace("out vec4 f_color;\n", f"{declaration}out vec4 f_color;\n", 1)
    text = text.replace("    f_color = vec4(colour, v_opacity);", RIM_USE + "    f_color = "
                        "vec4(colour, v_opacity);", 1)  # fmt: skip
    ship_frag.write_text(text)


@pytest.fixture
def project(tmp_path):
    return new_project(tmp_path / "intro")


def load(ctx, project) -> Engine:
    engine = Engine(ctx, project, overrides=SMALL)
    engine.load()
    return engine


def frame(engine: Engine, t: float = SHIP_TIME) -> np.ndarray:
    target = Offscreen(engine.ctx, SIZE, samples=1)
    target.use()
    engine.render(t, SIZE)
    image = target.read()
    target.release()
    return image


def test_an_object_shader_param_is_registered_and_changes_the_ships(ctx, project):
    ship = project.shaders / "objects" / "ship.frag"
    add_rim(ship)
    line = ship.read_text().split("\n").index(RIM.rstrip("\n")) + 1
    engine = load(ctx, project)
    try:
        spec = engine.registry.spec("ship.rim")
        assert (spec.type, spec.min, spec.max, spec.label) == ("float", 0.0, 4.0, "Rim light")
        assert spec.origin == f"{ship}:{line}"
        assert not engine.problems()
        before = frame(engine)
        engine.registry.set("ship.rim", 4.0)
        after = frame(engine)
        changed = np.abs(after.astype(int) - before.astype(int)).max(axis=2) > 8
        assert 0.002 < changed.mean() < 0.5, "the rim must light the ships, not the frame"
        assert after.astype(int).sum() > before.astype(int).sum(), "a rim light only adds"
    finally:
        engine.release()


def rebuild(engine: Engine, path: Path) -> None:
    """Route a save and build every program it made stale (the window: one a frame)."""
    engine.files_changed({path})
    while engine.renderer.programs.build_next():
        pass


def test_a_save_adds_renames_and_reranges_without_a_restart(ctx, project):
    ship = project.shaders / "objects" / "ship.frag"
    engine = load(ctx, project)
    try:
        assert "ship.rim" not in engine.registry.specs
        add_rim(ship)
        rebuild(engine, ship)
        assert engine.registry.spec("ship.rim").max == 4.0
        ship.write_text(ship.read_text().replace("0..4 = 0.0", "0..9 = 1.0"))
        rebuild(engine, ship)
        assert (engine.registry.spec("ship.rim").max, engine.registry.get("ship.rim")) == (9, 0.0)
        ship.write_text(ship.read_text().replace("@param 0..9", "@param ships.rim_light 0..9"))
        rebuild(engine, ship)
        assert "ship.rim" not in engine.registry.specs
        assert engine.registry.spec("ships.rim_light").default == 1.0
        # A broken save keeps the program drawing and its parameters.
        ship.write_text(ship.read_text().replace("u_rim *", "u_rim_missing *"))
        rebuild(engine, ship)
        assert engine.problems() and "ships.rim_light" in engine.registry.specs
    finally:
        engine.release()


OUT = "out vec4 f_color;\n"


@pytest.mark.parametrize(
    ("shader", "line_text", "replacement", "message"),
    [
        ("ship.frag", OUT, "uniform float u_time; // @param 0..1\n",
         "u_time is a standard uniform"),
        ("sun.frag", "uniform float u_intensity;\n", "uniform float u_intensity; // @param 0..1\n",
         "draw code writes u_intensity"),
        ("ship.frag", OUT, "uniform float u_rim; // @param 0..4 bake\n", "nothing to re-bake"),
        ("ship.frag", OUT, "uniform float u_rim; // @param earth.fraction 0..4\n",
         "already declared by bake pass"),
        ("ship.frag", OUT, "uniform float u_rim; // @param 0..4 = 9\n", "outside 0.0..4.0"),
        ("ship.frag", OUT, "uniform mat3 u_rim; // @param\n", "supported types"),
    ],
)  # fmt: skip
def test_a_param_that_cannot_be_honoured_is_reported_at_its_line(
    ctx, project, shader, line_text, replacement, message
):
    path = project.shaders / "objects" / shader
    text = path.read_text()
    line = text[: text.index(line_text)].count("\n") + 1
    keep = line_text if line_text == OUT else ""
    path.write_text(text.replace(line_text, replacement + keep, 1))
    engine = load(ctx, project)
    try:
        found = [p for p in engine.problems() if message in p.message]
        assert found, [str(p) for p in engine.problems()]
        assert {(Path(p.path).name, p.line) for p in found} == {(shader, line)}
    finally:
        engine.release()


def test_a_param_whose_uniform_the_compiler_removed_is_a_warning(ctx, project):
    ship = project.shaders / "objects" / "ship.frag"
    ship.write_text(ship.read_text().replace("out vec4 f_color;\n", RIM + "out vec4 f_color;\n"))
    engine = load(ctx, project)
    try:
        assert not engine.problems()
        warnings = [str(w) for w in engine.warnings() if "ship.rim" in w.message]
        assert warnings and "removed its uniform" in warnings[0]
    finally:
        engine.release()
