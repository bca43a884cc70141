#version 330 core
// Planets: a unit UV sphere displaced along its normal by the relief noise (relief.glsl). The
// lighting normal is computed per fragment from the same noise (planet.frag); here only the
// positions move. With CLOUDS defined, the same sphere stays undeformed (the cloud shell).
#include "lib/noise.glsl"
#include "relief.glsl"

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_object;  // the point on the unit sphere (rotates with the planet)

void main() {
    vec3 n = normalize(in_normal);
#ifdef CLOUDS
    vec3 p = n;
#else
    vec3 p = relief_surface(n);
#endif
    vec4 world = u_model * vec4(p, 1.0);
    v_world = world.xyz;
    // Uniform scale only (planets): the model's upper 3x3 keeps normals perpendicular.
    v_normal = mat3(u_model) * n;
    v_uv = in_uv;
    v_object = n;
    gl_Position = u_proj * u_view * world;
}
