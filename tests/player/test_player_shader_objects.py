"""Shader objects and the post chain in the C player: the bundled intro's asteroid belt,
nebula, bloom and grade drawn as the sandbox draws them, present in the player's own frames
(a build with each effect tuned away differs where the effect is), a tuned `@param` of an
object shader followed alike, and a project whose author added a shader object of their own
(the test writes the files) released and drawn alike."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.release.devbuild import build_unpacked
from tests.player.test_player_frames import (
    SIZE,
    changed_share,
    compare,
    project_copy,
    sandbox_frames,
)

pytestmark = pytest.mark.gl

BELT_TIME = 24.0  # the belt crosses in front of Mars
NEBULA_TIME = 47.0
BLOOM_TIME = 14.0  # the sun over the Martian horizon
EFFECTS = (BELT_TIME, NEBULA_TIME, BLOOM_TIME)
# Each effect tuned away by its own parameters (no other file changes).
WITHOUT = {
    BELT_TIME: ["asteroids.rock_size=0.001"],
    NEBULA_TIME: ["nebula.density=0.0", "nebula.glow=0.0"],
    BLOOM_TIME: ["bloom.intensity=0.0", "grade.vignette=0.0"],
}


@pytest.fixture(scope="module")
def effect_frames():
    return sandbox_frames(None, EFFECTS)


def test_the_new_effects_equal_the_sandbox(size_player, shipped, effect_frames, tmp_path):
    frames = shipped.frames(size_player, EFFECTS, tmp_path / "shipped", SIZE)
    for t in EFFECTS:
        frame = frames[t]
        assert np.array_equal(frame, effect_frames[t]), compare(
            frame, effect_frames[t], f"effect t={t}", tmp_path
        )


@pytest.mark.slow
def test_each_effect_is_in_the_players_own_frames(size_player, shipped, tmp_path):
    sets = [s for t in EFFECTS for s in WITHOUT[t]]
    plain = build_unpacked(tmp_path / "plain" / "intro", sets=sets)
    with_effects = shipped.frames(size_player, EFFECTS, tmp_path / "with", SIZE)
    withouts = shipped.frames(plain, EFFECTS, tmp_path / "without", SIZE)
    for t in EFFECTS:
        with_effect, without = with_effects[t], withouts[t]
        assert changed_share(with_effect, without) > 0.01, f"t={t}: the effect is not drawn"


def test_a_tuned_object_shader_param_changes_both_alike(shipped, effect_frames, tmp_path):
    sets = ["asteroids.stone=[0.9, 0.1, 0.1]", "asteroids.dust=[0.9, 0.1, 0.1]"]
    player = build_unpacked(tmp_path / "build" / "intro", sets=sets)
    tuned = shipped.frames(player, [BELT_TIME], tmp_path / "shipped", SIZE)[BELT_TIME]
    expected = sandbox_frames(None, [BELT_TIME], sets)[BELT_TIME]
    assert np.array_equal(tuned, expected), compare(tuned, expected, "red rocks", tmp_path)
    assert changed_share(tuned, effect_frames[BELT_TIME]) > 0.002


RING_VERT = """#version 330 core
// A ring of glowing beads around Mars, one per instance.
in vec3 in_position;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_time;
uniform int u_count;
uniform float u_spin; // @param 0..90 = 20 "Spin (deg/s)"
out float v_phase;
void main() {
    float a = 6.2831853 * float(gl_InstanceID) / float(u_count) + radians(u_spin) * u_time;
    vec3 centre = vec3(cos(a), 0.0, sin(a)) * 1.6;
    v_phase = float(gl_InstanceID);
    gl_Position = u_proj * u_view * u_model * vec4(centre + in_position * 0.03, 1.0);
}
"""
RING_FRAG = """#version 330 core
in float v_phase;
uniform float u_channel[16];
uniform vec3 u_glow; // @param = (0.3, 0.9, 1.0) color "Glow"
out vec4 f_color;
void main() { f_color = vec4(u_glow * (0.6 + u_channel[0] + 0.2 * sin(v_phase)), 1.0); }
"""
TOY_FRAG = """// a tint that follows the beat, in Shadertoy's convention
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec3 scene = texture(iChannel0, fragCoord / iResolution.xy).rgb;
    fragColor = vec4(scene * vec3(1.0, 0.9 + 0.1 * sin(iTime), 1.0), 1.0);
}
"""
AUTHORED = """
[[objects]]
id = "beads"
type = "shader"
program = "objects/beads"
mesh = "sphere"
segments = 4
count = 90
blend = "add"
rotation = [0.0, 0.0, 25.0]
scale = 10.0

[[objects]]
id = "tint"
type = "shader"
layer = "post"
program = "post/tint"
channels = ["scene"]

[[events]]
start = 2.0
end = 8.0
target = "beads"
action = "scale_to"
params = [13.0]
easing = "smoothstep"
"""


def test_a_shader_object_an_author_adds_is_in_the_intro(shipped, tmp_path):
    root = project_copy(tmp_path)
    (root / "shaders" / "objects" / "beads.vert").write_text(RING_VERT)
    (root / "shaders" / "objects" / "beads.frag").write_text(RING_FRAG)
    (root / "shaders" / "post" / "tint.frag").write_text(TOY_FRAG)
    scene = root / "scenes" / "02_departure.toml"
    scene.write_text(scene.read_text() + AUTHORED)
    times = [BELT_TIME, 30.0]
    player = build_unpacked(tmp_path / "build" / "intro", project=str(root))
    expected = sandbox_frames(root, times)
    bundled = sandbox_frames(None, times)
    frames = shipped.frames(player, times, tmp_path / "shipped", SIZE)
    for t in times:
        frame = frames[t]
        assert np.array_equal(frame, expected[t]), compare(
            frame, expected[t], f"beads {t}", tmp_path
        )
        assert changed_share(frame, bundled[t]) > 0.001, f"t={t}: the beads are not drawn"
