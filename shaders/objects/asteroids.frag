#version 330 core
// The asteroid belt's rocks: dusty grey-brown stone, Phong-lit by the sun, shadowed by the
// planet and the ships (lib/shadow.glsl), speckled by noise.
#include "lib/noise.glsl"
#include "lib/phong.glsl"
#include "lib/shadow.glsl"

in vec3 v_world;
in vec3 v_normal;
in vec3 v_rock;
flat in float v_tint;

uniform vec3 u_camera_pos;
uniform vec3 u_light_dir;
uniform vec3 u_light_color;
uniform vec3 u_ambient_light;
uniform float u_opacity;
uniform vec3 u_stone;  // @param = (0.42, 0.36, 0.31) color "Stone colour"
uniform vec3 u_dust;   // @param = (0.62, 0.42, 0.28) color "Dust colour"

out vec4 f_color;

void main() {
#ifdef SHADOW_CASTER  // the shadow map's program: depth only
    f_color = vec4(0.0);
    return;
#endif
    vec3 N = normalize(v_normal);
    vec3 V = normalize(u_camera_pos - v_world);
    vec3 L = normalize(u_light_dir);
    float speckle = 0.5 + 0.5 * perlin(v_rock * 2.3, 5);
    vec3 albedo = mix(u_stone, u_dust, clamp(0.6 * v_tint + 0.5 * speckle, 0.0, 1.0));
    albedo *= 0.75 + 0.5 * speckle;
    vec3 light = u_light_color * sun_light(v_world, N, L);
    vec3 colour = phong(N, L, V, albedo, Material(1.0, 1.1, 0.08, 12.0), u_ambient_light, light);
    f_color = vec4(colour, u_opacity);
}
