"""Object kinds: what the sandbox and the player know about each kind of scene object, once.

A kind (`planet`, `fleet`, `skydome`, `shader`, and the global `camera`, `sun`, `music`) is one
`ObjectKind` record in a module of this package: the fields a scene file may give it (with
defaults and ranges), its animatable channels (with the value each has before anything sets
it), how checked fields become channel starting values and static properties, the state the
calendar builds at time t, and its row in the C player's tables. Everything else iterates
these records instead of keeping its own list: scene validation (sandbox/files/scenes.py), the
calendar (sandbox/timeline/), the export and the release's C data (sandbox/release/), the
player's generated header (sandbox/player/timeline/kinds.h, written by
`python -m sandbox.release.c_kinds`) and the renderer (each kind names what draws it).

A new built-in kind is a module here (its record), a renderer on each side, and its place in
the draw order of sandbox/render/scene.py and sandbox/player/render/scene.c.
"""

from __future__ import annotations

from sandbox.timeline.kinds.base import COMMON_FIELDS, CField, Field, ObjectKind
from sandbox.timeline.kinds.camera import CAMERA
from sandbox.timeline.kinds.fleet import FLEET
from sandbox.timeline.kinds.music import MUSIC
from sandbox.timeline.kinds.planet import PLANET
from sandbox.timeline.kinds.shader import SHADER
from sandbox.timeline.kinds.skydome import SKYDOME
from sandbox.timeline.kinds.sun import SUN

# In C enum order: the local kinds (objects of one scene), then the global ones.
KINDS: dict[str, ObjectKind] = {
    kind.name: kind for kind in (PLANET, FLEET, SKYDOME, SHADER, CAMERA, SUN, MUSIC)
}
LOCAL_KINDS: tuple[ObjectKind, ...] = tuple(k for k in KINDS.values() if not k.is_global)
# Targets that exist in every scene and carry their values from one scene to the next.
GLOBAL_TARGETS: tuple[str, ...] = tuple(k.name for k in KINDS.values() if k.is_global)

__all__ = [
    "COMMON_FIELDS",
    "GLOBAL_TARGETS",
    "KINDS",
    "LOCAL_KINDS",
    "CField",
    "Field",
    "ObjectKind",
]
