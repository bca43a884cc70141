"""The music: global, never declared in a scene file; `start_music` sets when it starts."""

from __future__ import annotations

from sandbox.timeline.kinds.base import ObjectKind

MUSIC = ObjectKind(
    "music",
    fields={},
    channels={"start": None},
    declare=lambda object_id, values: ({}, {}),
    is_global=True,
    default_id=True,
    declarable=False,
)
