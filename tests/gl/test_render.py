"""The scene renderer on llvmpipe at small sizes: lighting, sky, sun, clouds, errors, reloads."""

from __future__ import annotations

import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest

from sandbox.core.params import Registry
from sandbox.core.project import Project, bundled_project_dir
from sandbox.procgen.ships import SHIP_PARAMS
from sandbox.render.scene import SceneRenderer
from sandbox.timeline.state import (
    CameraState,
    PlanetState,
    SceneRef,
    SkydomeState,
    SunState,
    WorldState,
)

pytestmark = pytest.mark.gl

W, H = 160, 90
PLANET_FRAG = Path("shaders/objects/planet.frag")
COMMON = {"rotation": (0.0, 0.0, 0.0), "scale": 1.0, "opacity": 1.0, "visible": True}


def planet(id_: str = "mars", position=(0.0, 0.0, 0.0), radius=1.0, clouds=False) -> PlanetState:
    return PlanetState(
        id=id_, type="planet", position=position, texture=id_, radius=radius, clouds=clouds,
        **COMMON,
    )  # fmt: skip


def dome() -> SkydomeState:
    return SkydomeState(id="sky", type="skydome", position=(0.0, 0.0, 0.0), radius=500.0, **COMMON)


def world(*objects, sun=(1.0, 0.0, 0.0), camera=None, sun_opacity=0.0, time=0.0) -> WorldState:
    cam = camera or CameraState((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 45.0)
    return WorldState(
        time=time,
        scene=SceneRef(0, "test", 0.0, 10.0),
        camera=cam,
        sun=SunState(sun, 400.0, 20.0, sun_opacity),
        music_start=None,
        objects={o.id: o for o in objects},
    )


def solid(ctx, rgba: tuple[int, int, int, int], size=(4, 2)):
    return ctx.texture(size, 4, bytes(rgba) * (size[0] * size[1]))


@pytest.fixture
def target(make_target):
    return make_target((W, H))


def draw(renderer: SceneRenderer, fbo, state: WorldState) -> np.ndarray:
    fbo.use()
    renderer.render(state, (W, H))
    return np.frombuffer(fbo.read(components=3), dtype=np.uint8).reshape(H, W, 3)[::-1].copy()


def make(ctx, textures=None, root: Path | None = None) -> SceneRenderer:
    project = Project(root or bundled_project_dir())
    renderer = SceneRenderer(ctx, project, Registry(), textures or {})
    renderer.reload_all()
    assert renderer.problems() == []
    return renderer


def luminance(pixels: np.ndarray) -> np.ndarray:
    return pixels.astype(np.float64).mean(axis=2)


@pytest.mark.parametrize("sun_x", [1.0, -1.0])
def test_planet_is_brighter_on_the_side_facing_the_light(ctx, target, sun_x):
    renderer = make(ctx)
    image = luminance(draw(renderer, target, world(planet(), sun=(sun_x, 0.0, 0.0))))
    row = image[H // 2]
    left, right = row[W // 2 - 25 : W // 2 - 5].mean(), row[W // 2 + 5 : W // 2 + 25].mean()
    lit, dark = (right, left) if sun_x > 0 else (left, right)
    assert lit > 100 and lit > 4 * dark
    assert image[2, 2] == 0  # no dome: black space
    renderer.release()


def test_same_world_gives_identical_pixels(ctx, target):
    renderer = make(ctx, {"sky": solid(ctx, (30, 40, 90, 255))})
    state = world(dome(), planet(), planet("earth", (1.5, 0.5, -2.0), clouds=True), sun_opacity=1)
    first = draw(renderer, target, state)
    second = draw(renderer, target, state)
    assert np.array_equal(first, second)
    renderer.release()


def test_skydome_samples_the_sky_texture_behind_everything(ctx, target):
    renderer = make(ctx, {"sky": solid(ctx, (20, 60, 200, 255))})
    image = draw(renderer, target, world(dome(), planet()))
    assert tuple(image[3, 3]) == (20, 60, 200)
    centre = image[H // 2, W // 2].astype(int)
    assert abs(centre[2] - 200) > 20  # the planet is in front of the dome
    renderer.release()


def test_sun_billboard_shows_in_the_sky_and_planets_hide_it(ctx, target):
    renderer = make(ctx, {"sun": solid(ctx, (255, 230, 180, 255))})
    towards = (0.0, 0.0, -1.0)  # straight ahead of the camera, behind the planet
    free = luminance(draw(renderer, target, world(sun=towards, sun_opacity=1.0)))
    assert free[H // 2, W // 2] > 200
    hidden = luminance(draw(renderer, target, world(planet(), sun=towards, sun_opacity=1.0)))
    assert hidden[H // 2, W // 2] < free[H // 2, W // 2] / 2
    renderer.release()


def test_cloud_shell_blends_over_the_planet_and_spins(ctx, target):
    alpha = np.zeros((8, 16, 4), dtype=np.uint8)
    alpha[..., :3] = 255
    alpha[:, 8:, 3] = 255  # clouds on the half facing the camera (u 0.5..1); spin moves them
    clouds = ctx.texture((16, 8), 4, alpha.tobytes())
    renderer = make(ctx, {"earth": solid(ctx, (0, 0, 255, 255)), "clouds": clouds})
    lit = (0.0, 0.0, 1.0)  # light from the camera
    bare = draw(renderer, target, world(planet("earth"), sun=lit))
    cloudy = draw(renderer, target, world(planet("earth", clouds=True), sun=lit))
    later = draw(renderer, target, world(planet("earth", clouds=True), sun=lit, time=60.0))
    assert cloudy[..., 0].astype(int).sum() > bare[..., 0].astype(int).sum() + 1000
    assert not np.array_equal(cloudy, later)
    renderer.registry.set("clouds.opacity", 0.0)
    clear = draw(renderer, target, world(planet("earth", clouds=True), sun=lit))
    assert np.array_equal(clear, bare)
    renderer.release()


def copy_project(tmp_path: Path) -> Path:
    shutil.copytree(bundled_project_dir() / "shaders", tmp_path / "shaders")
    return tmp_path


def test_broken_shader_keeps_last_good_program_and_reports_file_line(ctx, target, tmp_path):
    root = copy_project(tmp_path)
    renderer = make(ctx, root=root)
    good = draw(renderer, target, world(planet()))
    frag = root / "shaders" / "objects" / "planet.frag"
    text = frag.read_text()
    frag.write_text(text.replace("vec3 N = normalize(v_normal);", "vec3 N = normalize(v_normal)"))
    assert renderer.files_changed({frag})
    while renderer.programs.queued:  # built in the background, tried one a frame
        assert np.array_equal(draw(renderer, target, world(planet())), good)
    problems = renderer.problems()
    assert problems and problems[0].path.endswith("objects/planet.frag") and problems[0].line > 0
    assert np.array_equal(draw(renderer, target, world(planet())), good)
    frag.write_text(text)
    assert renderer.files_changed({frag})
    while renderer.programs.queued:
        draw(renderer, target, world(planet()))
    assert renderer.problems() == []
    renderer.release()


def swaps_frame_by_frame(renderer, target, root: Path) -> tuple[list[str], list[list[str]]]:
    """Save planet.frag (a new constant) and draw until every program reading it swapped:
    the readers, and which of them had swapped after each frame."""
    slots = renderer.programs.slots
    readers = [name for name, slot in slots.items() if slot.uses(root / PLANET_FRAG)]
    assert len(readers) >= 2, readers
    before = {name: slots[name].generation for name in readers}
    frag = root / PLANET_FRAG
    frag.write_text(frag.read_text().replace("0.25 * detail", "0.5 * detail"))
    assert renderer.files_changed({frag})  # routed at the top of a frame, as the window does
    draw(renderer, target, world(planet()))  # that frame
    swapped = [[n for n in readers if slots[n].generation > before[n]]]
    while renderer.programs.queued:
        draw(renderer, target, world(planet()))  # the next frames
        swapped.append([n for n in readers if slots[n].generation > before[n]])
    return readers, swapped


def test_a_save_builds_in_the_background_and_swaps_one_a_frame(ctx, target, tmp_path):
    """planet.frag is three programs (planet, clouds, the shadow caster): the save's frame
    draws with the last good ones (their texts are on the worker), then each frame swaps at
    most one more, until all have."""
    root = copy_project(tmp_path)
    renderer = make(ctx, root=root)
    readers, swapped = swaps_frame_by_frame(renderer, target, root)
    counts = [len(names) for names in swapped]
    assert counts[0] == 0 and counts[-1] == len(readers), swapped
    assert all(0 <= b - a <= 1 for a, b in itertools.pairwise(counts)), swapped
    assert renderer.problems() == []
    renderer.release()


def test_without_background_builds_a_save_rebuilds_one_a_frame(ctx, target, tmp_path):
    """The GL thread's own path: the save builds one program at once, each frame one more."""
    root = copy_project(tmp_path)
    renderer = make(ctx, root=root)
    renderer.programs.background_builds = False
    readers, swapped = swaps_frame_by_frame(renderer, target, root)
    assert [len(names) for names in swapped] == list(range(1, len(readers) + 1)), swapped
    assert renderer.problems() == []
    renderer.release()


def test_slot_that_never_compiled_draws_the_magenta_stand_in(ctx, target, tmp_path):
    root = copy_project(tmp_path)
    (root / "shaders" / "objects" / "planet.vert").write_text("#version 330\nnot glsl\n")
    renderer = SceneRenderer(ctx, Project(root), Registry(), {})
    renderer.reload_all()
    assert any(p.path.endswith("planet.vert") for p in renderer.problems())
    disc = draw(renderer, target, world(planet()))[H // 2 - 10 : H // 2 + 10, W // 2 - 10 : W // 2]
    magenta = (disc[..., 0] > 200) & (disc[..., 1] < 50) & (disc[..., 2] > 200)
    assert magenta.any()
    renderer.release()


def test_included_file_change_reloads_only_the_slots_that_use_it(ctx, tmp_path):
    root = copy_project(tmp_path)
    renderer = make(ctx, root=root)
    slots = renderer.programs.slots
    before = {name: slot.compiles for name, slot in slots.items()}
    phong = root / "shaders" / "lib" / "phong.glsl"
    phong.write_text(phong.read_text() + "\n// touched\n")
    assert renderer.files_changed({phong})
    while renderer.programs.build_next():  # one a frame in the window
        pass
    recompiled = {name for name, slot in slots.items() if slot.compiles > before[name]}
    # The shadow map's caster slots compile planet.frag and ship.frag too.
    assert recompiled == {"planet", "clouds", "ship", "atmosphere", "planet_caster", "ship_caster"}
    assert not renderer.files_changed({root / "shaders" / "textures" / "earth.glsl"})
    renderer.release()


def test_param_specs_include_the_ship_generator_and_have_unique_ids():
    specs = SceneRenderer.param_specs()
    ids = [s.id for s in specs]
    assert len(ids) == len(set(ids))
    assert {s.id for s in SHIP_PARAMS} <= set(ids)
    for needed in ("mars.relief", "earth.detail_freq", "earth.shininess", "clouds.spin",
                   "sun.billboard_size", "light.color", "light.ambient"):  # fmt: skip
        assert needed in ids


def test_relief_parameter_changes_the_planet_outline(ctx, target):
    renderer = make(ctx)
    flat = (0.0, 0.0, 1.0)
    renderer.registry.set("mars.atmosphere", (0.0, 0.0, 0.0))  # its glow would hide the outline
    renderer.registry.set("mars.relief", 0.0)
    renderer.registry.set("mars.detail", 0.0)
    smooth = luminance(draw(renderer, target, world(planet(), sun=flat))) > 0
    renderer.registry.set("mars.relief", 0.15)
    bumpy = luminance(draw(renderer, target, world(planet(), sun=flat))) > 0
    assert (smooth != bumpy).sum() > 20
    renderer.release()
