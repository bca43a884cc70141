"""Meshes on the GPU: one VBO and IBO per mesh, and its VAOs per program slot.

A moderngl VAO belongs to one program, so VAOs are cached by (slot name, generation): when a
slot swaps in a new program its generation bumps and the old VAO is released and rebuilt.
Attributes a program does not read (the compiler drops unused inputs) are skipped.
"""

from __future__ import annotations

from collections.abc import Sequence

import moderngl
import numpy as np

from sandbox.procgen.mesh import Mesh

ATTRIBUTE_NAMES = {"positions": "in_position", "normals": "in_normal", "uvs": "in_uv",
                   "part": "in_part"}  # fmt: skip
ATTRIBUTE_FORMATS = {"positions": "3f", "normals": "3f", "uvs": "2f", "part": "1f"}

# One buffer binding of a VAO: (buffer, moderngl format, attribute names...).
Binding = tuple


class GpuMesh:
    """A Mesh uploaded once; `vao()` builds (and caches) its vertex array for a program."""

    def __init__(
        self,
        ctx: moderngl.Context,
        mesh: Mesh,
        attributes: Sequence[str] = ("positions", "normals", "uvs"),
    ):
        self.ctx = ctx
        self.vertex_count = mesh.vertex_count
        self.triangle_count = mesh.triangle_count
        self.vbo = ctx.buffer(mesh.interleaved(*attributes).tobytes())
        self.ibo = ctx.buffer(np.ascontiguousarray(mesh.indices, dtype=np.uint32).tobytes())
        self.layout: Binding = (
            self.vbo,
            " ".join(ATTRIBUTE_FORMATS[a] for a in attributes),
            *(ATTRIBUTE_NAMES[a] for a in attributes),
        )
        self._vaos: dict[str, tuple[int, moderngl.VertexArray]] = {}

    def vao(
        self,
        slot: str,
        generation: int,
        program: moderngl.Program,
        extra: Sequence[Binding] = (),
    ) -> moderngl.VertexArray:
        """The VAO of this mesh (plus `extra` bindings, e.g. instance data) for a program.

        `slot`/`generation` identify the program; never a GL id, which GL reuses. The `extra`
        buffers must stay the same objects for a given slot (grow them with `orphan`).
        """
        cached = self._vaos.get(slot)
        if cached is not None and cached[0] == generation:
            return cached[1]
        if cached is not None:
            cached[1].release()
        read = [read_by(program, binding) for binding in (self.layout, *extra)]
        bindings = [binding for binding in read if len(binding) > 2]  # some attribute read
        vao = self.ctx.vertex_array(program, bindings, self.ibo, index_element_size=4)
        self._vaos[slot] = (generation, vao)
        return vao

    def release(self) -> None:
        for _, vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        self.vbo.release()
        self.ibo.release()


def read_by(program: moderngl.Program, binding: Binding) -> Binding:
    """`binding` with the attributes `program` does not read turned into padding.

    moderngl's `skip_errors` would do it too, but on Mesa it then leaves GL_INVALID_VALUE
    behind for a program that reads gl_VertexID or gl_InstanceID (listed as attributes)."""
    buffer, layout, *names = binding
    formats, kept = [], []
    per_instance = layout.endswith("/i")
    for part, name in zip(layout.removesuffix("/i").split(), names, strict=True):
        if isinstance(program.get(name, None), moderngl.Attribute):
            formats.append(part)
            kept.append(name)
        else:
            count, kind = int(part[:-1] or 1), part[-1]
            formats.append(f"{count * (2 if kind == 'd' else 1)}x4" if kind in "fiud" else part)
    return (buffer, " ".join(formats) + ("/i" if per_instance else ""), *kept)


class GrowingBuffer:
    """A dynamic buffer whose GL object stays the same while its size grows (for VAOs)."""

    def __init__(self, ctx: moderngl.Context, initial_bytes: int = 4096):
        self.capacity = max(initial_bytes, 16)
        self.buffer = ctx.buffer(reserve=self.capacity, dynamic=True)

    def write(self, data: np.ndarray) -> None:
        """Replace the contents with `data`; grows (doubling) when it does not fit."""
        raw = np.ascontiguousarray(data).tobytes()
        if len(raw) > self.capacity:
            while self.capacity < len(raw):
                self.capacity *= 2
            self.buffer.orphan(self.capacity)
        self.buffer.write(raw)

    def release(self) -> None:
        self.buffer.release()
