#version 330 core
// @texture 2048x1024
// Clouds: white, with thresholded low-frequency noise in alpha; `fraction` is the share of the
// sphere covered. A slight domain warp gives the noise swirls instead of blobs.
#include "lib/noise.glsl"
#include "lib/shape.glsl"
#include "lib/level.glsl"

uniform int u_seed;            // @param 0..99999 = 9 "Seed"
uniform int u_octaves;         // @param 1..10 = 7 "Octaves"
uniform float u_frequency;     // @param 0.5..8 = 2.6 "Base frequency"
uniform float u_fraction;      // @param 0..1 = 0.45 "Coverage"
uniform float u_level;         // @level fraction
uniform int u_measure;         // 1 while the cache measures the field for u_level
uniform float u_transition;    // @param 0.001..0.5 = 0.12 "Edge softness"
uniform float u_warp;          // @param 0..1 = 0.35 "Swirl"

in vec2 v_uv;
out vec4 f_color;

void main() {
    vec3 dir = sphere_dir(v_uv);
    vec3 p = dir * u_frequency;
    vec3 warp = vec3(perlin(p * 0.7, u_seed + 1), perlin(p * 0.7, u_seed + 2),
        perlin(p * 0.7, u_seed + 3));
    float n = fbm(p + u_warp * 1.5 * warp, u_octaves, 2.0, 0.5, u_seed);
    float u = to_uniform(n, fbm_sigma(u_octaves, 0.5));
    if (u_measure != 0) {
        f_color = level_field(u);
        return;
    }
    f_color = vec4(1.0, 1.0, 1.0, threshold(u, u_level, u_transition));
}
