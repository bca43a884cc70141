#version 330 core
// The default vertex shader of shader objects (docs/shader-objects.md) on the quad, sphere
// and ship meshes: the mesh through u_model, world position, normal and uv to the fragment
// shader, the instance number for instanced objects (count > 1).
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
flat out int v_instance;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(u_model) * in_normal;
    v_uv = in_uv;
    v_instance = gl_InstanceID;
    gl_Position = u_proj * u_view * world;
}
