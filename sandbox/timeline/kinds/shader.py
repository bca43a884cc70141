"""Shader objects: any GLSL program on a standard mesh, written as a shader file and a scene
entry alone (sandbox/render/shader_objects.py and post.py, render/objects.c and
render/post.c; the reference is docs/shader-objects.md)."""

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
from sandbox.timeline.state import ShaderState

MESHES = ("fullscreen", "quad", "sphere", "ship", "points")
BLENDS = ("opaque", "alpha", "add")
LAYERS = ("scene", "post")
MAX_CHANNELS = 4  # iChannel0..3
SCENE_CHANNEL = "scene"  # in a post object's channels: the frame so far
MAX_INSTANCES = 100_000
_PROPS = ("program", "mesh", "count", "blend", "layer", "channels", "seed", "segments")


def slot_name(program: str, mesh_vertex: str | None = None) -> str:
    """The program slot (and the release's program name) of a shader object: its program,
    and the stem of the mesh's default vertex shader when it has no .vert of its own."""
    return f"shader:{program}" if mesh_vertex is None else f"shader:{program}+{mesh_vertex}"


def _declare(object_id: str, v: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    props = {k: v[k] for k in _PROPS}
    props["channels"] = tuple(v["channels"] or ())
    return common_initial(v), props


def _state(decl, values, t, scene) -> ShaderState:
    props = decl.props
    return ShaderState(
        **common_state(decl, values), **{k: props[k] for k in _PROPS}, time=t, origin=decl.origin
    )


def _check(v: dict[str, Any]) -> list[tuple[str, str]]:
    problems = []
    if v["layer"] == "post":
        if v["mesh"] != "fullscreen":
            problems.append(("mesh", 'a post object is a fullscreen pass: mesh = "fullscreen"'))
        if v["blend"] != "opaque":
            problems.append(("blend", "a post object writes the whole frame: mix it with "
                             "u_scene yourself (blend = \"opaque\")"))  # fmt: skip
    elif SCENE_CHANNEL in (v["channels"] or ()):
        problems.append(("channels", '"scene" (the frame so far) is there only for '
                         'layer = "post" objects'))  # fmt: skip
    if v["mesh"] == "ship" and v["seed"] is None:
        problems.append(("mesh", 'mesh = "ship" needs seed = N (the ship generator\'s seed)'))
    return problems


SHADER = ObjectKind(
    "shader",
    fields={
        **COMMON_FIELDS,
        "program": Field("path", required=True),
        "mesh": Field("string", "fullscreen", choices=MESHES),
        "count": Field("int", 1, low=1, high=MAX_INSTANCES),
        "blend": Field("string", "opaque", choices=BLENDS),
        "layer": Field("string", "scene", choices=LAYERS),
        "channels": Field("strings", max_items=MAX_CHANNELS),
        "seed": Field("int", None, low=0, high=2**31 - 1),
        "segments": Field("int", 16, low=3, high=256),
    },
    channels=dict(COMMON_CHANNELS),
    declare=_declare,
    state=_state,
    check=_check,
    c_row=(
        CField("program", "program"),
        CField("mesh", "enum", choices=MESHES),
        CField("count", "int", 1),
        CField("blend", "enum", choices=BLENDS),
        CField("layer", "enum", choices=LAYERS),
        CField("channels", "textures", size=MAX_CHANNELS),
        CField("seed", "int", 0),
        CField("segments", "int", 16),
    ),
)
