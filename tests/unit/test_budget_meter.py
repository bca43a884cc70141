"""The panel's budget meter measures on a worker thread and follows shader edits."""

from pathlib import Path
from types import SimpleNamespace

from sandbox.params import Registry
from sandbox.project import new_project
from sandbox.ui.budget_meter import BudgetMeter


def test_meter_measures_and_follows_a_shader_edit(tmp_path: Path):
    project = new_project(tmp_path / "intro")
    engine = SimpleNamespace(project=project, registry=Registry(), timeline=None)
    meter = BudgetMeter()
    meter.request(engine)
    assert meter.wait(30)
    before = meter.budget
    assert before is not None and meter.error is None
    assert 0 < before.fraction < 1

    noise = project.shaders / "lib" / "noise.glsl"
    # Incompressible-ish extra code: a table of distinct constants.
    extra = "".join(f"const float K{i} = {i * 0.7310585:.7f};\n" for i in range(400))
    noise.write_text(noise.read_text() + extra)
    meter.request(engine)
    meter.request(engine)  # a second save during the measurement queues one more, not two
    assert meter.wait(30)
    after = meter.budget
    lib = {p.name: p.compressed for p in after.parts}["shaders/lib"]
    assert lib > {p.name: p.compressed for p in before.parts}["shaders/lib"] + 1000
    assert after.used > before.used
