"""The seekable event calendar: scenes, events and the world state as a pure function of time.

`sandbox.scenes` loads scene files into a `Timeline`; `Timeline.evaluate(t)` gives a
`WorldState`; `fleet_instance_matrices` turns a fleet's state into per-ship model matrices.

The names below are imported from their modules on first use (PEP 562), so importing one
submodule (state, formations: the object kinds of sandbox/kinds/ read them) does not load
the calendar, which reads the kinds.
"""

from __future__ import annotations

import importlib
from typing import Any

_HOMES = {
    "actions": ("ACTIONS", "ActionSpec", "OptionSpec", "ParamSchema", "action"),
    "calendar": ("Timeline",),
    "easing": ("EASINGS",),
    "formations": (
        "FORMATION_KINDS", "SHIP_FORWARD", "euler_matrix", "fleet_instance_matrices",
        "heading_to_euler",
    ),
    "model": ("GLOBAL_TARGETS", "TYPE_CHANNELS", "Event", "ObjectDecl", "Scene"),
    "state": (
        "CameraState", "FleetState", "FormationState", "LiftState", "ObjectState", "PlanetState",
        "SceneRef", "ShaderState", "SkydomeState", "SunState", "WorldState",
    ),
}  # fmt: skip
_MODULE_OF = {name: module for module, names in _HOMES.items() for name in names}
__all__ = sorted(_MODULE_OF)


def __getattr__(name: str) -> Any:
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)
