"""The player's C generators against the Python ones they mirror: ships through the player's
`--obj SEED F.obj` face (the checked build), spheres through a small driver built with the same
sanitizers, since no player face writes a sphere.

Parity is by construction (same LCG, float64 maths, float32 storage), so the tolerances only
absorb last-bit differences between libm and numpy's math routines.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sandbox.procgen.mesh import Mesh
from sandbox.procgen.obj import read_obj, write_obj
from sandbox.procgen.ships import generate_ship, ship_spec_from_params
from sandbox.procgen.sphere import skydome, uv_sphere
from sandbox.release.compile import CHECKED_FLAGS, PLAYER_DIR, WARNINGS, find_gcc
from sandbox.release.devbuild import build_unpacked
from sandbox.release.inputs import load_inputs
from tests.player.conftest import SANITIZER_ENV, run_player

# The OBJ's 6 decimals round by 5e-7; parity by construction leaves at most a last float32 bit.
TOLERANCE = 1e-5
SEEDS = range(1, 51)
# Rounder sections, and enough parts and weight that necks, wings and engines show up: the
# release's own values (one or two parts) never make a neck.
TUNED = {
    "ships.sides": 8,
    "ships.parts_max": 6,
    "ships.weight_joint": 2.0,
    "ships.weight_wing": 2.0,
    "ships.weight_engine": 2.0,
}
# Parts, sub-segments and rings at their upper bounds: the C generator's fixed buffers, under
# ASan (one side per quarter keeps the mesh small; sections are allocated to size).
LIMITS = {
    "ships.parts_min": 12,
    "ships.parts_max": 12,
    "ships.segments_min": 8,
    "ships.segments_max": 8,
    "ships.rings": 8,
    "ships.sides": 1,
}


@pytest.fixture(scope="module")
def ship_values() -> dict:
    """The bundled release's ships.* values, as the player's data carries them."""
    return load_inputs(None).engine.registry.group("ships")


def _faces_and_groups(text: str) -> list[str]:
    """The OBJ's `f` and `g` lines: the triangles' corner ids and the part runs."""
    return [line for line in text.splitlines() if line.startswith(("f ", "g "))]


def _assert_same_ship(player: Path, seed: int, values: dict, tmp_path: Path) -> Mesh:
    """The player's OBJ of `seed` matches Python's mesh for `values`; returns the player's."""
    c_path, py_path = tmp_path / f"c_{seed}.obj", tmp_path / f"py_{seed}.obj"
    run_player(player, "--obj", str(seed), str(c_path))
    expected = generate_ship(ship_spec_from_params(values, seed=seed))
    write_obj(expected, py_path, f"ship_{seed}")
    got = read_obj(c_path)
    counts = (got.vertex_count, got.triangle_count)
    assert counts == (expected.vertex_count, expected.triangle_count), f"seed {seed}: counts"
    # read_obj unshares corners; a flat mesh's vertices are already unshared and in face order.
    assert np.array_equal(expected.indices.reshape(-1), np.arange(expected.vertex_count))
    for name in ("positions", "normals", "uvs"):
        error = np.abs(getattr(got, name) - getattr(expected, name)).max()
        assert error <= TOLERANCE, f"seed {seed}: {name} differ by {error}"
    c_faces = _faces_and_groups(c_path.read_text())
    assert c_faces == _faces_and_groups(py_path.read_text()), f"seed {seed}: faces or parts"
    return got


def test_player_ships_match_python(checked_player: Path, ship_values: dict, tmp_path: Path):
    for seed in SEEDS:
        _assert_same_ship(checked_player, seed, ship_values, tmp_path)


def test_player_obj_text_is_pythons(checked_player: Path, ship_values: dict, tmp_path: Path):
    """The file as a whole is write_obj's text: header, object name, groups, 6 decimals."""
    c_path, py_path = tmp_path / "c.obj", tmp_path / "py.obj"
    run_player(checked_player, "--obj", "7", str(c_path))
    write_obj(generate_ship(ship_spec_from_params(ship_values, seed=7)), py_path, "ship_7")
    c_lines, py_lines = c_path.read_text().splitlines(), py_path.read_text().splitlines()
    assert c_lines[:2] == py_lines[:2]
    assert [line.split()[0] for line in c_lines] == [line.split()[0] for line in py_lines]
    assert all(len(a) == len(b) for a, b in zip(c_lines, py_lines, strict=True))


def _tuned(values: dict, tuned: dict, tmp_path_factory: pytest.TempPathFactory):
    """A checked player built with `--set` for each of `tuned`, and the same values for Python."""
    sets = [f"{param_id}={value}" for param_id, value in tuned.items()]
    player = build_unpacked(tmp_path_factory.mktemp("tuned") / "intro", sets=sets, checked=True)
    python = {**values, **{param_id.split(".", 1)[1]: v for param_id, v in tuned.items()}}
    return player, python


