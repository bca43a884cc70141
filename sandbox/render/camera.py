"""Matrices with PyGLM: model (rotate x, y, z, then translate), look-at view, perspective."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pyglm import glm


def model_matrix(
    position: Sequence[float], rotation_deg: Sequence[float], scale: float | Sequence[float] = 1.0
) -> glm.mat4:
    """Translation · Rz · Ry · Rx · Scale: rotations about x, then y, then z, then translation."""
    scale_vec = glm.vec3(scale) if isinstance(scale, (int, float)) else glm.vec3(*scale)
    m = glm.translate(glm.mat4(1.0), glm.vec3(*position))
    m = glm.rotate(m, glm.radians(rotation_deg[2]), glm.vec3(0, 0, 1))
    m = glm.rotate(m, glm.radians(rotation_deg[1]), glm.vec3(0, 1, 0))
    m = glm.rotate(m, glm.radians(rotation_deg[0]), glm.vec3(1, 0, 0))
    return glm.scale(m, scale_vec)


def view_matrix(
    position: Sequence[float], target: Sequence[float], up: Sequence[float] = (0, 1, 0)
) -> glm.mat4:
    return glm.lookAt(glm.vec3(*position), glm.vec3(*target), glm.vec3(*up))


def projection_matrix(fov_deg: float, aspect: float, near: float, far: float) -> glm.mat4:
    return glm.perspective(glm.radians(fov_deg), aspect, near, far)


def to_bytes(matrix: glm.mat4) -> bytes:
    """Column-major bytes, as GLSL's mat4 uniform expects."""
    return matrix.to_bytes()


def numpy_to_glm(matrices: np.ndarray) -> np.ndarray:
    """Row-major numpy model matrices (…, 4, 4) → column-major float32 data for GL upload."""
    return np.ascontiguousarray(np.swapaxes(matrices, -1, -2), dtype=np.float32)
