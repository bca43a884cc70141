#version 330 core
// The default vertex shader of shader objects on the points mesh: `count` points scattered
// by a hash of their number through the unit cube, placed by u_model; 2 pixels wide.
#include "lib/hash.glsl"

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform int u_seed;

out vec3 v_world;
flat out int v_instance;

void main() {
    vec3 p = hash33(ivec3(gl_VertexID, 0, 7), u_seed) * 2.0 - 1.0;
    vec4 world = u_model * vec4(p, 1.0);
    v_world = world.xyz;
    v_instance = gl_VertexID;
    gl_PointSize = 2.0;
    gl_Position = u_proj * u_view * world;
}
