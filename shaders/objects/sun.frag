#version 330 core
// Additive: the sun's texture colour weighted by its alpha (the rays) and the sun's opacity.
in vec2 v_uv;

uniform sampler2D u_texture;
uniform float u_opacity;
uniform float u_intensity;

out vec4 f_color;

void main() {
    vec4 tex = texture(u_texture, v_uv);
    f_color = vec4(tex.rgb * tex.a * u_opacity * u_intensity, 1.0);
}
