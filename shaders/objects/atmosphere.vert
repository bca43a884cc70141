#version 330 core
// The atmosphere shell: the planet's unit sphere, undeformed, scaled by the model to the
// shell's radius. Only its back faces are drawn, so it works from outside and from inside.
in vec3 in_position;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_world;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    gl_Position = u_proj * u_view * world;
}
