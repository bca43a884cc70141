"""Where each ship of a fleet is: formation slots, lift-off from a planet, per-ship jitter.

A fleet's frame: forward is +z, up is +y (`SHIP_FORWARD`); a slot's orientation is a yaw
(about y) and a pitch (about x) that turn +z towards the slot's facing. The ship meshes of
`sandbox.procgen.ships` have their nose on +y and are mirror-symmetric in x and z, so
`SHIP_BASIS` first turns a mesh's nose onto +z and its z axis onto +y. Matrices are row-major
numpy 4x4 with the translation in [:3, 3] (M @ column vector): the GL uploader transposes them
(`sandbox.render.camera.numpy_to_glm`). The model matrix is T · Rz · Ry · Rx · S, the thesis's
order: rotate about x, then y, then z, then translate.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from math import asin, atan2, ceil, degrees, pi, sqrt

import numpy as np

from sandbox.procgen.lcg import Lcg
from sandbox.timeline.state import FleetState, FormationState, ObjectState, PlanetState, Vec3

SHIP_FORWARD: Vec3 = (0.0, 0.0, 1.0)
# Mesh axes → fleet axes: x → −x, y (nose) → +z, z → +y; a proper rotation (det +1).
SHIP_BASIS = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
FORMATION_KINDS: tuple[str, ...] = ("grid", "v", "ring", "sphere", "scatter")
WOBBLE_HZ = 0.3
_RANDOMS_PER_SHIP = 7  # jitter xyz, tilt xyz, wobble phase


def euler_matrix(rotation_deg: np.ndarray) -> np.ndarray:
    """Rz · Ry · Rx for Euler degrees of shape (..., 3): returns (..., 3, 3)."""
    r = np.radians(np.asarray(rotation_deg, dtype=np.float64))
    cx, cy, cz = np.cos(r[..., 0]), np.cos(r[..., 1]), np.cos(r[..., 2])
    sx, sy, sz = np.sin(r[..., 0]), np.sin(r[..., 1]), np.sin(r[..., 2])
    m = np.empty((*r.shape[:-1], 3, 3))
    m[..., 0, 0] = cz * cy
    m[..., 0, 1] = cz * sy * sx - sz * cx
    m[..., 0, 2] = cz * sy * cx + sz * sx
    m[..., 1, 0] = sz * cy
    m[..., 1, 1] = sz * sy * sx + cz * cx
    m[..., 1, 2] = sz * sy * cx - cz * sx
    m[..., 2, 0] = -sy
    m[..., 2, 1] = cy * sx
    m[..., 2, 2] = cy * cx
    return m


def heading_to_euler(direction: Vec3) -> Vec3:
    """Euler degrees (x, y, 0) that turn SHIP_FORWARD (+z) towards `direction`."""
    x, y, z = direction
    length = sqrt(x * x + y * y + z * z)
    if length == 0.0:
        return (0.0, 0.0, 0.0)
    return (degrees(-asin(y / length)), degrees(atan2(x, z)), 0.0)


def _facing(directions: np.ndarray) -> np.ndarray:
    """(n, 3) directions → (n, 2) yaw, pitch in radians (see `heading_to_euler`)."""
    length = np.maximum(np.linalg.norm(directions, axis=1), 1e-12)
    yaw = np.arctan2(directions[:, 0], directions[:, 2])
    pitch = -np.arcsin(np.clip(directions[:, 1] / length, -1.0, 1.0))
    return np.stack([yaw, pitch], axis=1)


@lru_cache(maxsize=64)
def _randoms(seed: int, count: int) -> np.ndarray:
    """Uniform [0, 1) numbers per ship from the thesis's LCG, read-only: (count, 7)."""
    rng = Lcg(seed)
    values = np.array([rng.random() for _ in range(count * _RANDOMS_PER_SHIP)])
    values = values.reshape(count, _RANDOMS_PER_SHIP)
    values.flags.writeable = False
    return values


@lru_cache(maxsize=64)
def _lift_order(seed: int, count: int) -> np.ndarray:
    """Each ship's rank in the lift-off order, a seeded permutation of 0..count-1."""
    rng = Lcg(seed ^ 0x1F7)
    order = list(range(count))
    for i in range(count - 1, 0, -1):  # Fisher–Yates
        j = rng.integer(0, i)
        order[i], order[j] = order[j], order[i]
    ranks = np.empty(count)
    ranks[order] = np.arange(count)
    ranks.flags.writeable = False
    return ranks


