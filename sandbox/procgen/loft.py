"""Lofting: a cross-section swept along y through a list of stations, as flat triangles.

A station is a y position and two radii (x and z). The section is a piece of a superellipse
around a centre in the x-z plane, between two angles, so that a generator can build just the
part of a solid that lies on one side of the mirror planes:

- a quarter (0..π/2 around the axis) for parts on the ship's axis,
- a half cut by z = 0 (0..π around a point on the x axis) for pods and fins off the axis,
- a half cut by x = 0 (-π/2..π/2 around a point on the z axis) for a dome above the hull.

The section's end points lie exactly on the cut planes, so the mirrored copies share those
edges and the whole is closed. A station whose radii are both zero is a point (a cap's tip);
only the first and last station may be one, and the fans there skip their degenerate halves.
Stations are ordered front (+y) to back; the winding then faces outwards as long as the
section runs counter-clockwise from +x towards +z.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

SNAP = 1e-12


@dataclass(frozen=True)
class Section:
    """Where and how much of a superellipse cross-section to sweep.

    `exponent` 1 gives an ellipse, 2 a diamond (sharp leading edges), below 1 a rounded box.
    """

    centre_x: float
    centre_z: float
    start: float
    end: float
    steps: int
    exponent: float = 1.0

    def unit_points(self) -> np.ndarray:
        """(steps + 1, 2) superellipse offsets (x, z) for unit radii."""
        angle = np.linspace(self.start, self.end, self.steps + 1)
        cos, sin = np.cos(angle), np.sin(angle)
        cos[np.abs(cos) < SNAP] = 0.0  # exact cut planes: cos(π/2) is not 0.0 in floats
        sin[np.abs(sin) < SNAP] = 0.0
        return np.stack(
            [
                np.sign(cos) * np.abs(cos) ** self.exponent,
                np.sign(sin) * np.abs(sin) ** self.exponent,
            ],
            axis=1,
        )


def loft(
    y: np.ndarray, rx: np.ndarray, rz: np.ndarray, section: Section
) -> tuple[np.ndarray, np.ndarray]:
    """Sweep `section` through stations (y, rx, rz); returns (T, 3, 3) corners, (T, 3, 2) uvs."""
    y, rx, rz = (np.asarray(a, dtype=np.float64) for a in (y, rx, rz))
    count = y.shape[0]
    unit = section.unit_points()
    columns = unit.shape[0]
    grid = np.empty((count, columns, 3))
    grid[..., 0] = section.centre_x + rx[:, None] * unit[None, :, 0]
    grid[..., 1] = y[:, None]
    grid[..., 2] = section.centre_z + rz[:, None] * unit[None, :, 1]
    tip = (rx == 0.0) & (rz == 0.0)
    if tip[1:-1].any():
        raise ValueError("loft: only the first and last station may be a tip")
    corners, uv = _template(count, columns, bool(tip[0]), bool(tip[-1]))
    return grid.reshape(-1, 3)[corners], uv


@lru_cache(maxsize=256)
def _template(count: int, columns: int, front_tip: bool, back_tip: bool):
    """Flat grid ids (T, 3) of the strip triangles and their uvs (T, 3, 2), shared read-only.

    Each quad between rings a and b is two triangles; the first vanishes when ring a is a tip,
    the second when ring b is. Ships repeat the same few grid sizes, hence the cache.
    """
    i, j = np.meshgrid(np.arange(count - 1), np.arange(columns - 1), indexing="ij")
    a, b = i * columns + j, (i + 1) * columns + j
    first = np.stack([a, a + 1, b + 1], axis=-1)
    second = np.stack([a, b + 1, b], axis=-1)
    keep_first = np.ones(count - 1, dtype=bool)
    keep_second = np.ones(count - 1, dtype=bool)
    keep_first[0] = not front_tip
    keep_second[-1] = not back_tip
    corners = np.concatenate([first[keep_first].reshape(-1, 3), second[keep_second].reshape(-1, 3)])
    u = np.linspace(0.0, 1.0, columns)
    v = np.linspace(0.0, 1.0, count)
    uv = np.stack(np.broadcast_arrays(u[None, :], v[:, None]), axis=-1).reshape(-1, 2)[corners]
    corners.setflags(write=False)
    uv.setflags(write=False)
    return corners, uv
