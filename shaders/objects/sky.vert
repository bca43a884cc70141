#version 330 core
// The skydome: a sphere centred on the camera (only the view's rotation applies), pushed to
// the far plane so it is behind everything and never clipped, whatever its size.
in vec3 in_position;

uniform mat4 u_model;  // the dome's own rotation
uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_direction;

void main() {
    v_direction = in_position;
    vec3 rotated = mat3(u_model) * in_position;
    vec4 clip = u_proj * vec4(mat3(u_view) * rotated, 1.0);
    gl_Position = clip.xyww;
}
