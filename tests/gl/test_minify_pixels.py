"""Minified shaders draw the same pixels as the originals; every project shader still compiles."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sandbox.core.params import ParamSpec, Registry
from sandbox.core.project import bundled_project_dir
from sandbox.gl.context import release_framebuffer
from sandbox.gl.shadertoy import expand_stage
from sandbox.gl.source import expand
from sandbox.release.glsl.minify import minify, minify_program

pytestmark = pytest.mark.gl

GLSLANG = shutil.which("glslangValidator") or "glslangValidator"  # Debian glslang-tools
SIZE = (96, 64)

VERT = """#version 330
in vec2 in_position;
out vec2 v_uv; // 0..1 across the target
void main() {
    v_uv = in_position * 0.5 + 0.5;
    gl_Position = vec4(in_position, 0.0, 1.0);
}
"""
NOISE = """// Value noise with a hash: enough arithmetic to catch a broken token.
#define HASH_SCALE 43758.5453123
float hash(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * HASH_SCALE); }
float noise(vec2 p) {
    vec2 i = floor(p), f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);  /* smooth interpolation */
    return mix(mix(hash(i), hash(i + vec2(1.0, 0.0)), u.x),
               mix(hash(i + vec2(0.0, 1.0)), hash(i + vec2(1.0, 1.0)), u.x), u.y);
}
"""
FBM = """#include "noise.glsl"
#define OCTAVES 5
float fbm(vec2 p) {
    float sum = 0.0, amp = 0.50;
    for (int k = 0; k < OCTAVES; k++) { sum += amp * noise(p); p *= 2.0; amp *= 0.5; }
    return sum;
}
"""
FRAG = """#version 330
#include "lib/fbm.glsl"
#include "lib/noise.glsl"
in vec2 v_uv;
uniform float u_fraction; // @param earth.fraction 0..1 = 0.45
uniform vec3 u_sea;       // @param earth.sea = (0.05, 0.15, 0.4) color
out vec4 f_color;
#define SQ(x) ((x) * (x))
void main() {
    float n = fbm(v_uv * 6.0);
    int i = 3; int j = i++ + ++i - -i;  // 3 + 5 + 5
    float land = smoothstep(u_fraction - 0.02, u_fraction + 0.02, n);
#if OCTAVES > 4 && defined(SQ)
    vec3 col = mix(u_sea, vec3(0.1, 0.5, 0.1), land) * SQ(1.0 - 0.1 * float(j - 13));
#else
    vec3 col = vec3(1.0, 0.0, 1.0);
#endif
    f_color = vec4(col, 1.0);
}
"""


def _project(tmp_path: Path) -> Path:
    lib = tmp_path / "shaders" / "lib"
    lib.mkdir(parents=True)
    (lib / "noise.glsl").write_text(NOISE)
    (lib / "fbm.glsl").write_text(FBM)
    (tmp_path / "shaders" / "planet.frag").write_text(FRAG)
    return tmp_path


def _draw(ctx, fragment: str, uniforms: dict) -> np.ndarray:
    program = ctx.program(vertex_shader=VERT, fragment_shader=fragment)
    for name, value in uniforms.items():
        if name in program:
            program[name].value = value
    fbo = ctx.simple_framebuffer(SIZE)
    fbo.use()
    fbo.clear()
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], dtype="f4"))
    vao = ctx.vertex_array(program, [(vbo, "2f", "in_position")])
    vao.render()
    pixels = np.frombuffer(fbo.read(components=3), np.uint8).reshape(SIZE[1], SIZE[0], 3)
    for thing in (vao, vbo, program):
        thing.release()
    release_framebuffer(ctx, fbo)
    return pixels


def test_minified_program_draws_identical_pixels(ctx, tmp_path):
    root = _project(tmp_path)
    expanded = expand(root / "shaders" / "planet.frag", root).text
    small = minify(expanded)
    assert len(small) < 0.7 * len(expanded)
    uniforms = {"u_fraction": 0.45, "u_sea": (0.05, 0.15, 0.4)}
    original = _draw(ctx, expanded, uniforms)
    assert len(np.unique(original.reshape(-1, 3), axis=0)) > 20  # a real picture, not a flat fill
    assert np.array_equal(_draw(ctx, small, uniforms), original)


def test_folded_constants_draw_like_uniforms(ctx, tmp_path):
    root = _project(tmp_path)
    frag = root / "shaders" / "planet.frag"
    registry = Registry()
    origin = f"{frag}:5"
    registry.declare(ParamSpec("earth.fraction", "float", 0.45, 0, 1, uniform="u_fraction",
                               origin=origin))  # fmt: skip
    registry.declare(ParamSpec("earth.sea", "color", (0.05, 0.15, 0.4), uniform="u_sea",
                               origin=f"{frag}:6"))  # fmt: skip
    registry.set("earth.fraction", 0.6)
    folded = minify_program(frag, root, registry)
    assert "uniform float u_fraction" not in folded and "const float " in folded
    assert "=.6;" in folded  # the value, under a short name (a constant is the shader's own)
    expanded = expand(frag, root).text
    want = _draw(ctx, expanded, {"u_fraction": 0.6, "u_sea": (0.05, 0.15, 0.4)})
    # Constants let the compiler fold arithmetic at compile time, in different precision:
    # a channel may differ by one step, never more.
    diff = np.abs(_draw(ctx, folded, {}).astype(int) - want)
    assert diff.max() <= 1


def _project_shaders() -> list[tuple[Path, str]]:
    shaders = bundled_project_dir() / "shaders"
    found = [(p, "frag") for p in sorted(shaders.glob("textures/*.glsl"))]
    for stage in ("vert", "frag", "geom"):
        found += [(p, stage) for p in sorted(shaders.rglob(f"*.{stage}"))]
    return found


@pytest.mark.parametrize(
    "path,stage",
    _project_shaders() or [pytest.param(None, None, marks=pytest.mark.skip("no shaders"))],
    ids=lambda v: f"{v.parent.name}/{v.name}" if isinstance(v, Path) else str(v),
)
def test_every_project_shader_compiles_minified(tmp_path, path, stage):
    root = bundled_project_dir()
    expanded = expand_stage(path, root, {}).text  # a Shadertoy-style pass wrapped, as drawn
    for name, text in (("original", expanded), ("minified", minify(expanded))):
        target = tmp_path / f"{name}.{stage}"
        target.write_text(text)
        result = subprocess.run([GLSLANG, "-S", stage, str(target)], capture_output=True, text=True)
        if name == "original" and result.returncode != 0:
            pytest.skip(f"{path.name} does not validate with glslang even unminified")
        assert result.returncode == 0, f"{name}: {result.stdout}"
