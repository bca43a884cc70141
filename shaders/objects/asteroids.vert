#version 330 core
// An asteroid belt (a shader object: scenes/02_departure.toml's "belt"): `count` rocks, one
// per instance, on a ring in the object's xz plane, between u_inner and u_outer (in units of
// the object's scale: put it at the planet's centre with scale = the planet's radius and the
// planet's tilt). Each rock is the unit sphere made lumpy by noise, turned on its own axis,
// and orbits at Kepler's pace (slower further out).
#include "lib/hash.glsl"
#include "lib/noise.glsl"

in vec3 in_position;
in vec3 in_normal;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_time;
uniform int u_seed;
uniform float u_inner;        // @param 1.0..4.0 = 1.55 "Inner radius (object scale)"
uniform float u_outer;        // @param 1.0..6.0 = 2.3 "Outer radius (object scale)"
uniform float u_thickness;    // @param 0.0..0.5 = 0.06 "Thickness (object scale)"
uniform float u_rock_size;    // @param 0.001..0.1 = 0.02 "Largest rock (object scale)"
uniform float u_lumpiness;    // @param 0.0..0.8 = 0.35 "Lumpiness"
uniform float u_orbit_speed;  // @param -20.0..20.0 = 2.0 "Orbit speed at the inner edge (deg/s)"

out vec3 v_world;
out vec3 v_normal;
out vec3 v_rock;  // the point on the rock before lumps, rotating with it (for the texture)
flat out float v_tint;

// The rock's surface: the unit sphere pushed out and in by two octaves of noise.
vec3 lumpy(vec3 n, int seed) {
    float bump = perlin(n * 1.7, seed) + 0.5 * perlin(n * 3.9, seed + 1);
    return n * (1.0 + u_lumpiness * bump);
}

mat3 rotation(vec3 axis, float angle) {
    vec3 a = normalize(axis);
    float s = sin(angle), c = cos(angle), o = 1.0 - c;
    return mat3(o * a.x * a.x + c, o * a.x * a.y + a.z * s, o * a.z * a.x - a.y * s,
                o * a.x * a.y - a.z * s, o * a.y * a.y + c, o * a.y * a.z + a.x * s,
                o * a.z * a.x + a.y * s, o * a.y * a.z - a.x * s, o * a.z * a.z + c);
}

void main() {
    int id = gl_InstanceID;
    vec3 h = hash33(ivec3(id, 11, 3), u_seed);
    vec3 k = hash33(ivec3(id, 17, 5), u_seed);
    // More rocks towards the middle of the band; a few strays above and below it.
    float across = 0.5 + 0.5 * (h.x + k.x - 1.0);
    float r = mix(u_inner, u_outer, across);
    float angle = 6.2831853 * h.y + radians(u_orbit_speed) * u_time * pow(u_inner / r, 1.5);
    float height = (h.z - 0.5) * u_thickness * (1.0 + 3.0 * step(0.97, k.y));
    vec3 centre = vec3(r * cos(angle), height, r * sin(angle));
    float size = u_rock_size * mix(0.25, 1.0, k.z * k.z * k.z);
    // Each rock tumbles about an axis of its own.
    mat3 spin = rotation(hash33(ivec3(id, 23, 7), u_seed) - 0.5, u_time * (0.2 + k.y));
    int shape = u_seed + id;
    vec3 n = normalize(in_position);
    vec3 p = lumpy(n, shape);
    // The normal of the lumpy surface, from two neighbours along the sphere.
    vec3 t = normalize(cross(n, abs(n.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 b = cross(n, t);
    vec3 pt = lumpy(normalize(n + 0.05 * t), shape);
    vec3 pb = lumpy(normalize(n + 0.05 * b), shape);
    vec3 normal = normalize(cross(pt - p, pb - p));
    vec4 world = u_model * vec4(centre + spin * p * size, 1.0);
    v_world = world.xyz;
    v_normal = mat3(u_model) * (spin * normal);
    v_rock = n * 4.0 + float(id);
    v_tint = k.x;
    gl_Position = u_proj * u_view * world;
}
