#version 330 core
// Instanced ships: one draw call per ship mesh. Each instance carries its model matrix (four
// vec4 columns), a colour variation in [0, 1) and its fleet's opacity.
in vec3 in_position;
in vec3 in_normal;
in float in_part;
in mat4 in_model;
in float in_variation;
in float in_opacity;

uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_world;
out vec3 v_normal;
flat out int v_part;
flat out float v_variation;
flat out float v_opacity;
out float v_height;  // the mesh's z: above (> 0) or below (< 0) the saucer's mid-plane

void main() {
    vec4 world = in_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    // Ships scale uniformly, so the upper 3x3 of the model keeps normals perpendicular.
    v_normal = mat3(in_model) * in_normal;
    v_part = int(in_part + 0.5);
    v_variation = in_variation;
    v_opacity = in_opacity;
    v_height = in_position.z;
    gl_Position = u_proj * u_view * world;
}
