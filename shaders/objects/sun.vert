#version 330 core
// The sun: a quad facing the camera, centred at u_center (far away, inside the dome).
in vec3 in_position;  // corners in [-1, 1]^2, z = 0

uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec3 u_center;
uniform float u_size;  // half-width of the quad, world units

out vec2 v_uv;

void main() {
    // The camera's right and up axes in world space: rows of the view's rotation.
    vec3 right = vec3(u_view[0][0], u_view[1][0], u_view[2][0]);
    vec3 up = vec3(u_view[0][1], u_view[1][1], u_view[2][1]);
    vec3 world = u_center + (right * in_position.x + up * in_position.y) * u_size;
    v_uv = in_position.xy * 0.5 + 0.5;
    gl_Position = u_proj * u_view * vec4(world, 1.0);
}
