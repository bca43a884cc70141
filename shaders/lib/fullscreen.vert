#version 330 core
// The shared vertex shader of bake passes: a quad over the whole target, v_uv in [0, 1].
in vec2 in_position;
out vec2 v_uv;

void main() {
    v_uv = in_position * 0.5 + 0.5;
    gl_Position = vec4(in_position, 0.0, 1.0);
}
