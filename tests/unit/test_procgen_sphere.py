"""UV sphere, skydome, Bézier, Mesh helpers and OBJ round trip (pure numpy, no GL)."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.procgen.bezier import bernstein, bezier
from sandbox.procgen.mesh import (
    Mesh,
    MeshError,
    face_normals,
    open_edges,
    signed_volume,
    triangle_areas,
)
from sandbox.procgen.obj import ObjError, read_obj, write_obj
from sandbox.procgen.sphere import skydome, uv_sphere


@pytest.mark.parametrize(("stacks", "slices", "radius"), [(2, 3, 1.0), (16, 32, 2.5), (7, 11, 0.3)])
def test_uv_sphere_shape_and_counts(stacks: int, slices: int, radius: float) -> None:
    mesh = uv_sphere(stacks, slices, radius).validate()
    assert mesh.vertex_count == (stacks + 1) * (slices + 1)
    assert mesh.triangle_count == 2 * slices * (stacks - 1)
    assert np.allclose(np.linalg.norm(mesh.positions, axis=1), radius, atol=1e-5)


def test_uv_sphere_normals_are_normalized_positions() -> None:
    mesh = uv_sphere(12, 24, 3.0)
    expected = mesh.positions / np.linalg.norm(mesh.positions, axis=1, keepdims=True)
    assert np.allclose(mesh.normals, expected, atol=1e-6)


def test_uv_sphere_winding_faces_outwards_and_closes() -> None:
    mesh = uv_sphere(10, 20, 1.0)
    triangles = mesh.positions[mesh.indices]
    assert (triangle_areas(triangles) > 1e-5).all()
    facing = np.einsum("ij,ij->i", face_normals(triangles), triangles.mean(axis=1))
    assert (facing > 0).all()
    assert open_edges(mesh) == 0
    # The faceted volume approaches 4/3 π r³ from below.
    assert 0.9 * 4 / 3 * np.pi < signed_volume(mesh) < 4 / 3 * np.pi


def test_uv_sphere_uvs_run_zero_to_one_with_duplicated_seam() -> None:
    stacks, slices = 6, 8
    mesh = uv_sphere(stacks, slices)
    uv = mesh.uvs.reshape(stacks + 1, slices + 1, 2)
    assert np.allclose(uv[:, 0, 0], 0.0) and np.allclose(uv[:, -1, 0], 1.0)
    assert np.allclose(uv[0, :, 1], 1.0) and np.allclose(uv[-1, :, 1], 0.0)
    grid = mesh.positions.reshape(stacks + 1, slices + 1, 3)
    assert np.allclose(grid[:, 0], grid[:, -1], atol=1e-6)  # the seam column is a copy
    assert np.allclose(grid[0], [0.0, 1.0, 0.0]) and np.allclose(grid[-1], [0.0, -1.0, 0.0])


def test_skydome_faces_inwards() -> None:
    outside = uv_sphere(8, 16, 50.0)
    dome = skydome(8, 16, 50.0).validate()
    assert np.array_equal(dome.positions, outside.positions)
    assert np.allclose(dome.normals, -outside.normals)
    triangles = dome.positions[dome.indices]
    facing = np.einsum("ij,ij->i", face_normals(triangles), triangles.mean(axis=1))
    assert (facing < 0).all()
    assert signed_volume(dome) < 0 and open_edges(dome) == 0


@pytest.mark.parametrize(("stacks", "slices", "radius"), [(1, 8, 1.0), (4, 2, 1.0), (4, 8, 0.0)])
def test_uv_sphere_rejects_bad_arguments(stacks: int, slices: int, radius: float) -> None:
    with pytest.raises(MeshError):
        uv_sphere(stacks, slices, radius)


def test_bernstein_basis_is_a_partition_of_unity() -> None:
    t = np.linspace(0.0, 1.0, 17)
    for degree in (1, 2, 3, 5):
        basis = bernstein(degree, t)
        assert np.allclose(basis.sum(axis=1), 1.0)
        assert np.allclose(basis[0], np.eye(degree + 1)[0])


def test_bezier_hits_end_points_and_weights_pull_the_curve() -> None:
    t = np.linspace(0.0, 1.0, 11)
    control = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 2.0], [3.0, 0.0]])
    curve = bezier(control, t)
    assert np.allclose(curve[0], control[0]) and np.allclose(curve[-1], control[-1])
    heavier = bezier(control, t, [1.0, 4.0, 4.0, 1.0])
    assert heavier[5, 1] > curve[5, 1]  # heavier inner points bulge the middle outwards
    # With equal weights the cubic equals its closed form.
    s = t[:, None]
    closed = (1 - s) ** 3 * control[0] + 3 * (1 - s) ** 2 * s * control[1]
    closed += 3 * (1 - s) * s**2 * control[2] + s**3 * control[3]
    assert np.allclose(curve, closed)


def test_mesh_validate_catches_bad_data() -> None:
    good = uv_sphere(4, 6)
    bad_index = Mesh(good.positions, good.normals, good.uvs, good.indices + np.uint32(1000))
    nan = good.positions.copy()
    nan[3, 1] = np.nan
    long_normals = Mesh(good.positions, good.normals * 2, good.uvs, good.indices)
    for mesh in (bad_index, Mesh(nan, good.normals, good.uvs, good.indices), long_normals):
        with pytest.raises(MeshError):
            mesh.validate()
    with pytest.raises(MeshError):
        Mesh(good.positions.astype(np.float64), good.normals, good.uvs, good.indices).validate()


def test_interleaved_orders_columns_as_asked() -> None:
    mesh = uv_sphere(3, 5)
    data = mesh.interleaved("uvs", "positions")
    assert data.shape == (mesh.vertex_count, 5) and data.dtype == np.float32
    assert np.array_equal(data[:, :2], mesh.uvs) and np.array_equal(data[:, 2:], mesh.positions)
    assert mesh.interleaved().shape == (mesh.vertex_count, 8)
    with pytest.raises(MeshError):
        mesh.interleaved("part")  # a sphere has no part ids
    with pytest.raises(MeshError):
        mesh.interleaved("colour")


def test_obj_round_trip(tmp_path) -> None:
    mesh = uv_sphere(5, 7, 2.0)
    path = tmp_path / "sphere.obj"
    write_obj(mesh, path, "planet")
    text = path.read_text()
    assert "o planet" in text and text.count("\nf ") == mesh.triangle_count
    back = read_obj(path).validate()
    corners = mesh.indices.reshape(-1)
    assert back.triangle_count == mesh.triangle_count
    assert np.allclose(back.positions, mesh.positions[corners], atol=1e-6)
    assert np.allclose(back.normals, mesh.normals[corners], atol=1e-6)
    assert np.allclose(back.uvs, mesh.uvs[corners], atol=1e-6)


def test_read_obj_reports_the_bad_line(tmp_path) -> None:
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 x\n")
    with pytest.raises(ObjError) as info:
        read_obj(path)
    assert info.value.line == 2 and str(info.value).startswith(f"{path}:2:")
