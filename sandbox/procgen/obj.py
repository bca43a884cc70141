"""Wavefront OBJ export and import of a Mesh (v, vt, vn and 1-based `f v/vt/vn` faces).

Export lets a person look at a generated ship in any 3D viewer; import exists so that tests
(and anyone comparing with another tool) can read a file back. The part ids are not part of
the OBJ format and are written as one `g` group per part run, which viewers show as objects.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sandbox.core.errors import SandboxError
from sandbox.procgen.mesh import Mesh

PART_GROUPS = ("hull", "engine", "joint", "wing", "dome")


class ObjError(SandboxError):
    """An OBJ file that cannot be read as a triangle mesh."""


def write_obj(mesh: Mesh, path: str | Path, name: str = "mesh") -> None:
    """Write `mesh` to `path` as an OBJ object called `name` (floats with 6 decimals)."""
    lines = [f"# intro sandbox: {mesh.vertex_count} vertices, {mesh.triangle_count} triangles"]
    lines.append(f"o {name}")
    lines.extend(_rows("v", mesh.positions))
    lines.extend(_rows("vt", mesh.uvs))
    lines.extend(_rows("vn", mesh.normals))
    one_based = mesh.indices.astype(np.int64) + 1
    faces = [" ".join(f"{i}/{i}/{i}" for i in tri) for tri in one_based.tolist()]
    if mesh.part is None:
        lines.extend(f"f {face}" for face in faces)
    else:
        group = None
        for face, part in zip(faces, mesh.part[mesh.indices[:, 0]].tolist(), strict=True):
            if part != group:
                group = part
                label = PART_GROUPS[part] if part < len(PART_GROUPS) else f"part{part}"
                lines.append(f"g {name}_{label}")
            lines.append(f"f {face}")
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def read_obj(path: str | Path) -> Mesh:
    """Read a triangle OBJ with v/vt/vn on every face corner into a Mesh (no part ids).

    Corners are unshared in the result: each face corner becomes its own vertex, which keeps
    flat-shaded meshes exact and needs no index reconciliation between v, vt and vn.
    """
    attributes: dict[str, list[list[float]]] = {"v": [], "vt": [], "vn": []}
    corners: list[tuple[int, int, int]] = []
    text = Path(path).read_text(encoding="utf-8")
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields or fields[0].startswith("#"):
            continue
        try:
            if fields[0] in attributes:
                attributes[fields[0]].append([float(x) for x in fields[1:]])
            elif fields[0] == "f":
                if len(fields) != 4:
                    raise ValueError("only triangles are supported")
                for corner in fields[1:]:
                    v, vt, vn = (int(i) - 1 for i in corner.split("/"))
                    corners.append((v, vt, vn))
        except ValueError as error:
            raise ObjError(f"cannot read {line.strip()!r}: {error}", path, number) from None
    ids = np.array(corners, dtype=np.int64).reshape(-1, 3)
    if (ids < 0).any():
        raise ObjError("relative (negative) or zero face indices are not supported", path)
    try:
        positions = np.array(attributes["v"], dtype=np.float32)[ids[:, 0]]
        uvs = np.array(attributes["vt"], dtype=np.float32)[ids[:, 1]]
        normals = np.array(attributes["vn"], dtype=np.float32)[ids[:, 2]]
    except IndexError:
        raise ObjError("a face refers to a missing v, vt or vn", path) from None
    count = ids.shape[0]
    return Mesh(positions, normals, uvs, np.arange(count, dtype=np.uint32).reshape(-1, 3))


def _rows(tag: str, array: np.ndarray) -> list[str]:
    return [f"{tag} " + " ".join(f"{x:.6f}" for x in row) for row in array.tolist()]