def formation_slots(
    kind: str, count: int, spacing: float, radius: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Slot offsets (count, 3) in the fleet's frame and facings (count, 2: yaw, pitch rad).

    grid: rows of ceil(√n) side by side; v: a leader and two wings trailing behind; ring: a
    circle in the fleet's xz plane, ships facing its centre; sphere: a Fibonacci shell, ships
    facing its centre; scatter: a seeded cloud, all facing forward. Ring and sphere radius
    default to count · spacing / 2π; scatter's to spacing · ∛count.
    """
    i = np.arange(count, dtype=np.float64)
    facing = np.zeros((count, 2))
    if kind == "grid":
        cols = ceil(sqrt(count))
        rows = ceil(count / cols)
        col, row = i % cols, i // cols
        offsets = np.stack(
            [(col - (cols - 1) / 2) * spacing, 0 * i, ((rows - 1) / 2 - row) * spacing], axis=1
        )
    elif kind == "v":
        rank = np.ceil(i / 2)
        side = np.where(i % 2 == 1, -1.0, 1.0)
        offsets = np.stack([side * rank * spacing, 0 * i, -rank * spacing], axis=1)
    elif kind in ("ring", "sphere"):
        r = radius if radius > 0 else count * spacing / (2 * pi)
        if kind == "ring":
            angle = 2 * pi * i / count
            offsets = np.stack([r * np.cos(angle), 0 * i, r * np.sin(angle)], axis=1)
        else:
            y = 1 - 2 * (i + 0.5) / count
            ring = np.sqrt(1 - y * y)
            angle = pi * (3 - sqrt(5)) * i
            offsets = r * np.stack([ring * np.cos(angle), y, ring * np.sin(angle)], axis=1)
        facing = _facing(-offsets)
    elif kind == "scatter":
        r = radius if radius > 0 else spacing * count ** (1 / 3)
        u = _randoms(seed ^ 0x5CA7, count)
        direction = u[:, :3] * 2 - 1
        direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-9)
        offsets = direction * (r * np.cbrt(u[:, 3:4]))
    else:
        raise ValueError(f"unknown formation {kind!r}")  # validation keeps this unreachable
    return offsets, facing


def formation_layout(
    formation: FormationState, count: int, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Slots of a formation, blended from its previous one while `blend` < 1."""
    offsets, facing = formation_slots(
        formation.kind, count, formation.spacing, formation.radius, seed
    )
    if formation.previous is None or formation.blend >= 1.0:
        return offsets, facing
    old_offsets, old_facing = formation_layout(formation.previous, count, seed)
    b = formation.blend
    turn = (facing - old_facing + pi) % (2 * pi) - pi  # the short way round
    return old_offsets * (1 - b) + offsets * b, old_facing + turn * b


def fleet_instance_matrices(fleet: FleetState, planets: Mapping[str, ObjectState]) -> np.ndarray:
    """Every ship's model matrix, (count, 4, 4) float32, row-major (translation in [:3, 3]).

    A ship sits at its formation slot (fleet position + fleet rotation · slot offset), plus
    seeded jitter and wobble. While the fleet lifts off a planet of `planets`, each ship
    starts on the surface point under its slot and rises after its own seeded delay.
    """
    n = fleet.count
    u = _randoms(fleet.seed, n)
    offsets, facing = formation_layout(fleet.formation, n, fleet.seed)
    offsets = offsets + fleet.jitter * (u[:, 0:3] * 2 - 1)
    phase = 2 * pi * u[:, 6]
    offsets[:, 1] += fleet.wobble * np.sin(2 * pi * WOBBLE_HZ * fleet.time + phase)

    fleet_rotation = euler_matrix(np.array(fleet.rotation))
    slots = np.asarray(fleet.position) + offsets @ fleet_rotation.T

    ship_euler = np.zeros((n, 3))
    ship_euler[:, 0] = np.degrees(facing[:, 1])
    ship_euler[:, 1] = np.degrees(facing[:, 0])
    tilt = euler_matrix(fleet.tilt_jitter * (u[:, 3:6] * 2 - 1))
    rotations = fleet_rotation @ euler_matrix(ship_euler) @ tilt @ SHIP_BASIS

    positions = slots
    planet = planets.get(fleet.lift.planet) if fleet.lift.planet else None
    if isinstance(planet, PlanetState) and fleet.lift.progress < 1.0:
        positions = _lifted(fleet, planet, slots)

    m = np.zeros((n, 4, 4), dtype=np.float32)
    m[:, :3, :3] = rotations * fleet.scale
    m[:, :3, 3] = positions
    m[:, 3, 3] = 1.0
    return m


def _lifted(fleet: FleetState, planet: PlanetState, slots: np.ndarray) -> np.ndarray:
    """Ship positions between the surface under each slot and the slot itself."""
    centre = np.asarray(planet.position)
    outward = slots - centre
    outward /= np.maximum(np.linalg.norm(outward, axis=1, keepdims=True), 1e-9)
    # Rest on the ground rather than half sunk into it.
    surface = centre + outward * (planet.radius * planet.scale + 0.5 * fleet.scale)
    n = fleet.count
    stagger = min(max(fleet.lift.stagger, 0.0), 0.95)
    delay = stagger * _lift_order(fleet.seed, n) / max(n - 1, 1)
    p = np.clip((fleet.lift.progress - delay) / (1.0 - stagger), 0.0, 1.0)
    s = (p * p * (3 - 2 * p))[:, None]
    return surface * (1 - s) + slots * s
