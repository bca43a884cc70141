"""Fleets of generated ships in formation (sandbox/render/fleets.py, render/fleets.c)."""

from __future__ import annotations

from typing import Any

from sandbox.timeline.formations import FORMATION_KINDS, heading_to_euler
from sandbox.timeline.kinds.base import (
    COMMON_CHANNELS,
    COMMON_FIELDS,
    CField,
    Field,
    ObjectKind,
    common_initial,
    common_state,
)
from sandbox.timeline.state import FleetState, FormationState, LaunchState, LiftState

SEED_MAX = 2**31 - 1
_PROPS = ("seeds", "count", "seed", "jitter", "tilt_jitter", "wobble", "landed_on")


def _declare(object_id: str, v: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    initial = common_initial(v)
    if v["heading"] is not None:
        initial["rotation"] = heading_to_euler(v["heading"])
    initial["formation"] = FormationState(v["formation"], v["spacing"], v["radius"])
    landed = v["landed_on"]
    initial["lift"] = LiftState(landed, 0.0) if landed else LiftState(None)
    return initial, {k: v[k] for k in _PROPS}


def _state(decl, values, t, scene) -> FleetState:
    props = decl.props
    return FleetState(
        **common_state(decl, values),
        seeds=tuple(props["seeds"]),
        count=props["count"],
        formation=values["formation"],
        lift=values["lift"],
        seed=props.get("seed", 1),
        jitter=props.get("jitter", 0.0),
        tilt_jitter=props.get("tilt_jitter", 0.0),
        wobble=props.get("wobble", 0.0),
        time=t,
        launch=values["launch"],
    )


FLEET = ObjectKind(
    "fleet",
    fields={
        **COMMON_FIELDS,
        "seeds": Field("ints", required=True, low=0, high=SEED_MAX),
        "count": Field("int", required=True, low=1, high=10000),
        "formation": Field("string", "grid", choices=FORMATION_KINDS),
        "spacing": Field("number", 2.0, low=0.0),
        "radius": Field("number", 0.0, low=0.0),
        "heading": Field("vec3", nonzero=True),
        "landed_on": Field("string"),
        "seed": Field("int", 1, low=0, high=SEED_MAX),
        "jitter": Field("number", 0.0, low=0.0),
        "tilt_jitter": Field("number", 0.0, low=0.0),
        "wobble": Field("number", 0.0, low=0.0),
    },
    channels={
        **COMMON_CHANNELS,
        "formation": FormationState("grid", 2.0),
        "lift": LiftState(None),
        "launch": LaunchState(),
    },
    declare=_declare,
    state=_state,
    exclusive=("heading", "rotation"),
    c_row=(
        CField("seeds", "seeds"),
        CField("count", "int", 0),
        CField("seed", "int", 1),
        CField("jitter", "double", 0.0),
        CField("tilt_jitter", "double", 0.0),
        CField("wobble", "double", 0.0),
    ),
)
