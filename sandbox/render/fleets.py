"""Instanced fleets: one draw call per distinct ship mesh, whatever the number of ships.

Every ship of every visible fleet is grouped by its mesh seed; each group has one instance
buffer (per ship: model matrix as 16 floats column-major, a colour variation in [0, 1) and its
fleet's opacity) and is drawn with `instances=n`. Ship meshes are generated on demand and cached
by (seed, ship generator parameters), so changing a ship parameter regenerates only then.

Ship meshes are used as the generator makes them (nose +y, a few units long): the fleet's
matrices (`fleet_instance_matrices`) turn them into the fleet's frame and apply its scale.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import moderngl
import numpy as np

from sandbox.core.errors import Problem, SandboxError
from sandbox.core.params import Registry
from sandbox.procgen.ships import SHIP_PARAMS, generate_ship, ship_spec_from_params
from sandbox.render.camera import numpy_to_glm
from sandbox.render.frame import Frame, Programs, set_uniforms
from sandbox.render.meshes import GpuMesh, GrowingBuffer
from sandbox.timeline.formations import fleet_instance_matrices
from sandbox.timeline.state import FleetState, ObjectState

INSTANCE_FLOATS = 18  # mat4, variation, opacity
INSTANCE_LAYOUT = ("16f 1f 1f/i", "in_model", "in_variation", "in_opacity")

_GENERATOR_IDS = tuple(s.id for s in SHIP_PARAMS if s.kind == "bake" and s.id != "ships.seed")


def colour_variation(seed: int, count: int) -> np.ndarray:
    """A stable value in [0, 1) per ship of a fleet (an integer hash of seed and index)."""
    x = np.arange(count, dtype=np.uint64) + np.uint64(seed & 0xFFFFFFFF) * np.uint64(0x9E3779B1)
    x = (x ^ (x >> np.uint64(15))) * np.uint64(0x2C1B3C6D) & np.uint64(0xFFFFFFFF)
    x = (x ^ (x >> np.uint64(12))) * np.uint64(0x297A2D39) & np.uint64(0xFFFFFFFF)
    x = x ^ (x >> np.uint64(15))
    return (x & np.uint64(0xFFFFFF)).astype(np.float64) / float(1 << 24)


def instance_data(fleet: FleetState, objects: Mapping[str, ObjectState]) -> np.ndarray:
    """(count, 18) float32 per-ship data of one fleet, in ship order."""
    data = np.empty((fleet.count, INSTANCE_FLOATS), dtype=np.float32)
    matrices = numpy_to_glm(fleet_instance_matrices(fleet, objects))
    data[:, :16] = matrices.reshape(fleet.count, 16)
    data[:, 16] = colour_variation(fleet.seed, fleet.count)
    data[:, 17] = min(max(fleet.opacity, 0.0), 1.0)
    return data


@lru_cache(maxsize=256)
def seed_indices(seeds: tuple[int, ...], count: int) -> tuple[tuple[int, np.ndarray | None], ...]:
    """(seed, ship indices) per distinct seed of a fleet; None stands for "every ship"."""
    distinct = list(dict.fromkeys(seeds))
    if len(distinct) == 1:
        return ((int(distinct[0]), None),)
    per_ship = np.asarray(seeds)[np.arange(count) % len(seeds)]
    return tuple((int(seed), np.flatnonzero(per_ship == seed)) for seed in distinct)


def group_by_seed(
    fleets: list[FleetState], objects: Mapping[str, ObjectState]
) -> dict[int, np.ndarray]:
    """Instance data of all ships of all fleets, grouped by mesh seed (first-seen order)."""
    parts: dict[int, list[np.ndarray]] = {}
    for fleet in fleets:
        if fleet.count <= 0 or not fleet.seeds:
            continue
        data = instance_data(fleet, objects)
        for seed, indices in seed_indices(fleet.seeds, fleet.count):
            parts.setdefault(seed, []).append(data if indices is None else data[indices])
    return {seed: np.concatenate(chunks) if len(chunks) > 1 else chunks[0]
            for seed, chunks in parts.items()}  # fmt: skip


@dataclass
class _Batch:
    """A ship mesh on the GPU and its instance buffer; `key` = (seed, generator values)."""

    key: tuple
    mesh: GpuMesh
    instances: GrowingBuffer

    def release(self) -> None:
        self.mesh.release()
        self.instances.release()


class FleetRenderer:
    """Draws fleets with instancing; keeps ship meshes while the ship parameters stay put."""

    def __init__(self, ctx: moderngl.Context, programs: Programs, registry: Registry):
        self.ctx = ctx
        self.programs = programs
        self.registry = registry
        programs.add("ship", "ship")  # its colours and material: @param lines of ship.frag
        self._batches: dict[int, _Batch] = {}
        self._failed: dict[int, tuple[tuple, Problem]] = {}  # seed → (key, why): not retried
        self.problems: list[Problem] = []
        self.instances = 0
        self.triangles = 0
        self.generated = 0  # ship meshes built so far (for tests and stats)

    def _generator_values(self) -> tuple:
        return tuple(self.registry.values.get(i) for i in _GENERATOR_IDS)

    def batch(self, seed: int, values: tuple | None = None) -> _Batch | None:
        """The mesh and buffer of `seed` for the current ship parameters (built if needed).

        `values` are `_generator_values()` when the caller already has them. A parameter set
        the generator rejects is reported and the last good mesh is kept.
        """
        values = values if values is not None else self._generator_values()
        key = (seed, values)
        old = self._batches.get(seed)
        if old is not None and old.key == key:
            return old
        failed = self._failed.get(seed)
        if failed is None or failed[0] != key:
            try:
                group = {i.split(".", 1)[1]: v for i, v in zip(_GENERATOR_IDS, values, strict=True)}
                mesh = generate_ship(ship_spec_from_params(group, seed=seed))
            except SandboxError as exc:
                failed = self._failed[seed] = (key, exc.problem)
            else:
                failed = None
                self._failed.pop(seed, None)
        if failed is not None:
            if failed[1] not in self.problems:
                self.problems.append(failed[1])
            return old
        self.generated += 1
        gpu = GpuMesh(self.ctx, mesh, ("positions", "normals", "part"))
        if old is not None:
            old.mesh.release()
            old.key, old.mesh = key, gpu
            return old
        batch = _Batch(key, gpu, GrowingBuffer(self.ctx))
        self._batches[seed] = batch
        return batch

    def draw(
        self,
        frame: Frame,
        fleets: list[FleetState],
        objects: Mapping[str, ObjectState],
        slot: str = "ship",
    ) -> int:
        """Every ship of `fleets`; returns the number of draw calls (one per distinct seed).
        `slot`: another program over the same vertices (the shadow map's "ship_caster")."""
        self.problems = []
        self.instances = self.triangles = 0
        groups = group_by_seed(fleets, objects)
        if not groups:
            return 0
        return self.draw_groups(frame, groups, slot)

    def draw_groups(
        self, frame: Frame, groups: Mapping[int, np.ndarray], slot: str = "ship"
    ) -> int:
        """Draw prepared instance data (seed → (n, 18) float32); returns the draw calls."""
        program, key, generation, is_error = self.programs.use(slot)
        set_uniforms(program, frame.uniforms)
        calls = 0
        values = self._generator_values()
        for seed, data in groups.items():
            batch = self.batch(seed, values)
            if batch is None or len(data) == 0:
                continue
            if is_error:
                # The stand-in reads no instance data: one ship at the first slot says enough.
                first = np.asarray(data[0, :16], dtype=np.float32).tobytes()
                set_uniforms(program, {"u_model": first})
                batch.mesh.vao(key, generation, program).render()
            else:
                batch.instances.write(data)
                extra = [(batch.instances.buffer, *INSTANCE_LAYOUT)]
                vao = batch.mesh.vao(key, generation, program, extra)
                self.programs.drawing(key, vao)
                vao.render(instances=len(data))
            calls += 1
            self.instances += len(data)
            self.triangles += batch.mesh.triangle_count * len(data)
        return calls

    def release(self) -> None:
        for batch in self._batches.values():
            batch.release()
        self._batches.clear()