def test_tuned_ship_parameters_change_both_alike(
    ship_values: dict, tmp_path_factory: pytest.TempPathFactory
):
    """A `--set ships.sides=8 ...` build makes the ships Python makes with those values."""
    player, tuned = _tuned(ship_values, TUNED, tmp_path_factory)
    work = tmp_path_factory.mktemp("tuned_obj")
    groups = set()
    for seed in range(1, 9):
        got = _assert_same_ship(player, seed, tuned, work)
        default = generate_ship(ship_spec_from_params(ship_values, seed=seed))
        assert got.triangle_count != default.triangle_count, f"seed {seed}: no change"
        groups |= {line for line in _faces_and_groups((work / f"c_{seed}.obj").read_text())
                   if line.startswith("g ")}  # fmt: skip
    labels = {line.rsplit("_", 1)[1] for line in groups}
    assert labels == {"hull", "engine", "joint", "wing", "dome"}


def test_ship_parameters_at_their_bounds(
    ship_values: dict, tmp_path_factory: pytest.TempPathFactory
):
    """12 parts of 8 sub-segments of 8 rings each: the same ship in C and Python."""
    player, limits = _tuned(ship_values, LIMITS, tmp_path_factory)
    _assert_same_ship(player, 1, limits, tmp_path_factory.mktemp("limits_obj"))


SPHERE_DRIVER = r"""
#include <stdio.h>
#include "procgen/sphere.h"
static int dump(const Mesh *m, const char *path) {
    FILE *f = fopen(path, "wb");
    if (!f) return 1;
    fwrite(m->positions, sizeof(float), 3 * (size_t)m->vertex_count, f);
    fwrite(m->normals, sizeof(float), 3 * (size_t)m->vertex_count, f);
    fwrite(m->uvs, sizeof(float), 2 * (size_t)m->vertex_count, f);
    fwrite(m->indices, sizeof(unsigned), 3 * (size_t)m->triangle_count, f);
    return fclose(f);
}
int main(int argc, char **argv) {
    Mesh sphere, dome, bad;
    if (argc != 3 || uv_sphere(&sphere, 128, 256, 1.0) || skydome(&dome, 16, 32, 1.0)) return 2;
    int status = dump(&sphere, argv[1]) | dump(&dome, argv[2]);
    mesh_free(&sphere);
    mesh_free(&dome);
    if (!uv_sphere(&bad, 1, 8, 1.0) || !skydome(&bad, 4, 8, 0.0)) return 3;
    return status;
}
"""


def _read_dump(path: Path, reference: Mesh) -> Mesh:
    n, t = reference.vertex_count, reference.triangle_count
    floats = np.fromfile(path, dtype=np.float32, count=8 * n)
    indices = np.fromfile(path, dtype=np.uint32, offset=32 * n)
    assert indices.size == 3 * t
    return Mesh(
        floats[: 3 * n].reshape(n, 3),
        floats[3 * n : 6 * n].reshape(n, 3),
        floats[6 * n :].reshape(n, 2),
        indices.reshape(t, 3),
    )


def test_spheres_match_python(tmp_path: Path):
    """uv_sphere(128, 256) as the planets use it and skydome(16, 32, 1) as the sky does."""
    driver, exe = tmp_path / "sphere_driver.c", tmp_path / "sphere_driver"
    driver.write_text(SPHERE_DRIVER)
    sources = [PLAYER_DIR / "procgen/sphere.c", PLAYER_DIR / "procgen/mesh.c"]
    command = [find_gcc(), *WARNINGS, *CHECKED_FLAGS, f"-I{PLAYER_DIR}", str(driver)]
    subprocess.run([*command, *map(str, sources), "-lm", "-o", str(exe)], check=True)
    result = subprocess.run(
        [str(exe), str(tmp_path / "sphere.bin"), str(tmp_path / "dome.bin")],
        capture_output=True,
        text=True,
        env={**os.environ, **SANITIZER_ENV},
    )
    assert result.returncode == 0, result.stderr
    assert "uv_sphere needs stacks >= 2" in result.stderr
    assert "radius must be positive" in result.stderr
    for name, expected in (("sphere", uv_sphere(128, 256)), ("dome", skydome(16, 32, 1.0))):
        got = _read_dump(tmp_path / f"{name}.bin", expected)
        assert np.array_equal(got.indices, expected.indices), name
        for attribute in ("positions", "normals", "uvs"):
            error = np.abs(getattr(got, attribute) - getattr(expected, attribute)).max()
            assert error <= 1e-6, f"{name} {attribute} differ by {error}"
