"""`intro_params.json`, which `sandbox export` writes beside the player's data
(sandbox/release/export.py): the parameters, the calendar, the scenes and the ship seeds, for
other engines and tools.

Numbers keep full float64 precision (JSON from Python's `repr`); events refer to targets,
actions and easings by name, with the enum order alongside for engines that want indices.
"""

from __future__ import annotations

import json
from typing import Any

from sandbox.release.snapshot import ExportData
from sandbox.timeline.state import FormationState, LiftState

FORMAT_NAME = "intro-sandbox-export"
FORMAT_VERSION = 1


def _plain(value: Any) -> Any:
    """JSON's form of a value: tuples as lists, formation and lift states as objects."""
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, FormationState | LiftState):
        return {k: _plain(v) for k, v in vars(value).items()}
    return value


def export_dict(data: ExportData, source: str = "") -> dict[str, Any]:
    """The JSON document for `data` as plain Python data."""
    params = {}
    for param in data.params:
        spec = param.spec
        params[spec.id] = {
            "name": param.name,
            "type": spec.type,
            "kind": spec.kind,
            "value": _plain(param.value),
            "default": _plain(spec.default),
            "min": spec.min,
            "max": spec.max,
            "uniform": spec.uniform,
        }
    events = [
        {
            "start": e.start,
            "end": e.end,
            "target": e.target,
            "action": e.action,
            "params": list(e.params),
            "easing": e.easing,
            "options": dict(e.options),
            "scene": e.scene,
        }
        for e in data.events
    ]
    scenes = [
        {
            "name": scene.name,
            "start": scene.start,
            "end": scene.end,
            "objects": [
                {
                    "id": o.id,
                    "type": o.type,
                    "initial": {k: _plain(v) for k, v in o.initial.items()},
                    "props": {k: _plain(v) for k, v in o.props.items()},
                }
                for o in scene.objects
            ],
        }
        for scene in data.scenes
    ]
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "source": source,
        "params": params,
        "targets": list(data.targets),
        "actions": list(data.actions),
        "easings": list(data.easings),
        "events": events,
        "scenes": scenes,
        "keys": [
            {"param": k.param, "time": k.time, "value": list(k.value), "easing": k.interpolation}
            for k in data.keys
        ],
        "ship_seeds": list(data.seeds),
    }


def export_json(data: ExportData, source: str = "") -> str:
    """The text of `intro_params.json`."""
    return json.dumps(export_dict(data, source), indent=2, allow_nan=False) + "\n"
