"""The skydome: the star field and Milky Way around the scene (sandbox/render/sky.py)."""

from __future__ import annotations

from typing import Any

from sandbox.timeline.kinds.base import CField, Field, ObjectKind, common_initial, common_state
from sandbox.timeline.state import SkydomeState


def _declare(object_id: str, v: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    return common_initial(v), {"radius": v["radius"]}


def _state(decl, values, t, scene) -> SkydomeState:
    return SkydomeState(**common_state(decl, values), radius=decl.props.get("radius", 500.0))


SKYDOME = ObjectKind(
    "skydome",
    fields={
        "rotation": Field("vec3"),
        "opacity": Field("number", low=0.0, high=1.0),
        "radius": Field("number", 500.0, low=1e-6),
    },
    channels={"rotation": (0.0, 0.0, 0.0), "opacity": 1.0},
    declare=_declare,
    state=_state,
    default_id=True,
    c_row=(CField("radius", "double", 500.0),),
)
