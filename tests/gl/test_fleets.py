"""Instanced fleets: draw calls per mesh, instance data, mesh cache, ship grid and OBJ export."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.core.params import Registry
from sandbox.core.project import Project, bundled_project_dir
from sandbox.procgen.ships import generate_ship, ship_spec_from_params
from sandbox.render.fleets import colour_variation, group_by_seed, instance_data
from sandbox.render.scene import SceneRenderer
from sandbox.render.ship_grid import render_ship_grid, write_ship_obj
from sandbox.timeline.formations import fleet_instance_matrices
from sandbox.timeline.state import (
    CameraState,
    FleetState,
    FormationState,
    LiftState,
    SceneRef,
    SunState,
    WorldState,
)

pytestmark = pytest.mark.gl

W, H = 160, 90


def fleet(
    count: int, seeds=(1, 2), id_="fleet", opacity=1.0, seed=3, spacing=0.5, scale=0.1
) -> FleetState:
    return FleetState(
        id=id_, type="fleet", position=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), scale=scale,
        opacity=opacity, visible=opacity > 0, seeds=tuple(seeds), count=count,
        formation=FormationState("grid", spacing), lift=LiftState(None), seed=seed, jitter=0.0,
        tilt_jitter=0.0, wobble=0.0, time=0.0,
    )  # fmt: skip


def world(*fleets: FleetState, camera=(0.0, 6.0, 8.0)) -> WorldState:
    return WorldState(
        time=0.0,
        scene=SceneRef(0, "test", 0.0, 10.0),
        camera=CameraState(camera, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 50.0),
        sun=SunState((0.3, 1.0, 0.4), 400.0, 20.0, 0.0),  # sun hidden: count fleet draws only
        music_start=None,
        objects={f.id: f for f in fleets},
    )


@pytest.fixture
def target(make_target):
    return make_target((W, H))


@pytest.fixture
def renderer(ctx):
    scene = SceneRenderer(ctx, Project(bundled_project_dir()), Registry(), {})
    # Small ship meshes keep 10,000 instances quick on llvmpipe.
    scene.registry.set("ships.sides", 1)
    scene.registry.set("ships.rings", 1)
    scene.registry.set("exhaust.intensity", 0.0)  # ship draws only: see test_particles.py
    scene.reload_all()
    assert scene.problems() == []
    yield scene
    scene.release()


def draw(renderer: SceneRenderer, fbo, state: WorldState) -> np.ndarray:
    fbo.use()
    renderer.render(state, (W, H))
    return np.frombuffer(fbo.read(components=3), dtype=np.uint8).reshape(H, W, 3)[::-1].copy()


def test_draw_calls_do_not_grow_with_instance_count(renderer, target):
    calls = {}
    for count in (10, 10_000):
        draw(renderer, target, world(fleet(count, seeds=(1, 2, 3))))
        assert renderer.stats.instances == count
        calls[count] = renderer.draw_calls
    assert calls[10] == calls[10_000] == 3  # one per distinct seed


def test_fleets_sharing_a_seed_share_its_draw_call(renderer, target):
    both = world(fleet(5, seeds=(7,), id_="a"), fleet(6, seeds=(7, 8), id_="b", seed=4))
    draw(renderer, target, both)
    assert renderer.stats.draw_calls == 2 and renderer.stats.instances == 11


def test_every_instance_is_drawn_where_its_matrix_puts_it(renderer, target):
    one = draw(renderer, target, world(fleet(1, seeds=(5,), spacing=3.0, scale=0.5)))
    four = draw(renderer, target, world(fleet(4, seeds=(5,), spacing=3.0, scale=0.5)))
    one_mask, four_mask = one.any(axis=2), four.any(axis=2)
    assert four_mask.sum() > 3 * one_mask.sum() > 0


def test_invisible_fleet_draws_nothing(renderer, target):
    image = draw(renderer, target, world(fleet(20, opacity=0.0)))
    assert renderer.draw_calls == 0 and not image.any()


def test_group_by_seed_assigns_ship_i_to_seed_i_mod_n():
    ships = fleet(7, seeds=(4, 9))
    groups = group_by_seed([ships], {})
    assert list(groups) == [4, 9]
    data = instance_data(ships, {})
    assert np.array_equal(groups[4], data[[0, 2, 4, 6]])
    assert np.array_equal(groups[9], data[[1, 3, 5]])
    # Column-major model matrices: the translation is the 4th column (floats 12..14).
    matrices = fleet_instance_matrices(ships, {})
    assert np.allclose(data[:, 12:15], matrices[:, :3, 3])
    assert np.all(data[:, 17] == 1.0)


def test_colour_variation_is_stable_and_spread():
    first = colour_variation(12, 1000)
    assert np.array_equal(first, colour_variation(12, 1000))
    assert not np.array_equal(first, colour_variation(13, 1000))
    assert first.min() >= 0.0 and first.max() < 1.0 and 0.4 < first.mean() < 0.6


def test_ship_mesh_regenerates_only_when_a_ship_parameter_changes(renderer, target):
    state = world(fleet(4, seeds=(1, 2)))
    draw(renderer, target, state)
    built = renderer.fleets.generated
    assert built == 2
    draw(renderer, target, state)
    renderer.registry.set("ships.hull_color", (1.0, 0.0, 0.0))  # a uniform: no rebuild
    draw(renderer, target, state)
    assert renderer.fleets.generated == built
    renderer.registry.set("ships.parts_max", 4)
    draw(renderer, target, state)
    assert renderer.fleets.generated == built + 2


def test_rejected_ship_parameters_are_reported_and_last_mesh_kept(renderer, target):
    state = world(fleet(3, seeds=(1,)))
    good = draw(renderer, target, state)
    renderer.registry.set("ships.length_min", 9.0)  # above length_max: an empty range
    broken = draw(renderer, target, state)
    assert any("length" in p.message for p in renderer.problems())
    assert np.array_equal(good, broken)
    renderer.registry.reset("ships.length_min")
    draw(renderer, target, state)
    assert renderer.problems() == []


def test_ship_grid_has_one_labelled_cell_per_seed(ctx):
    image = render_ship_grid(ctx, Registry(), [1, 2, 3], 64)
    assert image.size == (128, 128)
    pixels = np.asarray(image).astype(int)
    background = pixels[-1, -1]  # the empty fourth cell
    for x, y in ((0, 0), (64, 0), (0, 64)):
        cell = pixels[y : y + 64, x : x + 64]
        assert (np.abs(cell - background).sum(axis=2) > 60).sum() > 100  # a ship and a label
    assert (np.abs(pixels[64:, 64:] - background).sum(axis=2) == 0).all()
    assert ctx.error == "GL_NO_ERROR"


def test_grid_is_deterministic_and_seeds_differ(ctx):
    a = np.asarray(render_ship_grid(ctx, Registry(), [4, 5], 48))
    b = np.asarray(render_ship_grid(ctx, Registry(), [4, 5], 48))
    assert np.array_equal(a, b)
    assert not np.array_equal(a[:, :48], a[:, 48:96])


def test_ship_obj_matches_the_generated_mesh(tmp_path):
    registry = Registry()
    path = write_ship_obj(registry, 6, tmp_path / "ship.obj")
    mesh = generate_ship(ship_spec_from_params({}, seed=6))
    lines = path.read_text().splitlines()
    vertices = [list(map(float, line.split()[1:])) for line in lines if line.startswith("v ")]
    faces = [line for line in lines if line.startswith("f ")]
    assert len(vertices) == mesh.vertex_count and len(faces) == mesh.triangle_count
    assert np.allclose(vertices, mesh.positions, atol=1e-5)
    first = [int(corner.split("/")[0]) for corner in faces[0].split()[1:]]
    assert first == [int(i) + 1 for i in mesh.indices[0]]
    assert any(line.startswith("g hull") for line in lines)
