"""Planets: a noise-displaced, Phong-lit sphere (sandbox/render/planets.py, render/planets.c)."""

from __future__ import annotations

from typing import Any

from sandbox.timeline.kinds.base import (
    COMMON_CHANNELS,
    COMMON_FIELDS,
    CField,
    Field,
    ObjectKind,
    common_initial,
    common_state,
)
from sandbox.timeline.state import PlanetState


def _declare(object_id: str, v: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    props = {
        "texture": v["texture"] or object_id,
        "radius": v["radius"],
        "spin": v["spin"],
        "clouds": v["clouds"],
    }
    return common_initial(v), props


def _state(decl, values, t, scene) -> PlanetState:
    common = common_state(decl, values)
    props = decl.props
    rx, ry, rz = common["rotation"]
    # Spin turns about the planet's own y axis: tilt goes in rotation z (applied after y).
    common["rotation"] = (rx, ry + props.get("spin", 0.0) * (t - scene.start), rz)
    return PlanetState(
        **common,
        texture=props["texture"],
        radius=props.get("radius", 1.0),
        clouds=props.get("clouds", False),
        spin=props.get("spin", 0.0),
        explosion=values["explosion"],
    )


PLANET = ObjectKind(
    "planet",
    fields={
        **COMMON_FIELDS,
        "texture": Field("string"),
        "radius": Field("number", 1.0, low=1e-6),
        "spin": Field("number", 0.0),
        "clouds": Field("bool", False),
    },
    channels={**COMMON_CHANNELS, "explosion": 0.0},
    declare=_declare,
    state=_state,
    c_row=(
        CField("texture", "string"),
        CField("radius", "double", 1.0),
        CField("spin", "double", 0.0),
        CField("clouds", "bool", False),
    ),
)
