#version 330 core
// A particle's soft round spot, added to what is behind it (the blend is ONE, ONE): a
// Gaussian falloff; the flash and glow (kind 5) fall off more gently, like light in haze.
in vec2 v_corner;
in vec3 v_color;
flat in int v_kind;

out vec4 f_color;

void main() {
    float r2 = dot(v_corner, v_corner);
    if (r2 >= 1.0) discard;
    float falloff = v_kind == 5 ? (1.0 - r2) * (1.0 - r2) * exp(-2.0 * r2) : exp(-4.0 * r2);
    f_color = vec4(v_color * falloff, 1.0);
}
