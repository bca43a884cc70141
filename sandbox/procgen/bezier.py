"""Bézier curves through Bernstein polynomials, with a weight on every control point.

With weights the curve is rational: C(t) = Σ w_i P_i B_i(t) / Σ w_i B_i(t). Raising a weight
pulls the curve towards its control point, which is how the ship generator bulges a hull or
tapers an engine with a single number instead of moving points in 3D (thesis 4.1.4).
"""

from __future__ import annotations

from math import comb

import numpy as np

from sandbox.core.errors import SandboxError


def bernstein(degree: int, t: np.ndarray) -> np.ndarray:
    """Bernstein basis B_{i,degree}(t) for every t: shape (len(t), degree + 1)."""
    t = np.asarray(t, dtype=np.float64)[:, None]
    i = np.arange(degree + 1)[None, :]
    coefficients = np.array([comb(degree, k) for k in range(degree + 1)], dtype=np.float64)
    return coefficients * t**i * (1.0 - t) ** (degree - i)


def bezier(
    control: np.ndarray | list, t: np.ndarray, weights: np.ndarray | list | None = None
) -> np.ndarray:
    """Points of the (rational) Bézier curve at parameters `t`.

    `control` is (n,) for a scalar profile or (n, d) for points; `weights` (n,) default to 1.
    Returns (len(t),) or (len(t), d) to match.
    """
    points = np.asarray(control, dtype=np.float64)
    if points.ndim not in (1, 2) or points.shape[0] < 2:
        raise SandboxError(f"bezier needs at least 2 control points, got shape {points.shape}")
    w = np.ones(points.shape[0]) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != (points.shape[0],) or not (w > 0).all():
        raise SandboxError("bezier weights must be positive, one per control point")
    basis = bernstein(points.shape[0] - 1, t) * w[None, :]
    basis /= basis.sum(axis=1, keepdims=True)
    return basis @ points
