"""Fragment shaders in Shadertoy's convention, run as they are pasted.

A fragment shader that defines `void mainImage(out vec4 fragColor, in vec2 fragCoord)` and no
`main` (comments aside) is wrapped: `#version 330 core` when it has no `#version`, Shadertoy's
inputs declared before it, and a `main` that calls `mainImage` with `gl_FragCoord.xy` after it.
The inputs (set by sandbox/render/shader_objects.py, and by the player alike):
- `iResolution` (vec3: the target's size in pixels, 1), `iTime` (the intro's time, s),
  `iTimeDelta` (1/60), `iFrame` (floor(iTime · 60): a pure function of time, like everything
  drawn), `iMouse` (zero), `iDate` (zero), `iSampleRate` (44100);
- `iChannel0..3` (sampler2D) and `iChannelResolution[4]`: the object's `channels = [...]`,
  baked textures by name or "scene" (a post object's frame so far).
Every standard uniform of shader objects (u_time, u_view, u_depth, ... docs/shader-objects.md)
may be declared and used next to them. Other shaders go through `expand` unchanged.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

from sandbox.gl.source import ExpandedSource, expand, normalize_newlines, strip_comments

VERSION = "#version 330 core"
FRAME_RATE = 60.0  # iFrame counts frames of this rate; iTimeDelta is its step
SAMPLE_RATE = 44100.0
PRELUDE = """uniform vec3 iResolution;
uniform float iTime;
uniform float iTimeDelta;
uniform int iFrame;
uniform vec4 iMouse;
uniform vec4 iDate;
uniform float iSampleRate;
uniform vec3 iChannelResolution[4];
uniform sampler2D iChannel0;
uniform sampler2D iChannel1;
uniform sampler2D iChannel2;
uniform sampler2D iChannel3;"""
EPILOGUE = """out vec4 shadertoy_color;
void main() { mainImage(shadertoy_color, gl_FragCoord.xy); }"""
_MAIN_IMAGE = re.compile(r"\bvoid\s+mainImage\s*\(")
_MAIN = re.compile(r"\bvoid\s+main\s*\(")


def is_shadertoy(text: str) -> bool:
    """Whether `text` defines mainImage and no main (comments do not count)."""
    code = []
    in_block = False
    for line in normalize_newlines(text).split("\n"):
        stripped, in_block = strip_comments(line, in_block)
        code.append(stripped)
    joined = "\n".join(code)
    return bool(_MAIN_IMAGE.search(joined)) and not _MAIN.search(joined)


def expand_stage(path: Path, project_root: Path, defines: Mapping[str, str]) -> ExpandedSource:
    """`expand`, wrapping a Shadertoy-style fragment shader (see the module's docstring)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        text = ""  # expand reports what is wrong with the file
    if not is_shadertoy(text):
        return expand(path, project_root, defines)
    return expand(path, project_root, defines, PRELUDE, EPILOGUE, version=VERSION)
