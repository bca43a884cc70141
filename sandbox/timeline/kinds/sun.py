"""The sun: global; its position gives the light's direction (sandbox/render/sky.py)."""

from __future__ import annotations

import math
from typing import Any

from sandbox.timeline.kinds.base import Field, ObjectKind

SUN_DIRECTION = (0.0, 0.2, -1.0)
SUN_DISTANCE = 100.0


def _declare(object_id: str, v: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    initial = {k: v[k] for k in ("opacity",) if v[k] is not None}
    if v["size"] is not None:
        initial["scale"] = v["size"]
    if v["position"] is not None:
        initial["position"] = v["position"]
    elif v["direction"] is not None or v["distance"] is not None:
        direction = v["direction"] or SUN_DIRECTION
        distance = v["distance"] or SUN_DISTANCE
        length = math.hypot(*direction)  # squares of 1e-200 would underflow to 0
        initial["position"] = tuple(c * distance / length for c in direction)
    return initial, {}


SUN = ObjectKind(
    "sun",
    fields={
        "direction": Field("vec3", nonzero=True),
        "position": Field("vec3", nonzero=True),
        "distance": Field("number", low=1e-6),
        "size": Field("number", low=0.0),
        "opacity": Field("number", low=0.0, high=1.0),
    },
    channels={"position": (0.0, 20.0, -100.0), "scale": 4.0, "opacity": 1.0},
    declare=_declare,
    is_global=True,
    exclusive=("direction", "position"),
    default_id=True,
)
