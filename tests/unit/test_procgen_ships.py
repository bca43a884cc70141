"""The seeded spaceship generator: validity, closedness, symmetry, determinism, parameters."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sandbox.core.errors import ParamError
from sandbox.core.params import Registry
from sandbox.procgen.lcg import Lcg
from sandbox.procgen.mesh import face_normals, open_edges, signed_volume, triangle_areas
from sandbox.procgen.obj import read_obj, write_obj
from sandbox.procgen.ships import (
    DOME,
    ENGINE,
    HULL,
    SHIP_PARAMS,
    WING,
    ShipSpec,
    generate_ship,
    ship_spec_from_params,
)

SEEDS = range(1, 51)


def _vertex_set(positions: np.ndarray) -> set[tuple[float, float, float]]:
    return {tuple(row) for row in (np.round(positions.astype(np.float64), 4) + 0.0).tolist()}


@pytest.fixture(scope="module")
def ships():
    return {seed: generate_ship(ShipSpec(seed=seed)) for seed in SEEDS}


def test_ships_are_valid_meshes(ships) -> None:
    for seed, mesh in ships.items():
        mesh.validate()
        assert mesh.part is not None and int(mesh.part.max()) <= DOME, seed
        assert HULL in mesh.part, seed
        triangles = mesh.positions[mesh.indices]
        extent = float(np.abs(mesh.positions).max())
        assert triangle_areas(triangles).min() > 1e-7 * extent**2, seed


def test_ships_have_flat_normals_perpendicular_to_their_faces(ships) -> None:
    for seed, mesh in ships.items():
        triangles = mesh.positions[mesh.indices]
        faces = face_normals(triangles)
        corner_normals = mesh.normals[mesh.indices]
        assert np.allclose(corner_normals, faces[:, None, :], atol=1e-4), seed
        edges = triangles[:, 1] - triangles[:, 0]
        assert np.abs(np.einsum("ij,ij->i", faces, edges)).max() < 1e-4, seed


def test_ships_are_closed_and_face_outwards(ships) -> None:
    for seed, mesh in ships.items():
        assert open_edges(mesh) == 0, seed
        assert signed_volume(mesh) > 0, seed


def test_ships_are_mirror_symmetric_in_x_and_z(ships) -> None:
    for seed, mesh in ships.items():
        vertices = _vertex_set(mesh.positions)
        for axis in (0, 2):
            mirrored = mesh.positions.copy()
            mirrored[:, axis] *= -1.0
            assert _vertex_set(mirrored) == vertices, (seed, axis)
        flipped = mesh.positions.copy()
        flipped[:, 1] *= -1.0  # the length axis is not a mirror axis: nose and tail differ
        assert _vertex_set(flipped) != vertices, seed


def test_generation_is_deterministic_per_seed(ships) -> None:
    for seed in (1, 7, 33):
        again = generate_ship(ShipSpec(seed=seed))
        assert np.array_equal(again.positions, ships[seed].positions)
        assert np.array_equal(again.part, ships[seed].part)


def test_different_seeds_give_different_ships(ships) -> None:
    shapes = {
        (m.triangle_count, round(float(np.abs(m.positions).max()), 4)) for m in ships.values()
    }
    assert len(shapes) > 0.8 * len(ships)
    kinds = {frozenset(np.unique(m.part).tolist()) for m in ships.values()}
    assert len(kinds) > 3  # the part mix varies, not only the sizes


def test_kind_weights_steer_the_part_mix() -> None:
    only_hulls = ShipSpec(weight_engine=0.0, weight_joint=0.0, weight_wing=0.0)
    for seed in range(1, 11):
        parts = set(np.unique(generate_ship(replace(only_hulls, seed=seed)).part).tolist())
        assert ENGINE not in parts and WING not in parts
    winged = ShipSpec(weight_hull=0.1, weight_engine=0.0, weight_joint=0.0, weight_wing=5.0)
    assert all(WING in generate_ship(replace(winged, seed=s)).part for s in range(1, 11))


def test_resolution_parameters_refine_the_mesh() -> None:
    coarse = generate_ship(ShipSpec(seed=5, sides=2, rings=1))
    fine = generate_ship(ShipSpec(seed=5, sides=6, rings=3))
    assert fine.triangle_count > 2 * coarse.triangle_count
    assert open_edges(fine) == 0 and open_edges(coarse) == 0


def test_ship_params_declare_every_spec_field() -> None:
    ids = [p.id for p in SHIP_PARAMS]
    assert len(ids) == len(set(ids)) and all(i.startswith("ships.") for i in ids)
    bake = {p.name for p in SHIP_PARAMS if p.kind == "bake"}
    assert all(p.uniform is None for p in SHIP_PARAMS if p.kind == "bake")
    # The generator's parameters only: colours and material are ship.frag's @param lines.
    assert all(p.kind == "bake" for p in SHIP_PARAMS)
    registry = Registry()
    registry.declare_all(SHIP_PARAMS)
    assert ship_spec_from_params(registry.group("ships")) == ShipSpec()
    read = set()
    for field_name, value in vars(ShipSpec()).items():
        read |= (
            {f"{field_name}_min", f"{field_name}_max"} if isinstance(value, tuple) else {field_name}
        )
    assert read == bake


def test_ship_spec_from_params_reads_values_and_seed() -> None:
    registry = Registry()
    registry.declare_all(SHIP_PARAMS)
    registry.set("ships.seed", 9)
    registry.set("ships.parts_max", 9)
    registry.set("ships.width_min", 0.5)
    spec = ship_spec_from_params(registry.group("ships"))
    assert spec.seed == 9 and spec.parts == (3, 9) and spec.width[0] == 0.5
    assert ship_spec_from_params(registry.group("ships"), seed=4).seed == 4
    assert generate_ship(spec).triangle_count > 0


NO_WEIGHTS = {f"weight_{kind}": 0.0 for kind in ("hull", "engine", "joint", "wing")}


@pytest.mark.parametrize(
    "values",
    [
        {"parts_min": 5, "parts_max": 2},
        {"taper_min": 0.0},
        NO_WEIGHTS,
        {"sides": 0},
        {"rib_max": 5.0},
    ],
)
def test_bad_specs_raise_param_error(values) -> None:
    with pytest.raises(ParamError):
        ship_spec_from_params(values)


def test_lcg_is_the_thesis_recurrence() -> None:
    rng = Lcg(123)
    state = rng.state
    assert rng.next_u32() == (1664525 * state + 1013904223) % 2**32
    draws = [Lcg(5).uniform(2.0, 3.0) for _ in range(3)]
    assert draws[0] == draws[1] == draws[2] and 2.0 <= draws[0] < 3.0
    rng = Lcg(8)
    ints = {rng.integer(1, 4) for _ in range(200)}
    assert ints == {1, 2, 3, 4}
    assert all(rng.pick([0.0, 1.0, 0.0]) == 1 for _ in range(50))


def test_ship_obj_round_trip(tmp_path, ships) -> None:
    mesh = ships[3]
    path = tmp_path / "ship.obj"
    write_obj(mesh, path, "ship3")
    assert "g ship3_hull" in path.read_text()
    back = read_obj(path).validate()
    assert np.allclose(back.positions, mesh.positions, atol=1e-6)
    assert np.allclose(back.normals, mesh.normals, atol=1e-6)
    assert open_edges(back) == 0
