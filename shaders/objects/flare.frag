#version 330 core
// Added on top of the finished frame: a soft glare with a horizontal streak on the sun, then
// ghosts (soft discs with a brighter rim), each tinted a little differently.
in vec2 v_uv;
flat in float v_visible;
flat in int v_index;

uniform vec3 u_tint;             // @param flare.tint = (0.55, 0.75, 1.0) color "Ghost tint"
uniform float u_glare;           // @param flare.glare 0..8 = 0.6 "Glare strength"
uniform float u_ghost_strength;  // @param flare.ghost_strength 0..4 = 0.25 "Ghost strength"
uniform float u_opacity;         // the sun's opacity

out vec4 f_color;

void main() {
    float r = length(v_uv);
    if (v_visible <= 0.0 || r >= 1.0) discard;
    vec3 colour;
    if (v_index == 0) {
        float glow = pow(1.0 - r, 3.0);
        float streak = exp(-abs(v_uv.y) * 60.0) * (1.0 - abs(v_uv.x));
        colour = vec3(1.0, 0.95, 0.85) * u_glare * (glow + 0.5 * streak);
    } else {
        float disc = smoothstep(1.0, 0.8, r) * (0.35 + 0.65 * smoothstep(0.5, 0.95, r));
        // A slow rainbow across the chain, around the tint.
        float h = float(v_index) * 1.3;
        vec3 hue = 0.75 + 0.25 * cos(vec3(h, h + 2.1, h + 4.2));
        colour = u_tint * hue * disc * u_ghost_strength;
    }
    f_color = vec4(colour * v_visible * u_opacity, 1.0);
}
