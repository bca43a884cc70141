"""The bake cache: discovery, parameters from annotations, what re-bakes and when."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import moderngl
import numpy as np
import pytest

from sandbox.core.errors import SandboxError
from sandbox.core.project import Project, new_project
from sandbox.render.bake import BakeCache, parse_pass

pytestmark = pytest.mark.gl

REQUIRED = [
    "earth.fraction", "earth.transition", "earth.octaves", "earth.seed", "mars.octaves",
    "mars.seed", "mars.cap_size", "clouds.fraction", "clouds.seed", "stars.density", "sun.rays",
]  # fmt: skip
NOISE_USERS = {"clouds", "earth", "mars", "milkyway"}


@pytest.fixture
def project(tmp_path: Path) -> Project:
    return new_project(tmp_path / "project")


@pytest.fixture
def cache(ctx: moderngl.Context, project: Project) -> Iterator[BakeCache]:
    cache = BakeCache(ctx, project)
    for name in cache.names:
        cache.registry.set(f"{name}.resolution", 64)
    cache.update()
    cache.bakes.clear()
    yield cache
    cache.release()


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_discovers_every_pass_with_required_ids(cache: BakeCache) -> None:
    assert set(cache.names) == {"stars", "milkyway", "sky", "mars", "earth", "clouds", "sun"}
    names = cache.names
    assert names.index("stars") < names.index("sky") > names.index("milkyway")
    for param_id in REQUIRED:
        assert cache.registry.spec(param_id).kind == "bake"
    for name in names:
        assert cache.registry.spec(f"{name}.seed").type == "int"
        assert cache.registry.spec(f"{name}.resolution").max == 4096
    assert cache.problems() == []


def test_textures_are_mipmapped_and_wrap_in_u_only(cache: BakeCache) -> None:
    earth = cache.textures["earth"]
    assert earth.size == (64, 32)  # 2:1 from `// @texture 2048x1024`
    assert cache.textures["sun"].size == (64, 64)
    assert earth.repeat_x and not earth.repeat_y
    assert earth.filter == (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    level1 = np.frombuffer(earth.read(level=1), np.uint8)
    assert level1.size == 32 * 16 * 4 and level1.any()


def test_nothing_changed_bakes_nothing(cache: BakeCache) -> None:
    assert cache.update() == []
    assert cache.files_changed(set()) == set()
    assert cache.update() == []


def test_earth_fraction_rebakes_earth_alone(cache: BakeCache) -> None:
    before = cache.read("earth")
    cache.registry.set("earth.fraction", 0.6)
    assert cache.update() == ["earth"]
    assert dict(cache.bakes) == {"earth": 1}
    assert not np.array_equal(before, cache.read("earth"))
    cache.registry.set("earth.fraction", 0.6)  # same value: no revision, no bake
    assert cache.update() == []


def test_input_rebake_propagates_to_the_sky(cache: BakeCache) -> None:
    cache.registry.set("stars.density", 0.9)
    assert cache.update() == ["stars", "sky"]
    cache.registry.set("sky.star_gain", 2.0)
    assert cache.update() == ["sky"]


def test_resolution_resizes_one_target(cache: BakeCache) -> None:
    mars = cache.textures["mars"]
    cache.registry.set("clouds.resolution", 128)
    assert cache.update() == ["clouds"]
    assert cache.textures["clouds"].size == (128, 64)
    assert cache.read("clouds").shape == (64, 128, 4)
    assert cache.textures["mars"] is mars  # untouched targets keep their texture


def test_include_change_marks_exactly_its_users(cache: BakeCache, project: Project) -> None:
    noise = project.shaders / "lib" / "noise.glsl"
    noise.write_text(noise.read_text() + "\n// a saved edit\n")
    assert cache.files_changed({noise}) == NOISE_USERS
    assert set(cache.update()) == NOISE_USERS | {"sky"}  # the sky samples the Milky Way
    vert = project.shaders / "lib" / "fullscreen.vert"
    vert.write_text(vert.read_text() + "// edit\n")
    assert cache.files_changed({vert}) == set(cache.names)


def test_same_text_after_a_save_does_not_rebake(cache: BakeCache, project: Project) -> None:
    sun = project.shaders / "textures" / "sun.glsl"
    assert cache.files_changed({sun}) == {"sun"}
    assert cache.update() == []  # the program text is unchanged: nothing to compile or bake


def test_param_line_appears_and_disappears(cache: BakeCache, project: Project) -> None:
    mars = project.shaders / "textures" / "mars.glsl"
    line = 'uniform float u_dust_storm;    // @param 0..1 = 0.5 "Dust storm"\n'
    edit(mars, "in vec2 v_uv;", line + "in vec2 v_uv;")
    cache.files_changed({mars})
    assert cache.registry.get("mars.dust_storm") == 0.5
    assert cache.update() == ["mars"]
    edit(mars, line, "")
    cache.files_changed({mars})
    with pytest.raises(SandboxError):
        cache.registry.spec("mars.dust_storm")
    assert cache.update() == ["mars"]


def test_compile_error_keeps_last_texture(cache: BakeCache, project: Project) -> None:
    earth = project.shaders / "textures" / "earth.glsl"
    before = cache.read("earth")
    edit(earth, "vec3 colour = mix(sea, ground, land);", "vec3 colour = mix(sea, ground, lnd);")
    cache.files_changed({earth})
    assert cache.update() == []
    assert np.array_equal(cache.read("earth"), before)
    problems = cache.problems()
    assert problems and problems[0].path.endswith("earth.glsl")
    line = earth.read_text().splitlines().index("    vec3 colour = mix(sea, ground, lnd);") + 1
    assert problems[0].line == line
    edit(earth, "lnd);", "land);")
    cache.files_changed({earth})
    assert cache.update() == []  # back to the program that made the texture: nothing to bake
    assert cache.problems() == []
    edit(earth, "vec3 colour = mix(sea, ground, land);", "vec3 colour = mix(ground, sea, land);")
    cache.files_changed({earth})
    assert cache.update() == ["earth"]


def land_share(cache: BakeCache) -> float:
    water = cache.read("earth")[..., 3].astype(np.float64) / 255.0
    latitude = (0.5 - (np.arange(water.shape[0]) + 0.5) / water.shape[0]) * np.pi
    weights = np.broadcast_to(np.cos(latitude)[:, None], water.shape)
    return float(((1.0 - water) * weights).sum() / weights.sum())


def test_a_save_builds_one_program_and_measures_with_it(
    cache: BakeCache, project: Project, monkeypatch: pytest.MonkeyPatch
) -> None:
    """@level measures with the pass's own program (u_measure = 1): one driver build per save,
    and a save that changes the field re-measures it."""
    earth = project.shaders / "textures" / "earth.glsl"
    cache.registry.set("earth.cap_size", 0.0)
    cache.registry.set("earth.resolution", 256)
    cache.update()
    builds: list[str] = []
    program = moderngl.Context.program

    def counted(self: moderngl.Context, *args: object, **kwargs: str) -> moderngl.Program:
        builds.append(kwargs["fragment_shader"])
        return program(self, *args, **kwargs)

    monkeypatch.setattr(moderngl.Context, "program", counted)
    # Halve the field: the old level would leave no land at all.
    edit(earth, "        sigma);\n    if (u_measure", "        sigma) * 0.5;\n    if (u_measure")
    cache.files_changed({earth})
    assert cache.update() == ["earth"]
    assert len(builds) == 1 and "sigma) * 0.5;" in builds[0]
    assert land_share(cache) == pytest.approx(0.32, abs=0.005)
    assert cache.problems() == []


def test_unused_measure_uniform_is_a_problem(cache: BakeCache, project: Project) -> None:
    earth = project.shaders / "textures" / "earth.glsl"
    edit(earth, "if (u_measure != 0) {", "if (false) {")
    cache.files_changed({earth})
    cache.update()
    assert any("u_measure is unused" in p.message for p in cache.problems())


def test_new_broken_pass_bakes_the_error_pattern(cache: BakeCache, project: Project) -> None:
    path = project.shaders / "textures" / "rings.glsl"
    path.write_text(
        "#version 330 core\n// @texture 128x64\nuniform int u_seed; // @param 0..9 = 1\n"
        "out vec4 f_color;\nvoid main() { f_color = vec4(nope); }\n"
    )
    assert cache.files_changed({path}) == {"rings"}
    assert cache.update() == ["rings"]
    image = cache.read("rings")
    assert image.shape == (64, 128, 4)  # the size its @texture line asks for
    magenta = (image[..., 0] == 255) & (image[..., 1] == 0) & (image[..., 2] == 255)
    assert 0.3 < magenta.mean() < 0.7
    assert any(p.path.endswith("rings.glsl") for p in cache.problems())
    path.unlink()
    cache.files_changed({path})
    assert "rings" not in cache.names
    with pytest.raises(SandboxError):
        cache.registry.spec("rings.seed")


def test_missing_seed_and_input_are_problems(cache: BakeCache, project: Project) -> None:
    path = project.shaders / "textures" / "glow.glsl"
    path.write_text(
        "#version 330 core\nuniform sampler2D u_src; // @input nothing\nout vec4 f_color;\n"
        "void main() { f_color = texture(u_src, vec2(0.5)); }\n"
    )
    cache.files_changed({path})
    assert cache.update() == ["glow"]
    messages = [p.message for p in cache.problems()]
    assert any("declares no seed" in m for m in messages)
    assert any("@input nothing" in m for m in messages)


def test_input_cycle_is_a_problem(cache: BakeCache, project: Project) -> None:
    folder = project.shaders / "textures"
    for name, other in (("ping", "pong"), ("pong", "ping")):
        (folder / f"{name}.glsl").write_text(
            f"#version 330 core\nuniform sampler2D u_in; // @input {other}\n"
            "uniform int u_seed; // @param 0..9 = 1\nout vec4 f_color;\n"
            "void main() { f_color = texture(u_in, vec2(0.5)); }\n"
        )
    cache.files_changed({folder / "ping.glsl", folder / "pong.glsl"})
    cache.update()
    assert any("cycle" in p.message for p in cache.problems())


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("// @texture 12 by 5\n", "WIDTHxHEIGHT"),
        ("// @texture 64x64 rgb9\n", "format"),
        ("uniform vec2 u_x; // @input stars\n", "@input must follow"),
        ("uniform float u_level; // @level share\nuniform int u_measure;\n", "no such parameter"),
        ("uniform float u_s; // @param 0..1\nuniform float u_l; // @level s\n", "u_measure"),
        ("uniform float u_a; // @param 0..1\nuniform float u_a2; // @param test.a 0..1\n", "twice"),
    ],
)
def test_parse_errors_name_the_line(text: str, message: str) -> None:
    with pytest.raises(SandboxError) as caught:
        parse_pass(text, Path("test.glsl"))
    assert message in caught.value.message
    assert caught.value.path == "test.glsl"


def test_parse_pass_reads_declarations() -> None:
    text = (
        "// @texture 256x64 rgba16f\n// @alpha data\nuniform sampler2D u_a; // @input stars\n"
        "uniform float u_share; // @param 0..1 = 0.3\nuniform float u_cut; // @level share\n"
        "uniform int u_measure;\n"
    )
    info = parse_pass(text, Path("demo.glsl"))
    assert (info.size, info.format, info.aspect) == ((256, 64), "rgba16f", 0.25)
    assert info.inputs == {"u_a": "stars"}
    assert info.alpha == "data"
    assert info.levels == {"u_cut": "demo.share"}
    assert [p.id for p in info.params] == ["demo.share"]
    assert info.resolution_spec.default == 256
    assert info.target_size(1024) == (1024, 256)


def test_textures_dict_is_live(cache: BakeCache, project: Project) -> None:
    live = cache.textures
    cache.registry.set("mars.resolution", 128)
    cache.update()
    assert live["mars"].size == (128, 64)  # the same dict object sees the new texture
    assert cache.size_of("mars") == (128, 64)
    (project.shaders / "textures" / "sun.glsl").unlink()
    assert "sun" not in cache.discover()
    assert "sun" not in live and "sun" not in cache.passes


def test_invalidate_all_rebakes_everything_once(cache: BakeCache) -> None:
    cache.invalidate_all()
    assert sorted(cache.update()) == sorted(cache.names)
    assert set(cache.bakes.values()) == {1}
    assert cache.update() == []
