"""Easing curves: map an event's progress p ∈ [0, 1] to how far its value has moved.

Every curve satisfies f(0) = 0, f(1) = 1 and is monotone, so an event always starts exactly at
the channel's value and ends exactly at its target; `ease` pins both ends so that rounding in a
curve (cos(π/2) is not exactly 0) never leaves a channel a hair short of its target.
"""

from __future__ import annotations

from collections.abc import Callable
from math import cos, pi, sin

Easing = Callable[[float], float]


def linear(p: float) -> float:
    return p


def in_quad(p: float) -> float:
    return p * p


def out_quad(p: float) -> float:
    return 1.0 - (1.0 - p) * (1.0 - p)


def in_out_quad(p: float) -> float:
    return 2.0 * p * p if p < 0.5 else 1.0 - 2.0 * (1.0 - p) ** 2


def in_cubic(p: float) -> float:
    return p**3


def out_cubic(p: float) -> float:
    return 1.0 - (1.0 - p) ** 3


def in_out_cubic(p: float) -> float:
    return 4.0 * p**3 if p < 0.5 else 1.0 - 4.0 * (1.0 - p) ** 3


def in_sine(p: float) -> float:
    return 1.0 - cos(p * pi / 2.0)


def out_sine(p: float) -> float:
    return sin(p * pi / 2.0)


def in_out_sine(p: float) -> float:
    return 0.5 - 0.5 * cos(p * pi)


def smoothstep(p: float) -> float:
    return p * p * (3.0 - 2.0 * p)


def smootherstep(p: float) -> float:
    return p**3 * (p * (6.0 * p - 15.0) + 10.0)


EASINGS: dict[str, Easing] = {
    f.__name__: f
    for f in (
        linear,
        in_quad,
        out_quad,
        in_out_quad,
        in_cubic,
        out_cubic,
        in_out_cubic,
        in_sine,
        out_sine,
        in_out_sine,
        smoothstep,
        smootherstep,
    )
}


def ease(curve: Easing, p: float) -> float:
    """`curve(p)` with p clamped to [0, 1] and both ends exact."""
    if p <= 0.0:
        return 0.0
    if p >= 1.0:
        return 1.0
    return curve(p)
