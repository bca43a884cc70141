"""The camera: global, its values carry from scene to scene."""

from __future__ import annotations

from typing import Any

from sandbox.timeline.kinds.base import Field, ObjectKind


def _declare(object_id: str, v: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    initial = {k: v[k] for k in ("position", "target", "up", "fov") if v[k] is not None}
    if v["look_at"] is not None:
        initial["target"] = v["look_at"]
    return initial, {}


CAMERA = ObjectKind(
    "camera",
    fields={
        "position": Field("vec3"),
        "target": Field("vec3"),
        "look_at": Field("vec3"),
        "up": Field("vec3", nonzero=True),
        "fov": Field("number", low=1.0, high=179.0),
    },
    channels={
        "position": (0.0, 0.0, 10.0),
        "target": (0.0, 0.0, -1.0),
        "up": (0.0, 1.0, 0.0),
        "fov": 60.0,
    },
    declare=_declare,
    is_global=True,
    exclusive=("target", "look_at"),
    default_id=True,
)
