"""The triangle mesh every generator returns, plus the helpers that build and check one.

Conventions: counter-clockwise winding seen from outside, unit normals, float32 attributes and
uint32 indices, ready for a VBO/IBO upload. Flat-shaded meshes do not share vertices between
triangles, so `positions` holds three rows per triangle and `indices` is just 0..N-1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.core.errors import SandboxError

ATTRIBUTE_WIDTHS = {"positions": 3, "normals": 3, "uvs": 2, "part": 1}
NORMAL_TOLERANCE = 1e-3


class MeshError(SandboxError):
    """A mesh whose arrays do not fit together (shape, dtype, range, NaN, normals)."""


@dataclass(frozen=True, eq=False)
class Mesh:
    """Vertex arrays and triangle indices.

    `part` (optional, uint8 per vertex) tells which ship part a vertex belongs to, so that a
    shader can pick its colour: 0 hull, 1 engine, 2 joint, 3 wing, 4 cockpit dome.
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    indices: np.ndarray
    part: np.ndarray | None = None

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])

    def validate(self) -> Mesh:
        """Check shapes, dtypes, finiteness, index range and unit normals; raise MeshError."""
        n = self.vertex_count
        expected = {
            "positions": (self.positions, (n, 3), np.float32),
            "normals": (self.normals, (n, 3), np.float32),
            "uvs": (self.uvs, (n, 2), np.float32),
        }
        if self.part is not None:
            expected["part"] = (self.part, (n,), np.uint8)
        for name, (array, shape, dtype) in expected.items():
            if array.shape != shape:
                raise MeshError(f"mesh {name}: shape {array.shape}, expected {shape}")
            if array.dtype != dtype:
                raise MeshError(f"mesh {name}: dtype {array.dtype}, expected {np.dtype(dtype)}")
            if array.dtype.kind == "f" and not np.isfinite(array).all():
                raise MeshError(f"mesh {name}: contains NaN or infinity")
        if self.indices.ndim != 2 or self.indices.shape[1] != 3:
            raise MeshError(f"mesh indices: shape {self.indices.shape}, expected (M, 3)")
        if self.indices.dtype != np.uint32:
            raise MeshError(f"mesh indices: dtype {self.indices.dtype}, expected uint32")
        if self.indices.size and int(self.indices.max()) >= n:
            raise MeshError(f"mesh indices: {int(self.indices.max())} out of range for {n}")
        lengths = np.linalg.norm(self.normals, axis=1)
        if lengths.size and np.abs(lengths - 1.0).max() > NORMAL_TOLERANCE:
            raise MeshError("mesh normals: not all of unit length")
        return self

    def interleaved(self, *attrs: str) -> np.ndarray:
        """Vertex attributes side by side as one float32 (N, k) array, in the order asked.

        Default order: positions, normals, uvs. `part` comes out as a float column.
        """
        names = attrs or ("positions", "normals", "uvs")
        columns = []
        for name in names:
            if name not in ATTRIBUTE_WIDTHS:
                raise MeshError(f"unknown mesh attribute {name!r}; use {sorted(ATTRIBUTE_WIDTHS)}")
            array = getattr(self, name)
            if array is None:
                raise MeshError(f"mesh has no {name!r} attribute")
            columns.append(np.asarray(array, dtype=np.float32).reshape(self.vertex_count, -1))
        return np.ascontiguousarray(np.concatenate(columns, axis=1))


def face_normals(triangles: np.ndarray) -> np.ndarray:
    """Unit normals of (T, 3, 3) triangles, by the right-hand rule (CCW is front)."""
    tri = np.asarray(triangles, dtype=np.float64)
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    return cross / np.maximum(length, 1e-30)


def triangle_areas(triangles: np.ndarray) -> np.ndarray:
    """Areas of (T, 3, 3) triangles."""
    tri = np.asarray(triangles, dtype=np.float64)
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def flat_mesh(triangles: np.ndarray, uvs: np.ndarray, part: np.ndarray | None = None) -> Mesh:
    """A flat-shaded Mesh from (T, 3, 3) corners, (T, 3, 2) uvs and an optional (T,) part id."""
    count = triangles.shape[0]
    normals = np.repeat(face_normals(triangles), 3, axis=0)
    return Mesh(
        positions=np.ascontiguousarray(triangles.reshape(-1, 3), dtype=np.float32),
        normals=normals.astype(np.float32),
        uvs=np.ascontiguousarray(uvs.reshape(-1, 2), dtype=np.float32),
        indices=np.arange(count * 3, dtype=np.uint32).reshape(count, 3),
        part=None if part is None else np.repeat(part.astype(np.uint8), 3),
    )


def mirror_triangles(triangles: np.ndarray, axis: int) -> np.ndarray:
    """Reflect (T, 3, 3) triangles across the plane `axis` = 0 and reverse their winding.

    A reflection turns counter-clockwise into clockwise; swapping two corners restores it.
    """
    out = triangles[:, ::-1].copy()
    out[..., axis] *= -1.0
    return out


def welded_triangles(mesh: Mesh, decimals: int = 5) -> np.ndarray:
    """(M, 3) vertex ids after merging vertices at the same rounded position."""
    rounded = np.round(mesh.positions.astype(np.float64), decimals) + 0.0  # -0.0 → 0.0
    _, ids = np.unique(rounded, axis=0, return_inverse=True)
    return ids.reshape(-1)[mesh.indices]


def open_edges(mesh: Mesh, decimals: int = 5) -> int:
    """How many directed edges (welded by position) lack exactly one opposite partner.

    Zero means the surface is closed, edge-manifold and consistently oriented: every edge is
    shared by exactly two triangles that traverse it in opposite directions.
    """
    tri = welded_triangles(mesh, decimals)
    tri = tri[(tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 2] != tri[:, 0])]
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    base = int(edges.max()) + 1 if edges.size else 1
    forward = edges[:, 0].astype(np.int64) * base + edges[:, 1]
    backward = edges[:, 1].astype(np.int64) * base + edges[:, 0]
    _, counts = np.unique(forward, return_counts=True)
    repeated = int((counts - 1).sum())
    partner = np.isin(forward, backward)
    return repeated + int((~partner).sum())


def signed_volume(mesh: Mesh) -> float:
    """Volume enclosed by a closed mesh; positive when its triangles face outwards."""
    tri = mesh.positions.astype(np.float64)[mesh.indices]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def unit_quad() -> Mesh:
    """Two triangles over [-1, 1]², facing +z, uv over [0, 1]² (the sun, shader objects)."""
    positions = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float32)
    return Mesh(
        positions=positions,
        normals=np.tile(np.array([0, 0, 1], dtype=np.float32), (4, 1)),
        uvs=(positions[:, :2] * 0.5 + 0.5).astype(np.float32),
        indices=np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32),
    )
