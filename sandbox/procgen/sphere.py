"""UV spheres (meridians and parallels) for planets and clouds, and the inside-out skydome.

The polar axis is +y. Vertex rows run from the north pole (y = +r, v = 1) to the south pole
(y = -r, v = 0); each row has `slices + 1` vertices because the seam column is duplicated, so
u runs from 0 to 1 without wrapping. Pole rows keep one vertex per slice (each with its own u)
and the triangle fans at the poles skip the degenerate half of each quad.
"""

from __future__ import annotations

import numpy as np

from sandbox.procgen.mesh import Mesh, MeshError


def uv_sphere(stacks: int, slices: int, radius: float = 1.0) -> Mesh:
    """A smooth sphere seen from outside: `stacks` parallels bands, `slices` meridian bands."""
    if stacks < 2 or slices < 3:
        raise MeshError(f"uv_sphere needs stacks >= 2 and slices >= 3, got {stacks}, {slices}")
    if not radius > 0:
        raise MeshError(f"uv_sphere radius must be positive, got {radius}")
    v = np.linspace(1.0, 0.0, stacks + 1)
    u = np.linspace(0.0, 1.0, slices + 1)
    polar = (1.0 - v)[:, None] * np.pi  # 0 at the north pole
    azimuth = u[None, :] * 2.0 * np.pi
    sin_polar = np.sin(polar)
    sin_polar[[0, -1]] = 0.0  # exact poles, so welded checks see one point
    unit = np.stack(
        [
            sin_polar * np.cos(azimuth),
            np.broadcast_to(np.cos(polar), (stacks + 1, slices + 1)),
            -sin_polar * np.sin(azimuth),
        ],
        axis=-1,
    ).reshape(-1, 3)
    uvs = np.stack(np.broadcast_arrays(u[None, :], v[:, None]), axis=-1).reshape(-1, 2)
    return Mesh(
        positions=(unit * radius).astype(np.float32),
        normals=unit.astype(np.float32),
        uvs=uvs.astype(np.float32),
        indices=_grid_indices(stacks, slices),
    )


def skydome(stacks: int, slices: int, radius: float) -> Mesh:
    """A sphere seen from inside: same vertices as `uv_sphere`, inward normals, reversed winding."""
    sphere = uv_sphere(stacks, slices, radius)
    return Mesh(
        positions=sphere.positions,
        normals=-sphere.normals,
        uvs=sphere.uvs,
        indices=np.ascontiguousarray(sphere.indices[:, ::-1]),
    )


def _grid_indices(stacks: int, slices: int) -> np.ndarray:
    """Counter-clockwise (from outside) triangles of the (stacks+1) x (slices+1) vertex grid."""
    row = slices + 1
    i, j = np.meshgrid(np.arange(stacks), np.arange(slices), indexing="ij")
    a = i * row + j  # this row, this column
    b = a + row  # next row down
    upper = np.stack([a, b, a + 1], axis=-1)  # degenerate on the north pole row
    lower = np.stack([a + 1, b, b + 1], axis=-1)  # degenerate on the south pole row
    triangles = np.concatenate([upper[1:].reshape(-1, 3), lower[:-1].reshape(-1, 3)])
    return triangles.astype(np.uint32)
