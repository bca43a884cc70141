"""The panel's budget meter builds the release in a child process and follows shader edits."""

from pathlib import Path
from types import SimpleNamespace

import pytest

from sandbox.core.params import ParamSpec, Registry
from sandbox.core.project import new_project
from sandbox.live.ui.budget_meter import BudgetMeter

pytestmark = pytest.mark.gl  # the child process builds the release on its own EGL context

PASSES = ("stars", "milkyway", "sky", "mars", "earth", "clouds", "sun")


def small_bakes() -> Registry:
    """The panel's values: every texture at 64 texels, so the child's build bakes quickly."""
    registry = Registry()
    registry.declare_all([ParamSpec(f"{name}.resolution", "int", 64) for name in PASSES])
    return registry


def test_meter_measures_and_follows_a_shader_edit(tmp_path: Path):
    project = new_project(tmp_path / "intro")
    engine = SimpleNamespace(project=project, registry=small_bakes(), timeline=None)
    meter = BudgetMeter()
    meter.request(engine)
    assert meter.wait(180)
    before = meter.table
    assert before is not None and meter.error is None
    assert 0 < before.fraction < 1
    assert before.total == sum(r.packed for r in before.rows) + before.stub
    assert before.items and before.items[0].packed >= before.items[-1].packed  # the profile

    sun = project.shaders / "textures" / "sun.glsl"
    # Incompressible-ish extra code: a table of distinct constants that main reads (so the
    # minifier's pruning keeps it).
    table = ",".join(f"{i * 0.7310585:.7f}" for i in range(400))
    extra = f"const float K[400] = float[400]({table});\nvoid main() {{\n    float extra = K[7];"
    sun.write_text(sun.read_text().replace("void main() {", extra, 1))
    meter.request(engine)
    meter.request(engine)  # a second save during the build queues one more, not two
    assert meter._again and meter.wait(360)
    after = meter.table
    render = {r.name: r.packed for r in after.rows}["render"]
    assert render > {r.name: r.packed for r in before.rows}["render"] + 1000
    assert after.total > before.total + 1000


def test_meter_keeps_the_last_figure_and_says_why_on_a_broken_shader(tmp_path: Path):
    project = new_project(tmp_path / "intro")
    engine = SimpleNamespace(project=project, registry=small_bakes(), timeline=None)
    (project.shaders / "lib" / "noise.glsl").write_text("this is not GLSL\n")
    meter = BudgetMeter()
    meter.request(engine)
    assert meter.wait(180)
    assert meter.table is None and "noise.glsl" in (meter.error or "")
