"""The CLI end to end on a copy of the bundled project, headless (subprocess-free: main(argv))."""

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sandbox.cli import main
from sandbox.core.project import new_project

pytestmark = pytest.mark.gl

# Small bake sizes keep llvmpipe fast; the ids are the textures' resolution parameters.
FAST = [f"--set={name}.resolution=128" for name in ("earth", "mars", "clouds", "sky", "sun")]


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    return new_project(tmp_path_factory.mktemp("cli") / "intro").root


def test_new_copies_the_bundled_project(project):
    for folder in ("shaders", "scenes", "presets", "music"):
        assert (project / folder).is_dir()
    assert (project / "presets" / "default.toml").is_file()


def test_new_refuses_a_non_empty_folder(project, capsys):
    assert main(["new", str(project)]) == 2
    assert "already exists" in capsys.readouterr().err


def test_check_passes_on_the_bundled_project(project, capsys):
    assert main(["check", str(project), *FAST]) == 0
    assert "ok" in capsys.readouterr().out


def test_check_lists_each_problem_with_path_and_line(project, tmp_path, capsys):
    broken = new_project(tmp_path / "broken").root
    earth = broken / "shaders" / "textures" / "earth.glsl"
    lines = earth.read_text().splitlines()
    target = next(i for i, line in enumerate(lines) if line.strip().startswith("void main"))
    lines.insert(target + 2, "    this is not glsl;")
    earth.write_text("\n".join(lines) + "\n")
    scene = sorted((broken / "scenes").glob("*.toml"))[0]
    scene.write_text(scene.read_text() + '\n[[events]]\nstart = 1.0\nend = 2.0\ntarget = "mars"\n'
                     'action = "explode"\nparams = [1.0, 2.0, 3.0]\n')  # fmt: skip
    assert main(["check", str(broken), *FAST]) == 1
    err = capsys.readouterr().err
    assert f"{earth}:{target + 3}:" in err
    assert "this is not glsl" in err
    assert str(scene) in err and "explode" in err


def test_still_renders_a_picture(project, tmp_path):
    out = tmp_path / "frame.png"
    assert (
        main(["still", str(project), "--time", "30", "--size", "160x90", "--out", str(out), *FAST])
        == 0
    )
    image = np.asarray(Image.open(out))
    assert image.shape == (90, 160, 3)
    assert image.std() > 5, "the frame must show something, not a flat colour"


def test_set_with_bad_value_is_a_clean_error(project, capsys):
    assert main(["still", str(project), "--set", "earth.fraction=7", "--out", "/dev/null"]) == 2
    err = capsys.readouterr().err
    assert "earth.fraction" in err and "outside" in err and "Traceback" not in err


def test_params_json_lists_required_ids(project, capsys):
    assert main(["params", str(project), "--json", *FAST]) == 0
    ids = {row["id"] for row in json.loads(capsys.readouterr().out)}
    required = {"earth.fraction", "earth.transition", "earth.octaves", "earth.seed", "mars.octaves",
                "mars.seed", "mars.cap_size", "clouds.fraction", "clouds.seed", "stars.density",
                "sun.rays", "ships.seed"}  # fmt: skip
    assert required <= ids


def test_info_json_summarises_scenes_and_music(project, capsys):
    assert main(["info", str(project), "--json", *FAST]) == 0
    info = json.loads(capsys.readouterr().out)
    assert len(info["scenes"]) == 4
    assert 70 <= info["duration"] <= 80
    assert info["music"] is not None and info["problems"] == []


def test_missing_project_is_a_clean_error(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nowhere")]) == 2
    assert "project folder not found" in capsys.readouterr().err


def test_an_unknown_id_in_a_preset_is_a_warning_not_a_problem(project, tmp_path, capsys):
    preset = tmp_path / "old.toml"
    preset.write_text((project / "presets" / "default.toml").read_text() + "\n[old]\nthing = 1\n")
    assert main(["check", str(project), "--preset", str(preset), *FAST]) == 0
    capsys.readouterr()
    assert main(["info", str(project), "--preset", str(preset), "--json", *FAST]) == 0
    shown = json.loads(capsys.readouterr().out)["problems"]
    assert any("unknown parameter old.thing" in p for p in shown)
