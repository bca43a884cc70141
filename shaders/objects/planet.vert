#version 330 core
// Planets: a unit UV sphere displaced along its normal by 3D Perlin noise, one low-frequency
// sample and three high-frequency ones (octave ratios 1, 2, 4 and amplitudes 1, 1/2, 1/4 of
// u_detail). The normal comes from finite differences of the displaced surface along a
// tangent frame, so lighting follows the relief. With CLOUDS defined, the same sphere stays
// undeformed (the cloud shell).
#include "lib/noise.glsl"

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_relief;       // low-frequency amplitude, in planet radii
uniform float u_relief_freq;  // low-frequency frequency, per planet radius
uniform float u_detail;       // high-frequency amplitude, in planet radii
uniform float u_detail_freq;  // frequency of the first high-frequency sample
uniform int u_relief_seed;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_object;  // the point on the unit sphere (rotates with the planet)

float height(vec3 n) {
    float h = u_relief * perlin(n * u_relief_freq, u_relief_seed);
    h += u_detail * perlin(n * u_detail_freq, u_relief_seed + 1);
    h += u_detail * 0.5 * perlin(n * u_detail_freq * 2.0, u_relief_seed + 2);
    h += u_detail * 0.25 * perlin(n * u_detail_freq * 4.0, u_relief_seed + 3);
    return h;
}

vec3 surface(vec3 n) {
    return n * (1.0 + height(n));
}

void main() {
    vec3 n = normalize(in_normal);
#ifdef CLOUDS
    vec3 p = n;
    vec3 normal = n;
#else
    // A tangent frame that never degenerates: cross with the axis least aligned with n.
    vec3 axis = abs(n.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t1 = normalize(cross(axis, n));
    vec3 t2 = cross(n, t1);
    const float EPS = 0.002;
    vec3 p = surface(n);
    vec3 pa = surface(normalize(n + EPS * t1));
    vec3 pb = surface(normalize(n + EPS * t2));
    vec3 normal = normalize(cross(pa - p, pb - p));
#endif
    vec4 world = u_model * vec4(p, 1.0);
    v_world = world.xyz;
    // Uniform scale only (planets): the model's upper 3x3 keeps normals perpendicular.
    v_normal = mat3(u_model) * normal;
    v_uv = in_uv;
    v_object = n;
    gl_Position = u_proj * u_view * world;
}
