"""The seekable event calendar: scenes, events and the world state as a pure function of time.

`sandbox.scenes` loads scene files into a `Timeline`; `Timeline.evaluate(t)` gives a
`WorldState`; `fleet_instance_matrices` turns a fleet's state into per-ship model matrices.
"""

from sandbox.timeline.actions import ACTIONS, ActionSpec, OptionSpec, ParamSchema, action
from sandbox.timeline.calendar import Timeline
from sandbox.timeline.easing import EASINGS
from sandbox.timeline.formations import (
    FORMATION_KINDS,
    SHIP_FORWARD,
    euler_matrix,
    fleet_instance_matrices,
    heading_to_euler,
)
from sandbox.timeline.model import GLOBAL_TARGETS, TYPE_CHANNELS, Event, ObjectDecl, Scene
from sandbox.timeline.state import (
    CameraState,
    FleetState,
    FormationState,
    LiftState,
    ObjectState,
    PlanetState,
    SceneRef,
    SkydomeState,
    SunState,
    WorldState,
)

__all__ = [
    "ACTIONS",
    "EASINGS",
    "FORMATION_KINDS",
    "GLOBAL_TARGETS",
    "SHIP_FORWARD",
    "TYPE_CHANNELS",
    "ActionSpec",
    "CameraState",
    "Event",
    "FleetState",
    "FormationState",
    "LiftState",
    "ObjectDecl",
    "ObjectState",
    "OptionSpec",
    "ParamSchema",
    "PlanetState",
    "Scene",
    "SceneRef",
    "SkydomeState",
    "SunState",
    "Timeline",
    "WorldState",
    "action",
    "euler_matrix",
    "fleet_instance_matrices",
    "heading_to_euler",
]
